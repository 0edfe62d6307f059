#include "sim/node/translate.hpp"

#include <cstring>
#include <limits>
#include <sstream>

#include "msgs/wire.hpp"

namespace juggler::sim {
namespace {

using msgs::read_be32;
using msgs::read_be64;

template <typename Msg>
std::string check_hash(const void* data, int size) {
  if (size < 8) return "message of " + std::to_string(size) + " bytes is shorter than a fingerprint";
  const int64_t h = read_be64(static_cast<const uint8_t*>(data));
  if (h != Msg::getHash()) {
    std::ostringstream s;
    s << "unknown fingerprint 0x" << std::hex << static_cast<uint64_t>(h) << " (expected "
      << Msg::getTypeName() << " 0x" << static_cast<uint64_t>(Msg::getHash()) << ")";
    return s.str();
  }
  return "";
}

template <typename Msg>
std::string decode(const void* data, int size, Msg& msg) {
  std::string why = check_hash<Msg>(data, size);
  if (!why.empty()) return why;
  try {
    const int n = msg.decode(data, 0, size);
    if (n < 0) return "truncated or malformed " + std::string(Msg::getTypeName());
    if (n != size) return "trailing bytes after " + std::string(Msg::getTypeName());
  } catch (const std::exception& e) {
    return std::string("undecodable ") + Msg::getTypeName() + ": " + e.what();
  }
  return "";
}

}  // namespace

std::string decode_arm_command(const void* data, int size, ArmCommand& out) {
  std::string why = check_hash<iiwa_command_t>(data, size);
  if (!why.empty()) return why;
  // Check the array sizes before the generated decoder allocates them.
  const auto* p = static_cast<const uint8_t*>(data);
  if (size < 8 + 8 + 4) return "truncated iiwa_command_t";
  const int32_t nj = read_be32(p + 16);
  if (nj != 0 && nj != kNumJoints)
    return "num_joints = " + std::to_string(nj) + " (expected 7, or 0 for torque-only)";
  const int off = 20 + 8 * nj;
  if (size < off + 4) return "truncated iiwa_command_t";
  const int32_t nt = read_be32(p + off);
  if (nt != 0 && nt != kNumJoints)
    return "num_torques = " + std::to_string(nt) + " (expected 7, or 0 for position)";
  iiwa_command_t msg;
  why = decode(data, size, msg);
  if (!why.empty()) return why;
  out.utime = msg.utime;
  out.has_positions = nj == kNumJoints;
  out.has_torques = nt == kNumJoints;
  for (int i = 0; i < kNumJoints; ++i) {
    out.q_rad(i) = out.has_positions ? msg.joint_position[i] : 0.0;
    out.tau_nm(i) = out.has_torques ? msg.joint_torque[i] : 0.0;
  }
  return "";
}

std::string decode_wsg_command(const void* data, int size, WsgCommand& out) {
  schunk_wsg_command_t msg{};
  std::string why = decode(data, size, msg);
  if (!why.empty()) return why;
  out.utime = msg.utime;
  out.target_mm = msg.target_position_mm;
  out.force_n = msg.force;
  return "";
}

std::string decode_control(const void* data, int size, ControlRequest& out) {
  sim_control_t msg{};
  std::string why = decode(data, size, msg);
  if (!why.empty()) return why;
  if (msg.type < 0 || msg.type > sim_control_t::TYPE_LAUNCH_TO_GRIPPER)
    return "unknown SIM_CONTROL type " + std::to_string(msg.type);
  out.utime = msg.utime;
  out.type = static_cast<ControlType>(msg.type);
  out.ball_id = msg.ball_id;
  out.pos = Eigen::Vector3d(msg.position[0], msg.position[1], msg.position[2]);
  out.vel = Eigen::Vector3d(msg.velocity[0], msg.velocity[1], msg.velocity[2]);
  out.seed = msg.seed;
  return "";
}

// Decodes a message whose one string's 4-byte length sits at byte `at`: the generated decoder trusts the
// length's sign (INT_MIN would read 2 GB past the buffer), so it is checked against the bytes first.
template <typename Msg>
std::string decode_with_string(const void* data, int size, int at, const char* field, Msg& msg) {
  std::string why = check_hash<Msg>(data, size);
  if (!why.empty()) return why;
  if (size < at + 4) return std::string("truncated ") + Msg::getTypeName();
  const int32_t len = read_be32(static_cast<const uint8_t*>(data) + at);
  if (len < 1 || len > size - at - 4)
    return std::string(field) + " string length " + std::to_string(len) + " does not fit";
  return decode(data, size, msg);
}

std::string decode_feed_request(const void* data, int size, ControlRequest& out) {
  ball_feed_request_t msg{};
  // fingerprint, utime, request_id, position[3], velocity[3], then `what`
  std::string why = decode_with_string(data, size, 72, "what", msg);
  if (!why.empty()) return why;
  out.utime = msg.utime;
  out.type = ControlType::kLaunch;
  out.ball_id = -1;
  out.pos = Eigen::Vector3d(msg.position[0], msg.position[1], msg.position[2]);
  out.vel = Eigen::Vector3d(msg.velocity[0], msg.velocity[1], msg.velocity[2]);
  out.seed = 0;
  return "";
}

std::string decode_ack(const void* data, int size, int64_t& utime, std::string& participant) {
  lockstep_ack_t msg{};
  std::string why = decode_with_string(data, size, 16, "participant", msg);  // fingerprint, utime, then it
  if (!why.empty()) return why;
  utime = msg.utime;
  participant = msg.participant;
  return "";
}

iiwa_status_t make_iiwa_status() {
  iiwa_status_t s;
  s.utime = 0;
  s.num_joints = kNumJoints;
  for (auto* v :
       {&s.joint_position_measured, &s.joint_velocity_estimated, &s.joint_position_commanded,
        &s.joint_position_ipo, &s.joint_torque_measured, &s.joint_torque_commanded, &s.joint_torque_external})
    v->assign(kNumJoints, 0.0);
  return s;
}

void to_lcm(const ArmStatus& s, iiwa_status_t& out) {
  if (out.num_joints != kNumJoints) out = make_iiwa_status();
  out.utime = s.utime;
  for (int i = 0; i < kNumJoints; ++i) {
    out.joint_position_measured[i] = s.q_rad(i);
    out.joint_velocity_estimated[i] = s.qd_est_rad_s(i);
    out.joint_position_commanded[i] = s.q_commanded_rad(i);
    out.joint_position_ipo[i] = s.ipo_valid ? s.q_commanded_rad(i) : std::numeric_limits<double>::quiet_NaN();
    out.joint_torque_measured[i] = s.tau_measured_nm(i);
    out.joint_torque_commanded[i] = s.tau_commanded_nm(i);
    out.joint_torque_external[i] = s.tau_external_nm(i);
  }
}

void to_lcm(const WsgStatus& s, schunk_wsg_status_t& out) {
  out.utime = s.utime;
  out.actual_position_mm = s.position_mm;
  out.actual_force = s.force_n;
  out.actual_speed_mm_per_s = s.speed_mm_s;
}

void to_lcm(const FriState& s, fri_state_t& out) {
  out.utime = s.utime;
  out.session_state = static_cast<int8_t>(s.session);
  out.connection_quality = static_cast<int8_t>(s.quality);
  out.command_mode = static_cast<int8_t>(s.mode);
  out.brakes_engaged = s.brakes;
  out.fault = static_cast<int8_t>(s.fault);
  out.fault_detail = s.fault_detail;
  out.command_age_ms = s.command_age_ms;
}

void to_lcm(int64_t utime, const std::vector<BallState>& balls, ball_truth_t& out) {
  const int n = static_cast<int>(balls.size());
  out.utime = utime;
  out.num_balls = n;
  out.id.resize(n);
  out.position.resize(n);
  out.velocity.resize(n);
  out.radius.resize(n);
  out.phase.resize(n);
  for (int i = 0; i < n; ++i) {
    out.id[i] = balls[i].id;
    out.position[i].resize(3);
    out.velocity[i].resize(3);
    for (int k = 0; k < 3; ++k) {
      out.position[i][k] = balls[i].pos(k);
      out.velocity[i][k] = balls[i].vel(k);
    }
    out.radius[i] = balls[i].radius_m;
    out.phase[i] = static_cast<int8_t>(balls[i].phase);
  }
}

void to_ball_states(int64_t utime, const std::vector<BallState>& balls, ball_state_t& out) {
  out.utime = utime;
  out.source = "truth";
  out.id.clear();
  out.position.clear();
  out.velocity.clear();
  out.covariance.clear();
  out.quality.clear();
  out.held.clear();
  for (const auto& b : balls) {
    if (b.phase != BallPhase::kFlight && b.phase != BallPhase::kHeld) continue;
    out.id.push_back(b.id);
    out.position.push_back({b.pos(0), b.pos(1), b.pos(2)});
    out.velocity.push_back({b.vel(0), b.vel(1), b.vel(2)});
    out.covariance.push_back(std::vector<double>(36, 0.0));
    out.quality.push_back(1.0);
    out.held.push_back(b.phase == BallPhase::kHeld);
  }
  out.num_balls = static_cast<int32_t>(out.id.size());
}

void to_lcm(const SimEvent& e, sim_event_t& out) {
  out.utime = e.utime;
  out.type = static_cast<int8_t>(e.type);
  out.ball_id = e.ball_id;
  out.other_id = e.other_id;
  for (int k = 0; k < 3; ++k) {
    out.position[k] = e.pos(k);
    out.velocity[k] = e.vel(k);
  }
  out.detail = e.detail;
}

iiwa_command_t to_lcm(const ArmCommand& c) {
  iiwa_command_t m;
  m.utime = c.utime;
  m.num_joints = c.has_positions ? kNumJoints : 0;
  m.joint_position.assign(c.q_rad.data(), c.q_rad.data() + m.num_joints);
  m.num_torques = c.has_torques ? kNumJoints : 0;
  m.joint_torque.assign(c.tau_nm.data(), c.tau_nm.data() + m.num_torques);
  return m;
}

}  // namespace juggler::sim

#include "daemon/controller/translate.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "msgs/wire.hpp"

namespace juggler::controller {

namespace {
using msgs::read_be32;
using msgs::read_be64;
}  // namespace

bool check_status_bytes(const void* data, int size, char* why, int len) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  constexpr int kSize = 8 + 8 + 4 + 7 * kNumJoints * 8;  // hash, utime, num_joints, 7 arrays of 7 doubles
  if (size < 8 || read_be64(p) != iiwa_status_t::getHash()) {
    std::snprintf(why, len, "IIWA_STATUS: not an iiwa_status_t (fingerprint or length %d)", size);
    return false;
  }
  if (size < 20 || read_be32(p + 16) != kNumJoints) {
    std::snprintf(why, len, "IIWA_STATUS: num_joints %d, expected %d", size < 20 ? -1 : read_be32(p + 16),
                  kNumJoints);
    return false;
  }
  if (size != kSize) {
    std::snprintf(why, len, "IIWA_STATUS: %d bytes, a 7-joint status has %d (truncated or trailing bytes)",
                  size, kSize);
    return false;
  }
  return true;
}

std::int64_t status_utime(const void* data) { return read_be64(static_cast<const std::uint8_t*>(data) + 8); }

std::string check_plan_bytes(const void* data, int size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  int pos = 0;
  auto need = [&](std::int64_t n) { return n >= 0 && pos + n <= size; };
  auto count = [&](const char* what, std::int64_t elem_bytes, std::int32_t& n) -> std::string {
    if (!need(4)) return std::string("PLAN: truncated before ") + what;
    n = read_be32(p + pos);
    pos += 4;
    if (n < 0 || !need(static_cast<std::int64_t>(n) * elem_bytes))
      return std::string("PLAN: ") + what + " = " + std::to_string(n) + " does not fit the message";
    return "";
  };
  if (size < 8 || read_be64(p) != plan_t::getHash()) return "PLAN: not a plan_t (fingerprint or length)";
  pos = 8;
  if (!need(16)) return "PLAN: truncated";
  pos += 16;  // utime, plan_id
  std::int32_t ns = 0, n = 0;
  if (auto e = count("num_segments", 8 + 8 + 4 + 4 + 4, ns); !e.empty()) return e;
  for (std::int32_t i = 0; i < ns; ++i) {
    if (!need(20)) return "PLAN: truncated segment";
    pos += 20;  // segment_id, start_utime, degree
    if (auto e = count("num_knots", 8, n); !e.empty()) return e;
    pos += 8 * n;
    if (auto e = count("num_control_points", 8 * kNumJoints, n); !e.empty()) return e;
    pos += 8 * kNumJoints * n;
  }
  if (auto e = count("num_events", 8 + 8 + 8 + 4 + 1, n); !e.empty()) return e;
  pos += 29 * n;
  if (!need(8)) return "PLAN: truncated";
  pos += 8;
  if (pos != size) return "PLAN: " + std::to_string(size - pos) + " trailing bytes";
  return "";
}

bool from_lcm(const iiwa_status_t& m, RobotState& out, char* why, int len) {
  const std::vector<double>* arrays[] = {&m.joint_position_measured,  &m.joint_velocity_estimated,
                                         &m.joint_position_commanded, &m.joint_position_ipo,
                                         &m.joint_torque_measured,    &m.joint_torque_commanded,
                                         &m.joint_torque_external};
  static const char* const names[] = {
      "joint_position_measured", "joint_velocity_estimated", "joint_position_commanded", "joint_position_ipo",
      "joint_torque_measured",   "joint_torque_commanded",   "joint_torque_external"};
  bool sizes_ok = m.num_joints == kNumJoints;
  for (const auto* a : arrays) sizes_ok = sizes_ok && a->size() == kNumJoints;
  if (!sizes_ok) {
    std::snprintf(why, len, "IIWA_STATUS: num_joints %d, expected %d", m.num_joints, kNumJoints);
    return false;
  }
  if (m.utime < 0 &&
      m.utime != -1) {  // -1: the driver's clock filter has not settled (a status all the same)
    std::snprintf(why, len, "IIWA_STATUS: negative utime %lld", static_cast<long long>(m.utime));
    return false;
  }
  constexpr int kIpo =
      3;  // joint_position_ipo: all finite (commanding) or all NaN (not), as the driver sends it
  for (int a = 0; a < 7; ++a)
    for (int j = 0; j < kNumJoints; ++j)
      if (a != kIpo && !std::isfinite((*arrays[a])[j])) {
        std::snprintf(why, len, "IIWA_STATUS: %s[%d] is not finite", names[a], j);
        return false;
      }
  int finite_ipo = 0, nan_ipo = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const double v = m.joint_position_ipo[j];
    finite_ipo += std::isfinite(v) ? 1 : 0;
    nan_ipo += std::isnan(v) ? 1 : 0;
  }
  if (finite_ipo != kNumJoints && nan_ipo != kNumJoints) {
    std::snprintf(why, len,
                  "IIWA_STATUS: joint_position_ipo neither all finite nor all NaN (%d finite, %d NaN)",
                  finite_ipo, nan_ipo);
    return false;
  }
  out.commanding = finite_ipo == kNumJoints;
  out.utime = m.utime;
  std::memcpy(out.q.data(), m.joint_position_measured.data(), sizeof(double) * kNumJoints);
  std::memcpy(out.qd.data(), m.joint_velocity_estimated.data(), sizeof(double) * kNumJoints);
  return true;
}

iiwa_command_t make_command_message() {
  iiwa_command_t m;
  m.utime = 0;
  m.num_joints = kNumJoints;
  m.joint_position.assign(kNumJoints, 0.0);
  m.num_torques = kNumJoints;
  m.joint_torque.assign(kNumJoints, 0.0);
  return m;
}

void to_lcm(const Command& c, iiwa_command_t& m) {
  m.utime = c.utime;
  std::memcpy(m.joint_position.data(), c.q_rad.data(), sizeof(double) * kNumJoints);
  std::memcpy(m.joint_torque.data(), c.tau_nm.data(), sizeof(double) * kNumJoints);
}

void to_lcm(const GripperCommand& g, schunk_wsg_command_t& m) {
  m.utime = g.utime;
  m.target_position_mm = g.width_mm;
  m.force = g.force_n;
}

controller_status_t make_status_message() {
  controller_status_t m{};
  m.last_rejection.reserve(kReasonLength + 1);
  m.last_message_rejection.reserve(kReasonLength + 1);
  m.last_fault.reserve(kReasonLength + 1);
  return m;
}

void to_lcm(const ControllerStatus& s, const LoopTiming& t, controller_status_t& m) {
  m.utime = s.utime;
  m.lifecycle = static_cast<int8_t>(s.lifecycle);
  m.mode = static_cast<int8_t>(s.mode);
  m.active_segment_id = s.active_segment_id;
  m.queued_segments = s.queued_segments;
  for (int j = 0; j < kNumJoints; ++j) {
    m.tracking_error_rad[j] = s.tracking_error_rad(j);
    m.tracking_error_rms_rad[j] =
        s.tracking_samples ? std::sqrt(s.tracking_sq_sum(j) / s.tracking_samples) : 0.0;
    m.desired_position_rad[j] = s.desired_q_rad(j);
  }
  m.period_us_p50 = t.period_us_p50;
  m.period_us_p99 = t.period_us_p99;
  m.period_us_max = t.period_us_max;
  m.compute_us_p50 = t.compute_us_p50;
  m.compute_us_p99 = t.compute_us_p99;
  m.compute_us_max = t.compute_us_max;
  m.cycles = s.cycles;
  m.missed_cycles = s.missed_cycles;
  m.plans_accepted = s.plans_accepted;
  m.plans_rejected = s.plans_rejected;
  m.last_rejection.assign(s.last_rejection, strnlen(s.last_rejection, kReasonLength));
  m.rejected_plan_id = s.rejected_plan_id;
  m.rejection_reason = static_cast<int8_t>(s.rejection_reason);
  m.messages_rejected = s.messages_rejected;
  m.backlog_statuses = s.backlog_statuses;
  m.last_message_rejection.assign(s.last_message_rejection, strnlen(s.last_message_rejection, kReasonLength));
  m.faults = s.faults;
  m.last_fault.assign(s.last_fault, strnlen(s.last_fault, kReasonLength));
  m.holding_ball = s.holding_ball;
  m.activations = s.activations;
  m.robot_commanding = s.robot_commanding;
}

std::string from_lcm(const plan_t& m, PlanInput& out) {
  out = PlanInput();
  out.utime = m.utime;
  out.plan_id = m.plan_id;
  out.held_mass_kg = m.held_mass_kg;
  for (const auto& s : m.segments) {
    SegmentInput in;
    in.segment_id = s.segment_id;
    in.start_utime = s.start_utime;
    in.degree = s.degree;
    in.knots = s.knots;
    in.control_points.resize(s.control_points.size());
    for (std::size_t r = 0; r < s.control_points.size(); ++r)
      for (int j = 0; j < kNumJoints; ++j) in.control_points[r][j] = s.control_points[r][j];
    out.segments.push_back(std::move(in));
  }
  for (std::size_t i = 0; i < m.events.size(); ++i) {
    const auto& e = m.events[i];
    if (e.kind != gripper_event_t::KIND_OPEN && e.kind != gripper_event_t::KIND_CLOSE)
      return "plan " + std::to_string(m.plan_id) + ": gripper event " + std::to_string(i) +
             " has unknown kind " + std::to_string(e.kind);
    GripperEvent g;
    g.utime = e.utime;
    g.width_mm = e.target_width_mm;
    g.force_n = e.force_n;
    g.ball_id = e.ball_id;
    g.close = e.kind == gripper_event_t::KIND_CLOSE;
    out.events.push_back(g);
  }
  return "";
}

plan_t to_lcm(const PlanInput& in) {
  plan_t m;
  m.utime = in.utime;
  m.plan_id = in.plan_id;
  m.held_mass_kg = in.held_mass_kg;
  for (const auto& s : in.segments) {
    spline_segment_t seg;
    seg.segment_id = s.segment_id;
    seg.start_utime = s.start_utime;
    seg.degree = s.degree;
    seg.knots = s.knots;
    seg.num_knots = static_cast<int32_t>(s.knots.size());
    for (const auto& p : s.control_points) seg.control_points.emplace_back(p.begin(), p.end());
    seg.num_control_points = static_cast<int32_t>(s.control_points.size());
    m.segments.push_back(std::move(seg));
  }
  m.num_segments = static_cast<int32_t>(m.segments.size());
  for (const auto& g : in.events) {
    gripper_event_t e;
    e.utime = g.utime;
    e.target_width_mm = g.width_mm;
    e.force_n = g.force_n;
    e.ball_id = g.ball_id;
    e.kind = g.close ? gripper_event_t::KIND_CLOSE : gripper_event_t::KIND_OPEN;
    m.events.push_back(e);
  }
  m.num_events = static_cast<int32_t>(m.events.size());
  return m;
}

}  // namespace juggler::controller

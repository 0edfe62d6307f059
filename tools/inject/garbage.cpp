#include "tools/inject/garbage.hpp"

#include <cmath>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/image_array_t.hpp>
#include <juggler/lockstep_ack_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_control_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>
#include <limits>

namespace juggler::inject {
namespace {

constexpr int kJ = 7;

template <typename Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

void put_be32(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  if (at + 4 > b.size()) return;
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}

iiwa_status_t status_template() {
  iiwa_status_t m;
  m.utime = 1000000;
  m.num_joints = kJ;
  for (auto* v :
       {&m.joint_position_measured, &m.joint_velocity_estimated, &m.joint_position_commanded,
        &m.joint_position_ipo, &m.joint_torque_measured, &m.joint_torque_commanded, &m.joint_torque_external})
    v->assign(kJ, 0.1);
  return m;
}

iiwa_command_t command_template() {
  iiwa_command_t m;
  m.utime = 1000000;
  m.num_joints = kJ;
  m.joint_position.assign(kJ, 0.1);
  m.num_torques = kJ;
  m.joint_torque.assign(kJ, 0.0);
  return m;
}

plan_t plan_template() {
  plan_t m;
  m.utime = 1000000;
  m.plan_id = 1;
  spline_segment_t s;
  s.segment_id = 1;
  s.start_utime = 1100000;
  s.degree = 5;
  const int n = 8;
  for (int i = 0; i < n + 6; ++i) s.knots.push_back(i < 6 ? 0.0 : i >= n ? 1.0 : (i - 5.0) / (n - 5.0));
  s.num_knots = static_cast<std::int32_t>(s.knots.size());
  s.control_points.assign(n, std::vector<double>(kJ, 0.2));
  s.num_control_points = n;
  m.segments.push_back(s);
  m.num_segments = 1;
  gripper_event_t e{};
  e.utime = 1500000;
  e.target_width_mm = 60;
  e.force_n = 40;
  e.ball_id = 0;
  e.kind = gripper_event_t::KIND_CLOSE;
  m.events.push_back(e);
  m.num_events = 1;
  m.held_mass_kg = 0.024;
  return m;
}

ball_state_t ball_state_template() {
  ball_state_t m;
  m.utime = 1000000;
  m.source = "truth";
  m.num_balls = 1;
  m.id = {0};
  m.position = {{0.5, 0.0, 1.0}};
  m.velocity = {{0.0, 0.0, 1.0}};
  m.covariance = {std::vector<double>(36, 0.0)};
  m.quality = {1.0};
  m.held = {false};
  return m;
}

ball_truth_t ball_truth_template() {
  ball_truth_t m;
  m.utime = 1000000;
  m.num_balls = 1;
  m.id = {0};
  m.position = {{0.5, 0.0, 1.0}};
  m.velocity = {{0.0, 0.0, 1.0}};
  m.radius = {0.02};
  m.phase = {ball_truth_t::PHASE_FLIGHT};
  return m;
}

image_array_t camera_template(const std::string& channel) {
  image_array_t m;
  m.header.seq = 1;
  m.header.utime = 1000000;
  m.header.frame_name = channel.size() > 7 ? channel.substr(7) : "front";
  image_t im;
  im.header = m.header;
  im.width = 8;
  im.height = 4;
  im.row_stride = 8 * 4;
  im.size = im.row_stride * im.height;
  im.data.assign(static_cast<std::size_t>(im.size), 0);
  im.bigendian = false;
  im.pixel_format = image_t::PIXEL_FORMAT_DEPTH;
  im.channel_type = image_t::CHANNEL_TYPE_FLOAT32;
  im.compression_method = image_t::COMPRESSION_METHOD_NOT_COMPRESSED;
  m.images.push_back(im);
  m.num_images = 1;
  return m;
}

// Byte offset of an array count (or a string length) in the template's encoding; -1: none (use trailing
// bytes).
int count_offset(const std::string& ch) {
  if (ch == "IIWA_STATUS" || ch == "IIWA_COMMAND" || ch == "BALL_TRUTH" || ch == "LOCKSTEP_ACK" ||
      ch == "PERCEPTION_STATUS" || ch == "PLANNER_STATUS")
    return 16;
  if (ch == "PLAN") return 24;
  if (ch == "BALL_STATE") return 16;           // the source string's length
  if (ch.rfind("CAMERA_", 0) == 0) return 20;  // the frame name's length in the header
  if (ch == "IIWA_FRI_STATE") return 21;
  if (ch == "SIM_EVENT") return 73;
  if (ch == "SIM_STATUS") return 66;
  return -1;
}

}  // namespace

const char* to_string(Flaw f) {
  switch (f) {
    case Flaw::kRandomBytes:
      return "random bytes";
    case Flaw::kWrongFingerprint:
      return "wrong fingerprint";
    case Flaw::kTruncated:
      return "truncated";
    case Flaw::kNonFinite:
      return "non-finite value";
    case Flaw::kOutOfRange:
      return "out-of-range value";
    case Flaw::kWrongSizes:
      return "wrong sizes";
  }
  return "?";
}

std::vector<std::string> project_channels() {
  return {"IIWA_STATUS",  "IIWA_COMMAND", "SCHUNK_WSG_STATUS", "SCHUNK_WSG_COMMAND", "PLAN",
          "BALL_STATE",   "BALL_TRUTH",   "SIM_CONTROL",       "LOCKSTEP_ACK",       "IIWA_FRI_STATE",
          "SIM_EVENT",    "SIM_STATUS",   "CONTROLLER_STATUS", "PLANNER_STATUS",     "PERCEPTION_STATUS",
          "CAMERA_front", "CAMERA_left",  "CAMERA_right"};
}

Flaw GarbageMaker::any_flaw() { return static_cast<Flaw>(pick(kNumFlaws)); }

std::vector<std::uint8_t> GarbageMaker::random_bytes() {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(pick(600)));
  for (auto& x : b) x = static_cast<std::uint8_t>(rng_());
  return b;
}

double GarbageMaker::bad_double(bool non_finite) {
  if (non_finite) {
    const double v[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::signaling_NaN()};
    return v[pick(4)];
  }
  const double v[] = {1e3, -1e3, 1e9, -1e300, 1e300};
  return v[pick(5)];
}

std::vector<std::uint8_t> GarbageMaker::valid(const std::string& ch) {
  if (ch == "IIWA_STATUS") return encode(status_template());
  if (ch == "IIWA_COMMAND") return encode(command_template());
  if (ch == "SCHUNK_WSG_STATUS") return encode(schunk_wsg_status_t{1000000, 50.0, 0.0, 0.0});
  if (ch == "SCHUNK_WSG_COMMAND") return encode(schunk_wsg_command_t{1000000, 50.0, 40.0});
  if (ch == "PLAN") return encode(plan_template());
  if (ch == "BALL_STATE") return encode(ball_state_template());
  if (ch == "BALL_TRUTH") return encode(ball_truth_template());
  if (ch == "SIM_CONTROL") {
    sim_control_t m{};
    m.utime = 1000000;
    m.type = sim_control_t::TYPE_PERTURB;
    m.ball_id = 0;
    return encode(m);
  }
  if (ch == "LOCKSTEP_ACK") {
    lockstep_ack_t m;
    m.utime = 1000000;
    m.participant = "planner";
    return encode(m);
  }
  if (ch.rfind("CAMERA_", 0) == 0) return encode(camera_template(ch));
  if (ch == "IIWA_FRI_STATE") {
    fri_state_t m{};
    m.utime = 1000000;
    m.fault_detail = "";
    return encode(m);
  }
  if (ch == "SIM_EVENT") {
    sim_event_t m{};
    m.utime = 1000000;
    m.ball_id = m.other_id = -1;
    m.detail = "x";
    return encode(m);
  }
  if (ch == "SIM_STATUS") {
    sim_status_t m{};
    m.utime = 1000000;
    return encode(m);
  }
  if (ch == "CONTROLLER_STATUS") {
    controller_status_t m{};
    m.utime = 1000000;
    return encode(m);
  }
  if (ch == "PLANNER_STATUS") {
    planner_status_t m{};
    m.utime = 1000000;
    return encode(m);
  }
  if (ch == "PERCEPTION_STATUS") {
    perception_status_t m{};
    m.utime = 1000000;
    return encode(m);
  }
  return random_bytes();
}

std::vector<std::uint8_t> GarbageMaker::bad_values(const std::string& ch, bool nf) {
  const double bad = bad_double(nf);
  if (ch == "IIWA_STATUS") {
    auto m = status_template();
    std::vector<double>* arrays[] = {&m.joint_position_measured,  &m.joint_velocity_estimated,
                                     &m.joint_position_commanded, &m.joint_position_ipo,
                                     &m.joint_torque_measured,    &m.joint_torque_commanded,
                                     &m.joint_torque_external};
    if (nf)
      (*arrays[pick(7)])[pick(kJ)] = bad;
    else if (pick(3) == 0)
      m.utime = -1 - pick(1000000);
    else
      (*arrays[pick(2)])[pick(kJ)] = bad;  // measured position or velocity far beyond anything physical
    return encode(m);
  }
  if (ch == "IIWA_COMMAND") {
    auto m = command_template();
    if (!nf && pick(3) == 0)
      m.utime = pick(2) ? -1 - pick(1000000) : std::int64_t{1} << 60;
    else
      (pick(2) || !nf ? m.joint_position : m.joint_torque)[pick(kJ)] = bad;
    return encode(m);
  }
  if (ch == "SCHUNK_WSG_STATUS") {
    schunk_wsg_status_t m{1000000, 50.0, 0.0, 0.0};
    if (nf)
      (pick(3) == 0 ? m.actual_position_mm : pick(2) ? m.actual_force : m.actual_speed_mm_per_s) = bad;
    else
      m.utime = -1 - pick(1000000);
    return encode(m);
  }
  if (ch == "SCHUNK_WSG_COMMAND") {
    schunk_wsg_command_t m{1000000, 50.0, 40.0};
    if (pick(2))
      m.target_position_mm = nf ? bad : (pick(2) ? 111 + pick(10000) : -1 - pick(1000));
    else
      m.force = nf ? bad : (pick(2) ? 81 + pick(10000) : -1 - pick(1000));
    return encode(m);
  }
  if (ch == "PLAN") {
    auto m = plan_template();
    auto& s = m.segments[0];
    if (nf) {
      if (pick(2))
        s.knots[pick(static_cast<int>(s.knots.size()))] = bad;
      else
        s.control_points[pick(s.num_control_points)][pick(kJ)] = bad;
    } else {
      switch (pick(4)) {
        case 0:
          s.control_points[pick(s.num_control_points)][pick(kJ)] = bad;
          break;  // beyond the ranges
        case 1:
          std::swap(s.knots[6], s.knots[7]);
          s.knots[6] = 2.0;
          break;  // knots decrease
        case 2:
          s.degree = pick(2) ? 0 : 99;
          break;  // knots vs points
        default:
          m.events[0].target_width_mm = 500 + pick(1000);
          break;  // beyond the stroke
      }
    }
    return encode(m);
  }
  if (ch == "BALL_STATE") {
    auto m = ball_state_template();
    if (nf || pick(2))
      m.position[0][pick(3)] = bad;
    else
      m.utime = -1 - pick(1000000);
    return encode(m);
  }
  if (ch == "BALL_TRUTH") {
    auto m = ball_truth_template();
    if (nf || pick(2))
      m.velocity[0][pick(3)] = bad;
    else
      m.phase[0] = static_cast<std::int8_t>(10 + pick(100));
    return encode(m);
  }
  if (ch == "SIM_CONTROL") {
    sim_control_t m{};
    m.utime = 1000000;
    m.ball_id = 0;
    if (nf) {
      m.type = pick(2) ? sim_control_t::TYPE_LAUNCH : sim_control_t::TYPE_PERTURB;
      (pick(2) ? m.velocity : m.position)[pick(3)] = bad;
      if (m.type == sim_control_t::TYPE_PERTURB) m.velocity[pick(3)] = bad;
    } else {
      switch (pick(4)) {
        case 0:
          m.type = static_cast<std::int8_t>(pick(2) ? 6 + pick(100) : -1 - pick(100));
          break;
        case 1:
          m.type = sim_control_t::TYPE_PERTURB;
          m.velocity[pick(3)] = 1e3;
          break;
        case 2:
          m.type = sim_control_t::TYPE_RESET;
          m.seed = -1 - pick(1000);
          break;
        default:
          m.type = sim_control_t::TYPE_LAUNCH;
          m.ball_id = pick(2) ? -2 - pick(100) : 1000 + pick(100);
          break;
      }
    }
    return encode(m);
  }
  if (ch == "LOCKSTEP_ACK") {
    lockstep_ack_t m;
    m.utime = -1 - pick(1000000);
    const char* names[] = {"planner", "perception", "controller", "no such participant"};
    m.participant = names[pick(4)];
    return encode(m);
  }
  if (ch.rfind("CAMERA_", 0) == 0) {
    auto m = camera_template(ch);
    auto& im = m.images[0];
    switch (pick(4)) {
      case 0:
        im.width = -1 - pick(1000);
        break;
      case 1:
        im.height = 100000 + pick(1000);
        break;
      case 2:
        im.pixel_format = static_cast<std::int8_t>(20 + pick(100));
        break;
      default:
        im.row_stride = 1;
        break;
    }
    return encode(m);
  }
  if (ch == "IIWA_FRI_STATE") {
    fri_state_t m{};
    m.utime = 1000000;
    if (nf)
      m.command_age_ms = bad;
    else
      m.session_state = static_cast<std::int8_t>(10 + pick(100));
    return encode(m);
  }
  if (ch == "SIM_EVENT") {
    sim_event_t m{};
    m.utime = 1000000;
    m.ball_id = m.other_id = -1;
    if (nf)
      m.position[pick(3)] = bad;
    else
      m.type = static_cast<std::int8_t>(20 + pick(100));
    return encode(m);
  }
  if (ch == "SIM_STATUS") {
    sim_status_t m{};
    m.utime = 1000000;
    if (nf)
      m.realtime_factor = bad;
    else
      m.steps = -1 - pick(1000);
    return encode(m);
  }
  if (ch == "CONTROLLER_STATUS") {
    controller_status_t m{};
    m.utime = 1000000;
    if (nf)
      m.tracking_error_rad[pick(kJ)] = bad;
    else
      m.lifecycle = static_cast<std::int8_t>(10 + pick(100));
    return encode(m);
  }
  if (ch == "PLANNER_STATUS") {
    planner_status_t m{};
    m.utime = 1000000;
    if (nf)
      m.solve_ms_p50 = bad;
    else
      m.utime = -1 - pick(1000);
    return encode(m);
  }
  if (ch == "PERCEPTION_STATUS") {
    perception_status_t m{};
    m.utime = 1000000;
    if (nf)
      m.latency_ms_p50 = bad;
    else
      m.num_tracks = -1 - pick(1000);
    return encode(m);
  }
  return random_bytes();
}

std::vector<std::uint8_t> GarbageMaker::wrong_sizes(const std::string& ch) {
  auto b = valid(ch);
  const int at = count_offset(ch);
  if (at < 0 || pick(4) == 0) {  // trailing bytes
    const int extra = 1 + pick(64);
    for (int i = 0; i < extra; ++i) b.push_back(static_cast<std::uint8_t>(rng_()));
    return b;
  }
  const std::int32_t counts[] = {-1,
                                 std::numeric_limits<std::int32_t>::min(),
                                 std::numeric_limits<std::int32_t>::max(),
                                 6,
                                 8,
                                 1000000,
                                 0,
                                 3};
  if (static_cast<std::size_t>(at) + 4 > b.size()) return b;
  std::int32_t was = 0;
  for (int i = 0; i < 4; ++i)
    was = static_cast<std::int32_t>((static_cast<std::uint32_t>(was) << 8) | b[at + i]);
  std::int32_t now = counts[pick(8)];
  if (now == was) now = was + 1 + pick(5);  // always a different count than the bytes hold
  put_be32(b, static_cast<std::size_t>(at), now);
  return b;
}

std::vector<std::uint8_t> GarbageMaker::make(const std::string& channel, Flaw flaw) {
  switch (flaw) {
    case Flaw::kRandomBytes:
      return random_bytes();
    case Flaw::kWrongFingerprint: {
      auto b = valid(channel);
      // another project type's fingerprint (the receiver must not decode it as its own) or a random one
      const std::int64_t others[] = {iiwa_status_t::getHash(),  iiwa_command_t::getHash(),
                                     plan_t::getHash(),         sim_control_t::getHash(),
                                     lockstep_ack_t::getHash(), image_array_t::getHash()};
      std::int64_t h = pick(3) ? others[pick(6)] : static_cast<std::int64_t>(rng_());
      std::int64_t own = 0;
      for (int i = 0; i < 8 && i < static_cast<int>(b.size()); ++i) own = (own << 8) | b[i];
      if (h == own) h = ~h;
      for (int i = 0; i < 8 && i < static_cast<int>(b.size()); ++i)
        b[i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(h) >> (56 - 8 * i));
      return b;
    }
    case Flaw::kTruncated: {
      auto b = valid(channel);
      b.resize(b.empty() ? 0 : static_cast<std::size_t>(pick(static_cast<int>(b.size()))));
      return b;
    }
    case Flaw::kNonFinite:
      return bad_values(channel, true);
    case Flaw::kOutOfRange:
      return bad_values(channel, false);
    case Flaw::kWrongSizes:
      return wrong_sizes(channel);
  }
  return random_bytes();
}

}  // namespace juggler::inject

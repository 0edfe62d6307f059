#include "tools/view/view_state.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/image_array_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "daemon/bus/checked_subscriptions.hpp"  // decode_checked
#include "daemon/controller/translate.hpp"       // IIWA_STATUS, PLAN
#include "daemon/perception/translate.hpp"       // CAMERA_<name>
#include "daemon/planner/translate.hpp"          // BALL_STATE
#include "tools/lcmtypes/lcm_decode.hpp"         // read_fingerprint

namespace juggler::view {

namespace {

// A message of `channel` decoded as Msg when its fingerprint is Msg's: fingerprint, counts and string
// lengths checked against the schema, the whole buffer one message (bus::decode_checked). Sets `why` when the
// fingerprint is Msg's but the bytes are not.
template <class Msg>
bool decode(const void* data, std::size_t size, Msg& out, std::string& why) {
  lcm::ReceiveBuffer rb{};
  rb.data = const_cast<void*>(data);
  rb.data_size = static_cast<uint32_t>(size);
  why = bus::decode_checked(&rb, out);
  return why.empty();
}

constexpr std::int64_t kTruthFresh_us = 500'000;

}  // namespace

const BallSet& ViewState::drawn_balls() const {
  const bool truth_fresh =
      truth.utime >= 0 && (utime < 0 || std::llabs(utime - truth.utime) <= kTruthFresh_us);
  return truth_fresh || estimates.utime < 0 ? truth : estimates;
}

bool ViewState::planned_q(std::int64_t u, JointVector* q_out) const {
  for (const auto& s : plan)
    if (u >= s.begin_utime && u < s.end_utime) {
      *q_out = s.q_at(u);
      return true;
    }
  return false;
}

void splice_plan(std::vector<PlanSegment>& in_force, std::vector<PlanSegment> incoming,
                 std::int64_t now_utime, std::int64_t keep_us) {
  if (!incoming.empty()) {
    const std::int64_t from = incoming.front().begin_utime;
    in_force.erase(std::remove_if(in_force.begin(), in_force.end(),
                                  [&](const PlanSegment& s) { return s.begin_utime >= from; }),
                   in_force.end());
    for (auto& s : in_force) s.end_utime = std::min(s.end_utime, from);
    for (auto& s : incoming) in_force.push_back(std::move(s));
  }
  in_force.erase(std::remove_if(in_force.begin(), in_force.end(),
                                [&](const PlanSegment& s) { return s.end_utime < now_utime - keep_us; }),
                 in_force.end());
}

struct StateFeed::Impl {
  GripperDriverConfig wsg;
  std::vector<perception::CameraModel> cameras;
};

StateFeed::StateFeed(GripperDriverConfig wsg, std::vector<perception::CameraModel> cameras)
    : impl_(std::make_unique<Impl>()) {
  impl_->wsg = wsg;
  impl_->cameras = std::move(cameras);
}

StateFeed::~StateFeed() = default;

const std::vector<perception::CameraModel>& StateFeed::cameras() const { return impl_->cameras; }

void StateFeed::reset() { state_ = ViewState(); }

bool StateFeed::take(const std::string& channel, const void* data, std::size_t size) {
  ViewState& s = state_;
  std::string why;
  auto rejected = [&]() {
    ++s.rejected;
    s.last_rejection = channel + ": " + why;
    return false;
  };
  if (size < 8) return false;
  const int64_t fp = lcmtypes::read_fingerprint(data, size);
  // a channel the viewer knows carrying another type: most often a log recorded with other message
  // definitions (tools/juggler report names the type); counted, so that the panel says why nothing shows
  static const std::map<std::string, std::pair<int64_t, const char*>> kTypes = {
      {"IIWA_STATUS", {iiwa_status_t::getHash(), iiwa_status_t::getTypeName()}},
      {"SCHUNK_WSG_STATUS", {schunk_wsg_status_t::getHash(), schunk_wsg_status_t::getTypeName()}},
      {"BALL_TRUTH", {ball_truth_t::getHash(), ball_truth_t::getTypeName()}},
      {"BALL_STATE", {ball_state_t::getHash(), ball_state_t::getTypeName()}},
      {"PLAN", {plan_t::getHash(), plan_t::getTypeName()}},
      {"PLANNER_STATUS", {planner_status_t::getHash(), planner_status_t::getTypeName()}},
      {"SIM_EVENT", {sim_event_t::getHash(), sim_event_t::getTypeName()}}};
  if (const auto it = kTypes.find(channel); it != kTypes.end() && it->second.first != fp) {
    why = std::string("not a ") + it->second.second + " (other message definitions?)";
    return rejected();
  }

  if (channel == "IIWA_STATUS" && fp == iiwa_status_t::getHash()) {
    iiwa_status_t m;
    if (!decode(data, size, m, why)) return rejected();
    controller::RobotState r;
    char reason[160];
    if (!controller::from_lcm(m, r, reason, sizeof reason)) return why = reason, rejected();
    s.utime = r.utime;
    s.q = r.q;
    s.qd = r.qd;
    for (int j = 0; j < kNumJoints; ++j) s.tau[j] = -m.joint_torque_measured[j];
    s.has_arm = true;
    return true;
  }
  if (channel == "SCHUNK_WSG_STATUS" && fp == schunk_wsg_status_t::getHash()) {
    schunk_wsg_status_t m;
    if (!decode(data, size, m, why)) return rejected();
    if (!std::isfinite(m.actual_position_mm)) return why = "opening not finite", rejected();
    s.gap_mm = impl_->wsg.to_gap_mm(m.actual_position_mm);
    s.has_gripper = true;
    return true;
  }
  if (channel == "BALL_TRUTH" && fp == ball_truth_t::getHash()) {
    ball_truth_t m;
    if (!decode(data, size, m, why)) return rejected();
    s.truth.utime = m.utime;
    s.truth.source = "truth";
    s.truth.balls.clear();
    for (int i = 0; i < m.num_balls; ++i) {
      BallView b;
      b.id = m.id[i];
      b.p = Eigen::Vector3d(m.position[i][0], m.position[i][1], m.position[i][2]);
      b.v = Eigen::Vector3d(m.velocity[i][0], m.velocity[i][1], m.velocity[i][2]);
      b.radius_m = m.radius[i];
      b.in_flight = m.phase[i] == ball_truth_t::PHASE_FLIGHT;
      b.held = m.phase[i] == ball_truth_t::PHASE_HELD;
      if (b.p.allFinite()) s.truth.balls.push_back(b);
    }
    return true;
  }
  if (channel == "BALL_STATE" && fp == ball_state_t::getHash()) {
    ball_state_t m;
    if (!decode(data, size, m, why)) return rejected();
    s.estimates.utime = m.utime;
    s.estimates.source = m.source;
    s.estimates.balls.clear();
    for (const auto& o : planner::from_lcm(m)) {
      BallView b;
      b.id = o.id;
      b.p = o.p;
      b.v = o.v;
      b.in_flight = o.in_flight;
      b.held = o.held;
      if (!s.truth.balls.empty()) b.radius_m = s.truth.balls.front().radius_m;
      if (b.p.allFinite() && b.v.allFinite()) s.estimates.balls.push_back(b);
    }
    return true;
  }
  if (channel == "PLAN" && fp == plan_t::getHash()) {
    plan_t m;
    if (!decode(data, size, m, why)) return rejected();
    controller::PlanInput in;
    why = controller::from_lcm(m, in);
    if (!why.empty()) return rejected();
    std::vector<PlanSegment> segments;
    try {
      for (const auto& seg : in.segments) {
        BSpline::ControlPoints P(static_cast<Eigen::Index>(seg.control_points.size()), kNumJoints);
        for (std::size_t r = 0; r < seg.control_points.size(); ++r)
          for (int j = 0; j < kNumJoints; ++j) P(static_cast<Eigen::Index>(r), j) = seg.control_points[r][j];
        PlanSegment p;
        p.spline = BSpline(seg.degree, seg.knots, std::move(P));
        p.start_utime = seg.start_utime;
        p.begin_utime = seg.start_utime + static_cast<std::int64_t>(std::llround(p.spline.t_begin() * 1e6));
        p.end_utime = seg.start_utime + static_cast<std::int64_t>(std::llround(p.spline.t_end() * 1e6));
        segments.push_back(std::move(p));
      }
    } catch (const std::exception& e) {
      why = e.what();
      return rejected();
    }
    splice_plan(s.plan, std::move(segments), s.utime);
    s.plan_id = in.plan_id;
    return true;
  }
  if (channel == "PLANNER_STATUS" && fp == planner_status_t::getHash()) {
    planner_status_t m;
    if (!decode(data, size, m, why)) return rejected();
    const Eigen::Vector3d p(m.next_catch_position[0], m.next_catch_position[1], m.next_catch_position[2]);
    s.has_catch = m.next_catch_utime > 0 && m.next_catch_ball >= 0 && p.allFinite();
    if (s.has_catch) s.next_catch = PlannedCatch{m.next_catch_utime, m.next_catch_ball, p};
    return true;
  }
  if (channel == "SIM_EVENT" && fp == sim_event_t::getHash()) {
    sim_event_t m;
    if (!decode(data, size, m, why)) return rejected();
    EventMarker e;
    if (m.type == sim_event_t::TYPE_CATCH) {
      e.kind = EventMarker::Kind::kCatch;
      ++s.catches;
    } else if (m.type == sim_event_t::TYPE_RELEASE) {
      e.kind = EventMarker::Kind::kRelease;
      ++s.releases;
    } else if (m.type == sim_event_t::TYPE_DROP) {
      e.kind = EventMarker::Kind::kDrop;
      ++s.drops;
    } else {
      return false;
    }
    e.utime = m.utime;
    e.ball = m.ball_id;
    e.p = Eigen::Vector3d(m.position[0], m.position[1], m.position[2]);
    s.markers.push_back(e);
    while (s.markers.size() > ViewState::kMaxMarkers) s.markers.pop_front();
    return true;
  }
  if (channel.rfind("CAMERA_", 0) == 0 && fp == image_array_t::getHash()) {
    const std::string name = channel.substr(7);
    const auto& cams = impl_->cameras;
    const auto it = std::find_if(cams.begin(), cams.end(),
                                 [&](const perception::CameraModel& c) { return c.name == name; });
    if (it == cams.end()) return false;
    image_array_t m;
    if (!decode(data, size, m, why)) return rejected();
    perception::DecodedFrame f;
    if (!perception::decode_image_array(m, static_cast<int>(it - cams.begin()), *it, f, why))
      return rejected();
    s.cameras[name] = std::move(f);
    return true;
  }
  return false;
}

GripperDriverConfig gripper_driver_of_run(const std::string& dir, std::string* config_path) {
  GripperDriverConfig wsg;
  std::ifstream in(dir + "/commands.json");
  if (!in) return wsg;
  std::string config;
  try {
    const auto cmds = nlohmann::json::parse(in);
    if (cmds.contains("controller")) {
      const auto argv = cmds["controller"].get<std::vector<std::string>>();
      for (std::size_t i = 0; i + 1 < argv.size(); ++i)
        if (argv[i] == "--config") config = argv[i + 1];
    }
  } catch (const std::exception& e) {
    std::cerr << dir << "/commands.json unreadable (" << e.what() << "); finger gap assumed\n";
    return wsg;
  }
  if (config_path) *config_path = config;
  if (!config.empty()) wsg = load_gripper_driver_config(ConfigNode::load_file(config)["gripper"]);
  return wsg;
}

}  // namespace juggler::view

// Messages for the viewer's tests, encoded as the processes send them.
#pragma once

#include <array>
#include <cstdint>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <string>
#include <vector>

#include "daemon/common/bspline.hpp"
#include "daemon/controller/translate.hpp"
#include "tools/view/view_state.hpp"

namespace viewtest {

using juggler::JointVector;
using juggler::kNumJoints;

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

//! The robot the tests draw.
inline const juggler::RobotDescription& robot() {
  static const juggler::RobotDescription r = juggler::load_robot("iiwa7", "manufacturer");
  return r;
}

//! Feeds `m` encoded on `channel`; whether the state took it.
template <class Msg>
bool feed(juggler::view::StateFeed& f, const std::string& channel, const Msg& m) {
  const auto bytes = encode(m);
  return f.take(channel, bytes.data(), bytes.size());
}

//! IIWA_STATUS of the arm at rest at q (measured torque -1 Nm on every joint, as Drake negates it).
inline juggler::iiwa_status_t status(int64_t utime, const JointVector& q) {
  juggler::iiwa_status_t s{};
  s.utime = utime;
  s.num_joints = kNumJoints;
  for (int j = 0; j < kNumJoints; ++j) {
    s.joint_position_measured.push_back(q[j]);
    s.joint_velocity_estimated.push_back(0);
    s.joint_position_commanded.push_back(q[j]);
    s.joint_position_ipo.push_back(q[j]);
    s.joint_torque_measured.push_back(-1.0);
    s.joint_torque_commanded.push_back(-1.0);
    s.joint_torque_external.push_back(0);
  }
  return s;
}

inline juggler::schunk_wsg_status_t wsg(int64_t utime, double mm) {
  juggler::schunk_wsg_status_t w{};
  w.utime = utime;
  w.actual_position_mm = mm;
  return w;
}

struct Ball {
  int id;
  std::array<double, 3> p, v;
};

inline juggler::ball_truth_t truth(int64_t utime, const std::vector<Ball>& balls) {
  juggler::ball_truth_t t{};
  t.utime = utime;
  t.num_balls = static_cast<int32_t>(balls.size());
  for (const auto& b : balls) {
    t.id.push_back(b.id);
    t.position.push_back({b.p[0], b.p[1], b.p[2]});
    t.velocity.push_back({b.v[0], b.v[1], b.v[2]});
    t.radius.push_back(0.02);
    const bool rising_or_falling = b.v[0] != 0 || b.v[1] != 0 || b.v[2] != 0;
    t.phase.push_back(rising_or_falling ? juggler::ball_truth_t::PHASE_FLIGHT
                                        : juggler::ball_truth_t::PHASE_IDLE);
  }
  return t;
}

inline juggler::ball_state_t estimate(int64_t utime, const std::vector<Ball>& balls) {
  juggler::ball_state_t e{};
  e.utime = utime;
  e.source = "perception";
  e.num_balls = static_cast<int32_t>(balls.size());
  for (const auto& b : balls) {
    e.id.push_back(b.id);
    e.position.push_back({b.p[0], b.p[1], b.p[2]});
    e.velocity.push_back({b.v[0], b.v[1], b.v[2]});
    e.covariance.push_back(std::vector<double>(36, 0.0));
    e.quality.push_back(1.0);
    e.held.push_back(false);
  }
  return e;
}

inline juggler::sim_event_t event(int64_t utime, int8_t type, int ball, std::array<double, 3> p) {
  juggler::sim_event_t e{};
  e.utime = utime;
  e.type = type;
  e.ball_id = ball;
  e.other_id = -1;
  for (int i = 0; i < 3; ++i) e.position[i] = p[static_cast<size_t>(i)];
  return e;
}

//! One move of a plan: from `from` to `to` in `duration_s`.
struct Move {
  JointVector from, to;
  double duration_s;
};

//! A PLAN of cubic segments, one per move, back to back from start_utime (rest to rest).
inline juggler::plan_t plan(int64_t plan_id, int64_t start_utime, const std::vector<Move>& moves) {
  juggler::controller::PlanInput in;
  in.utime = start_utime;
  in.plan_id = plan_id;
  int64_t t = start_utime;
  for (size_t i = 0; i < moves.size(); ++i) {
    juggler::controller::SegmentInput s;
    s.segment_id = plan_id * 100 + static_cast<int64_t>(i);
    s.start_utime = t;
    s.degree = 3;
    s.knots = juggler::BSpline::uniform_knots(3, 4, moves[i].duration_s);
    for (const auto* q : {&moves[i].from, &moves[i].from, &moves[i].to, &moves[i].to}) {
      std::array<double, kNumJoints> cp{};
      for (int j = 0; j < kNumJoints; ++j) cp[static_cast<size_t>(j)] = (*q)[j];
      s.control_points.push_back(cp);
    }
    in.segments.push_back(std::move(s));
    t += static_cast<int64_t>(moves[i].duration_s * 1e6);
  }
  return juggler::controller::to_lcm(in);
}

}  // namespace viewtest

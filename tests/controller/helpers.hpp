// Test helpers for the controller: robot, config, smooth rest-to-rest plans, a perfectly tracking "robot".
#pragma once

#include <algorithm>
#include <memory>

#include "daemon/controller/controller.hpp"
#include "daemon/controller/plan.hpp"

namespace juggler::test {

using namespace juggler::controller;

inline RobotDescription robot7() { return load_robot("iiwa7", "manufacturer"); }
inline ControllerConfig config() {
  return load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/controller.yaml");
}

//! A degree-5 segment from rest at q0 to rest at q1 over `duration_s`, starting at `start_utime`.
inline SegmentInput rest_to_rest(std::int64_t id, std::int64_t start_utime, const JointVector& q0,
                                 const JointVector& q1, double duration_s, int n = 12) {
  SegmentInput s;
  s.segment_id = id;
  s.start_utime = start_utime;
  s.degree = 5;
  s.knots = BSpline::uniform_knots(5, n, duration_s);
  for (int i = 0; i < n; ++i) {
    // three equal points at each end: zero velocity and acceleration there; smoothstep in between
    double a = std::clamp((i - 2.0) / (n - 5.0), 0.0, 1.0);
    a = a * a * (3 - 2 * a);
    std::array<double, kNumJoints> p;
    for (int j = 0; j < kNumJoints; ++j) p[j] = q0(j) + a * (q1(j) - q0(j));
    s.control_points.push_back(p);
  }
  return s;
}

//! A one-segment plan.
inline PlanInput one_segment_plan(std::int64_t plan_id, const SegmentInput& s) {
  PlanInput p;
  p.plan_id = plan_id;
  p.utime = s.start_utime;
  p.segments.push_back(s);
  return p;
}

//! A status at `utime` with the arm at q (at rest unless qd given).
inline RobotState state(std::int64_t utime, const JointVector& q,
                        const JointVector& qd = JointVector::Zero()) {
  RobotState s;
  s.utime = utime;
  s.q = q;
  s.qd = qd;
  return s;
}

//! A home pose well inside the ranges.
inline JointVector home() {
  JointVector q;
  q << 0.0, 0.4, 0.0, -1.2, 0.0, 0.8, 0.0;
  return q;
}

}  // namespace juggler::test

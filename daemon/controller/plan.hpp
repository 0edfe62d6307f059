// Plans as the controller takes them: PlanInput (translated from PLAN, no LCM types) is checked and turned
// into a PreparedPlan (B-splines built, limits checked) OUTSIDE the real-time loop; the loop only splices.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "daemon/common/bspline.hpp"
#include "daemon/controller/controller_config.hpp"
#include "daemon/controller/controller_types.hpp"

namespace juggler::controller {

constexpr int kMaxSegmentsPerPlan = 16;  //!< segments in one PLAN
constexpr int kMaxEventsPerPlan = 16;    //!< gripper events in one PLAN
constexpr int kMaxControlPoints = 2000;  //!< control points in one segment

//! One spline segment as received.
struct SegmentInput {
  std::int64_t segment_id = 0;
  std::int64_t start_utime = 0;  //!< [us] robot clock at t = 0
  int degree = 0;
  std::vector<double> knots;                                   //!< [s]
  std::vector<std::array<double, kNumJoints>> control_points;  //!< [rad]
};

//! One PLAN as received.
struct PlanInput {
  std::int64_t utime = 0;
  std::int64_t plan_id = 0;
  std::vector<SegmentInput> segments;
  std::vector<GripperEvent> events;  //!< holds_mass is set by prepare_plan
  double held_mass_kg = 0;
};

//! One checked segment: active on [begin_utime, end_utime) of the robot clock.
struct PreparedSegment {
  std::int64_t segment_id = 0;
  std::int64_t start_utime = 0;  //!< [us] t = 0 of the spline
  std::int64_t begin_utime = 0;  //!< [us] start_utime + t_begin
  std::int64_t end_utime = 0;    //!< [us] start_utime + t_end
  BSpline spline;
  //! Real-time: the sample at robot time `utime` [us].
  JointSample sample(std::int64_t utime, int order = 2) const {
    return spline.evaluate((utime - start_utime) * 1e-6, order);
  }
};

//! A plan ready to be spliced (or, with `rejection` set, to be reported as rejected).
struct PreparedPlan {
  std::int64_t utime = 0;
  std::int64_t plan_id = 0;
  std::vector<PreparedSegment> segments;  //!< in start order
  std::vector<GripperEvent> events;       //!< in time order
  double held_mass_kg = 0;
  std::string rejection;                      //!< empty when structurally valid
  RejectReason reason = RejectReason::kNone;  //!< with `rejection`: kMalformed or kLimits
};

//! Not real-time: checks sizes, knots, finiteness, segment continuity, ranges and profile limits of a plan
//! and builds its splines. Never throws on bad input: the reason is in the result's `rejection`.
std::unique_ptr<PreparedPlan> prepare_plan(const PlanInput& in, const ControllerConfig& config,
                                           const RobotDescription& robot);

//! Continuity of two samples within the splice tolerances; "" or the reason (e.g. "joint 3 velocity
//! jumps...").
std::string splice_mismatch(const JointSample& from, const JointSample& to, const ControllerConfig& config);

//! Real-time variant of splice_mismatch: writes the reason into `why` (may be null); true when continuous.
bool splice_continuous(const JointSample& from, const JointSample& to, const ControllerConfig& config,
                       char* why, int why_len);

}  // namespace juggler::controller

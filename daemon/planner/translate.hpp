// LCM <-> planner core translation for juggler-planner (the core never sees generated types).
#pragma once

#include <juggler/ball_feed_request_t.hpp>
#include <juggler/ball_state_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <string>
#include <vector>

#include "daemon/planner/ball_book.hpp"
#include "daemon/planner/juggle_supervisor.hpp"
#include "daemon/planner/plan.hpp"

namespace juggler::planner {

//! The measured arm state from IIWA_STATUS.
struct ArmState {
  int64_t utime = 0;
  JointVector q = JointVector::Zero(), qd = JointVector::Zero();
};

//! "" or the reason the status is unusable.
std::string from_lcm(const iiwa_status_t& m, ArmState* out);
//! Ball observations of a BALL_STATE message.
std::vector<BallObservation> from_lcm(const ball_state_t& m);

//! A PLAN message: one spline_segment_t per piece (start_utime = piece start), the gripper events.
plan_t to_lcm(const Plan& plan, int64_t plan_id, int64_t* next_segment_id, int64_t now_utime,
              double held_mass_kg);

//! A BALL_FEED_REQUEST for the cell's ball feeder.
ball_feed_request_t to_lcm(const FeedRequest& f, int64_t request_id, int64_t utime);

//! Robot-clock microseconds of seconds (rounded).
inline int64_t to_utime(double t_s) { return static_cast<int64_t>(std::llround(t_s * 1e6)); }
//! Seconds of robot-clock microseconds.
inline double to_seconds(int64_t utime) { return utime * 1e-6; }

}  // namespace juggler::planner

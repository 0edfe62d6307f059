// A planned motion: timed B-spline pieces of the joints, gripper events and the ball-tracking windows
// (where the grasp point must move with a ball), plus the checker that samples it against every limit.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "daemon/common/bspline.hpp"
#include "daemon/common/robot_description.hpp"
#include "daemon/common/robot_kdl.hpp"
#include "daemon/planner/ballistics.hpp"
#include "daemon/planner/trajopt.hpp"

namespace juggler::planner {

//! One piece of a plan: a spline whose local time 0 is at absolute time t0_s (robot clock, seconds).
struct PlanPiece {
  double t0_s = 0;
  BSpline spline;
  bool holding = false;  //!< a ball is in the hand over this piece (adds its mass to the dynamics)
  std::string label;     //!< "to-catch", "catch", "dwell", "release", "return", "stop", "move", "hold"
  double t1_s() const { return t0_s + spline.t_end(); }
};

//! A timed gripper command.
struct GripperEvent {
  double t_s = 0;       //!< [s] robot clock at which the command is sent
  bool close = false;   //!< close on a ball (else open)
  double width_mm = 0;  //!< [mm] target opening
  double force_n = 0;   //!< [N]
  int ball_id = -1;
};

//! An interval over which the fingers move (closing on a ball, or opening to let it go): the ball must stay
//! inside a box around the grasp point (gripper frame: x the fingers' closing axis, y across the pads, z the
//! gripper axis), and for `clear_s` before a catch window / after a release window it must not touch the
//! palm or the open fingers.
struct TrackWindow {
  double t0_s = 0, t1_s = 0;
  BallFlight ball;
  int ball_id = -1;
  bool is_catch = false;  //!< catch (fingers closing) or release (fingers opening)
  Eigen::Vector3d box_m =
      Eigen::Vector3d::Zero();  //!< [m] half extents (zero: within the checker's tracking tolerance)
  double clear_s = 0;           //!< [s] ball clear of the gripper this long before (catch) / after (release)
  double opening_m =
      0.05;  //!< [m] finger opening during that clearance interval (at its start, for a release)
  //! [m/s] a release's fingers still opening after the pads let go: opening_m + rate (t - t1_s), up to
  //! opening_max_m (0: a constant opening)
  double opening_rate_mps = 0;
  double opening_max_m = 0.09;
  double opening_at(double t_s) const {
    return opening_rate_mps > 0 ? std::min(opening_max_m, opening_m + opening_rate_mps * (t_s - t1_s))
                                : opening_m;
  }
};

//! A complete plan from pieces.front().t0_s to the end of the last piece.
struct Plan {
  std::vector<PlanPiece> pieces;
  std::vector<GripperEvent> events;
  std::vector<TrackWindow> windows;
  double t_begin() const { return pieces.empty() ? 0 : pieces.front().t0_s; }
  double t_end() const { return pieces.empty() ? 0 : pieces.back().t1_s(); }
  //! Index of the piece in force at t (the last whose start is <= t).
  int piece_at(double t_s) const;
  //! q, qd, qdd at t_s (clamped to the plan).
  JointSample sample(double t_s, int order = 2) const;
  bool holding_at(double t_s) const;
};

//! Limits at which the checker counts a violation, and its tolerances.
struct CheckOptions {
  double dt_s = 1e-3;                    //!< sampling period (1 kHz)
  double tracking_tolerance_m = 1e-3;    //!< grasp point vs ball inside windows
  double continuity_tolerance = 1e-6;    //!< q [rad], qd [rad/s], qdd [rad/s^2] jumps at piece joins
  double floor_clearance_m = -INFINITY;  //!< [m] every link capsule and the gripper body this far above the
                                         //!< floor (-inf: not checked)
};

//! Outcome of a check; margins are min over samples of 1 - |value| / limit (negative: broken).
struct CheckReport {
  int samples = 0;
  int violations = 0;
  double margin_position = 1, margin_velocity = 1, margin_acceleration = 1, margin_torque = 1;
  double max_tracking_error_m = 0;     //!< [m] largest ball offset from the grasp point inside the windows
  double max_window_ratio = 0;         //!< largest offset / box (or gripper penetration + 1) over the windows
  double min_floor_clearance_m = 1e9;  //!< [m] lowest point of the arm and gripper above the floor
  double max_discontinuity = 0;
  LimitKind binding = LimitKind::None;  //!< the kind with the smallest margin
  int binding_joint = -1;
  std::string first_violation;  //!< e.g. "t=0.412 s: velocity joint 4 |qd| 2.31 > 2.27 rad/s"
  bool ok() const { return violations == 0; }
};

//! Samples plans against the hard joint ranges, speed, acceleration and torque limits of a profile.
class LimitChecker {
 public:
  LimitChecker(const RobotDescription& robot, double ball_mass_kg, double ball_radius_m);
  //! Checks the plan on [t_from, t_to] (whole plan when t_to <= t_from) every options.dt_s.
  CheckReport check(const Plan& plan, const CheckOptions& options = {}, double t_from = 0, double t_to = 0);
  //! Only the torques of a plan, every dt_s: the smallest margin 1 - |tau| / tau_max and its joint.
  double torque_margin(const Plan& plan, double t_from, double t_to, double dt_s, int* joint = nullptr);
  //! [m] height above the floor of the lowest point of the link capsules and the gripper body at q.
  double floor_clearance(const JointVector& q);
  //! The smallest floor clearance of a plan over [t_from, t_to], every dt_s (and the time of it).
  double min_floor_clearance(const Plan& plan, double t_from, double t_to, double dt_s,
                             double* at_s = nullptr);
  //! One window of a plan every dt_s: max over samples of |offset_i| / box_i inside the window and of
  //! 1 + penetration / radius (ball into palm or fingers) over the clearance interval; <= 1 is good.
  //! `t_worst` and `offset_m` (gripper frame) receive the worst sample.
  double window_ratio(const Plan& plan, const TrackWindow& w, double dt_s, double tracking_tolerance_m,
                      double* t_worst = nullptr, Eigen::Vector3d* offset_m = nullptr);

 private:
  //! [m] depth of a ball (centre `e` in the grasp frame) into the palm or a finger at `opening_m` (<= 0:
  //! clear).
  double penetration(const Eigen::Vector3d& e, double opening_m) const;
  RobotDescription robot_;
  RobotKinematics empty_, held_;
  double ball_radius_m_;
  std::vector<Eigen::Isometry3d> frames_;
};

}  // namespace juggler::planner

// The juggling planner core: the nominal pattern (throw and catch configurations, ballistic velocities,
// beat and dwell, gripper windows), its steady-state cycle, and re-planning from a measured ball flight:
// splice state -> catch (time chosen in a window, configuration by differential IK) -> dwell -> the
// nominal throw -> return -> nominal catch -> stop and hold (so every plan ends at rest, safely).
#pragma once

#include <string>
#include <vector>

#include "daemon/common/finger_motion.hpp"
#include "daemon/planner/arm.hpp"
#include "daemon/planner/ballistics.hpp"
#include "daemon/planner/plan.hpp"
#include "daemon/planner/trajopt.hpp"

namespace juggler::planner {

//! Finger timing of the WSG 50 under its gripper profile (from rest).
struct GripperTiming {
  double ball_diameter_mm = 40;
  double open_width_mm = 50;      //!< [mm] opening while waiting for a ball
  double release_width_mm = 90;   //!< [mm] opening when letting a ball go (room while it rises out)
  double grip_width_mm = 34;      //!< [mm] closing target (squeezes the ball)
  double release_gap_mm = 6;      //!< [mm] total finger gap at which a released ball is free
  double force_n = 40;            //!< [N]
  FingerMotion motion;            //!< the gripper profile (the robot description's)
  double finger_mass_kg = 0.05;   //!< [kg] each finger (the robot description's)
  double latency_s = 0.002;       //!< [s] from the command to finger motion
  double close_window_s() const;  //!< [s] command to contact (open -> ball diameter)
  double preshape_s() const { return preshape_s(release_width_mm); }  //!< [s] release width -> open width
  double preshape_s(double from_width_mm) const;                      //!< [s] from_width_mm -> open width
  double release_window_s() const;  //!< [s] command to ball free (gap reached)
  //! [mm/s] opening rate of the fingers when a released ball is free (the release gap reached)
  double release_rate_mm_s() const;
};

//! A one-hand pattern: every beat the hand catches one ball and throws one.
struct PatternSpec {
  int balls = 1;         //!< balls in the pattern
  double apex_m = 0.3;   //!< [m] apex above the throw point
  double dwell_s = 0.4;  //!< [s] catch (fingers start closing) to throw (fingers start opening)
};

//! How the hand meets the ball at a catch and a release.
enum class ContactModel {
  //! finite finger speed: at the middle of the closing / opening window the grasp point has the ball's
  //! position and velocity and an acceleration near the ball's (g) so that over the whole window the ball
  //! stays within a box between the pads; before a catch and after a release it stays clear of the gripper
  Windows,
  Instant,  //!< the seed's model: position and velocity matched at one instant (qdd = 0 there)
};

//! Everything the planner core needs (configs/planner.yaml).
struct PlannerConfig {
  ContactModel contact = ContactModel::Windows;
  JointVector q_throw =
      JointVector::Zero();  //!< [rad] comfortable throw configuration (of the contact model)
  JointVector q_catch = JointVector::Zero();  //!< [rad] comfortable catch configuration
  JointVector postures[2][2] = {};  //!< [model][throw, catch] as configured (Windows = 0, Instant = 1)
  //! [rad] throw and catch configurations for patterns of two or more balls (zero: q_throw / q_catch); a
  //! posture that turns the throw around fastest is not the one that throws one ball highest
  JointVector q_throw_several = JointVector::Zero(), q_catch_several = JointVector::Zero();
  JointVector several_postures[2][2] = {};  //!< [model][throw, catch] as configured (zero: none)
  double ball_radius_m = 0.02, ball_mass_kg = 0.024;
  PatternSpec pattern;
  GripperTiming gripper;
  TrajOptOptions traj;
  IkOptions ik;
  double velocity_scale = 0.97;  //!< share of the profile's limits the optimiser may use
  double acceleration_scale = 0.97;
  double torque_scale = 0.97;
  double range_margin_rad = 0.087;  //!< [rad] kept from the hard joint ranges
  double catch_window_s = 0.02;     //!< [s] catch time may move by +- this for margin
  int catch_candidates = 3;         //!< catch times tried in the window
  double accept_ratio = 1.0;        //!< a candidate using at most this share of every limit is taken at once
  double separation_margin_m = 0.01;  //!< [m] balls in flight keep 2 radii + this apart
  //! [m] half extents of the box (grasp frame: closing axis, across the pads, gripper axis) the ball stays in
  //! while the fingers close on it / open to let it go (Windows)
  Eigen::Vector3d catch_box_m{0.004, 0.008, 0.010};
  //! [m/s^2] at a release (Windows) the hand decelerates this much more than g along the gripper axis, within
  //! +- release_box_mps2 (grasp frame), so the ball rises out of the open fingers
  double release_decel_mps2 = 3;
  //! [s] (Windows) the hand moves with the ball, at the ball's acceleration (g, within the catch box), over a
  //! window this long centred on the throw instant, while the grip lets go; the pads free the ball at its
  //! end. 0: the ball leaves at the instant, the hand decelerating release_decel_mps2 more than g from there.
  double release_free_s = 0;
  Eigen::Vector3d release_box_mps2{2, 2, 3};
  double box_share = 0.8;  //!< share of the catch box for the acceleration at the instant (rest: jerk)
  double accel_share =
      0.9;  //!< contact accelerations stay at the ball's (g) unless a joint needs more than this share
  double floor_clearance_m =
      -1;                     //!< [m] every link and the gripper body keep this above the floor (< 0: off)
  double clear_s = 0.1;       //!< [s] ball clear of palm and fingers before a catch / after a release window
  double aim_gain = 0.5;      //!< share of a measured horizontal catch offset taken into the aim correction
  double aim_max_mps = 0.15;  //!< [m/s] largest aim correction (a bigger error is no bias to learn)
  double aim_centre_max_m =
      0.015;                 //!< [m] largest move of the aim point per axis (Planner::centre_aim; 0: off)
  double min_free_s = 0.04;  //!< [s] shortest free segment
  double torque_check_dt_s = 0.004;  //!< [s] inverse-dynamics check period inside the re-plan
  std::vector<double> stop_durations_s{0.4, 0.7, 1.0, 1.5, 2.5};  //!< tried in order for the final stop
};

//! The nominal pattern and its steady-state cycle.
struct Nominal {
  PatternSpec spec;
  Eigen::Vector3d p_throw, p_catch;  //!< [m] grasp points at the throw / catch configurations
  Eigen::Vector3d axis_throw, axis_catch;
  //! [m] where the throws aim at the catch height: p_catch plus the aim offset (Planner::centre_aim); the
  //! nominal cycle and tail still catch at p_catch, every real catch is re-planned onto the measured flight
  Eigen::Vector3d aim_point = Eigen::Vector3d::Zero();
  ThrowSolution ballistic;  //!< velocities and flight time throw -> aim_point (the ball's)
  Eigen::Vector3d aim = Eigen::Vector3d::Zero();  //!< [m/s] the hand releases at ballistic.v_throw - aim
  double beat_s = 0, flight_s = 0, empty_s = 0;   //!< beat, throw->catch flight, throw->next catch
  double w_catch_s = 0;                           //!< [s] closing window (Windows model; 0 for Instant)
  double w_release_s = 0;  //!< [s] window centred on the throw instant over which the hand moves with the
                           //!< ball (release_free_s; 0: none)
  double lead_catch_s = 0,
         lead_release_s = 0;  //!< [s] gripper command this long before the catch / throw instant
  //! [mm] opening a release goes to: gripper.release_width_mm, or the catch opening when the empty time is
  //! too short to let the ball clear the fingers and then close them to the catch opening again (several
  //! balls)
  double release_width_mm = 0;
  double min_separation_m = 0;                 //!< closest approach of two balls of the pattern
  Plan cycle;                                  //!< one beat: catch at t = 0 ... next catch at beat_s
  Plan tail;                                   //!< release at t = 0, return, catch, stop at rest (holding)
  Boundary release_boundary;                   //!< arm state where the throw begins (end of the dwell)
  JointVector catch_qd = JointVector::Zero();  //!< joint velocity at the nominal catch (min-max optimal)
  CheckReport cycle_check;                     //!< the cycle against all limits at 1 kHz
  bool ok = false;
  std::string why;  //!< reason when not ok
  LimitKind binding = LimitKind::None;
  int binding_joint = -1;
};

//! A re-planning problem: continue from `state` at `t_splice_s`, catch `ball`, throw it at `t_release_s`.
struct ReplanRequest {
  double t_splice_s = 0;
  JointSample state;  //!< plan state at the splice (the new plan starts on it)
  BallFlight ball;    //!< predicted flight of the ball to catch next
  int ball_id = 0;
  double t_catch_nominal_s = 0;  //!< [s] scheduled catch time (fingers start closing)
  double t_release_s = 0;        //!< [s] scheduled throw of that ball (fingers start opening)
  int next_ball_id = 0;          //!< ball expected at the catch after that throw
  //! the ball thrown last, while it may still be near the fingers (Windows): the new plan keeps clear of it
  //! (the plan in force was checked against its release; a re-plan spliced just after it moves the hand anew)
  bool has_released = false;
  BallFlight released;  //!< its measured flight
  int released_id = -1;
  double t_released_s = 0;  //!< its throw instant
  //! the plan in force's clearance ratio against that ball (Planner::thrown_clearance_ratio): the new plan
  //! may not come nearer to it than that (or than 1, the gripper's surface); the measured flight differs from
  //! the planned one by the release scatter, and then the plan in force itself may graze it by a hundredth of
  //! a mm
  double released_ratio_in_force = 1.0;
};

//! A re-planning answer.
struct ReplanResult {
  bool ok = false;
  Plan plan;
  double solve_ms = 0;
  double t_catch_s = 0;
  Eigen::Vector3d p_catch = Eigen::Vector3d::Zero();
  JointVector q_catch = JointVector::Zero();
  double worst_ratio = 0;  //!< max hull ratio (<= 1)
  double torque_margin = 0;
  bool used_nlopt = false;
  int candidates = 0;
  LimitKind binding = LimitKind::None;
  int binding_joint = -1;
  std::string why;
};

//! The planner core. Not thread-safe (owns KDL solvers).
class Planner {
 public:
  Planner(const RobotDescription& robot, const PlannerConfig& config);

  //! Sets the pattern and computes its nominal cycle and tail; returns "" if feasible, else the reason.
  std::string set_pattern(const PatternSpec& spec);
  const Nominal& nominal() const { return nominal_; }

  //! Aim correction (learning the release's systematic error): a thrown ball, measured in flight, reaches the
  //! catch height `offset_m` from the aim point; the horizontal part, divided by the flight time and
  //! scaled by aim_gain, is added to the nominal's `aim` (the hand then releases that much slower, so the
  //! next balls leave with the nominal velocity) and the nominal is recomputed. Returns "" or, keeping the
  //! nominal as it was, the reason (the corrected pattern infeasible, or the offset too large to be a bias).
  std::string learn_release(const Eigen::Vector3d& offset_m);

  //! Aims the throws at the middle of the catch offsets the re-plans absorb: from the current aim point, the
  //! farthest offsets along world x and along y (2.5 mm steps up to 2 max_m) at which a re-plan spliced
  //! splice_after_s after the throw still succeeds; the aim moves to their middle, by at most max_m per axis.
  //! (A nominal using nearly all of a joint's acceleration in its return leaves room on one side only: the
  //! two-ball pattern absorbs -30..+10 mm along x.) Returns "" or why the aim was kept.
  std::string centre_aim(double max_m, double splice_after_s);
  //! [m] horizontal offset of the aim point from the nominal catch point
  Eigen::Vector2d aim_offset() const { return aim_offset_; }

  //! Re-plans from a splice state to catch a ball and throw it on schedule (see ReplanRequest).
  ReplanResult replan(const ReplanRequest& request);

  //! Share in [0, 1] of re-plans the nominal pattern absorbs: for each horizontal offset (world x, y) at
  //! which the next ball might reach the nominal catch point, a re-plan spliced `splice_after_s` after the
  //! throw instant into the nominal tail (the plan in force after a release). 0 without a feasible nominal.
  double replan_coverage(const std::vector<Eigen::Vector2d>& offsets_m, double splice_after_s);

  //! Clearance ratio of `plan` against a ball thrown at t_released_s on `released` (the release window's
  //! clearance part: <= 1 clear of palm and fingers, > 1 the ball penetrates by (ratio - 1) radii).
  double thrown_clearance_ratio(const Plan& plan, const BallFlight& released, int released_id,
                                double t_released_s);

  //! A rest-to-rest move from q_from to q_to starting at t0_s (duration grows until within limits).
  ReplanResult move_to(double t0_s, const JointVector& q_from, const JointVector& q_to, bool holding);

  //! Throw the ball held in the hand: from `state` at t0_s (fingers closing on the ball at once) to the
  //! nominal release, then the nominal tail (return, catch the next ball, stop); t_catch_s of the result is
  //! the throw instant. For a hand that kept its ball (a release that failed) or starts with one.
  ReplanResult throw_from(double t0_s, const JointSample& state, int ball_id, int next_ball_id);

  //! Stop: from `state` at t0_s to rest, as soon as the limits allow.
  ReplanResult stop(double t0_s, const JointSample& state, bool holding);

  const JointLimits& limits() const { return limits_; }
  //! The configuration; q_throw / q_catch are those of the pattern set last.
  const PlannerConfig& config() const { return cfg_; }
  Arm& arm() { return arm_; }
  LimitChecker& checker() { return checker_; }
  const RobotDescription& robot() const { return robot_; }

 private:
  //! A catch or release at an instant: the arm state there and (Windows) the window piece around it, a
  //! constant-jerk joint motion whose grasp point has the chosen acceleration and zero jerk at the instant.
  struct Event {
    Boundary state;  //!< at the instant
    bool has_piece = false;
    PlanPiece piece;         //!< [t - w/2, t + w/2] (Windows)
    Boundary before, after;  //!< at the piece's ends (= state without a piece)
    double ratio = 0;        //!< max of |qd| / limit and |qdd| / limit there (and over the piece)
    LimitKind kind = LimitKind::None;
    int joint = -1;
    std::string why;  //!< empty when usable
  };
  Event make_event(const BallFlight& ball, double t0, const JointVector& q0, const JointVector& q_comfort,
                   bool is_catch, const JointVector* bias = nullptr);
  //! The finger window around a catch / release instant t (Windows model).
  TrackWindow window(double t, const BallFlight& ball, int ball_id, bool is_catch) const;
  //! Gripper events of a throw at tr: open to release, back to the catch opening, close on the next ball.
  void add_release_events(Plan* plan, double tr, int ball_id, int next_ball_id) const;
  //! True (and r's reason and time set) when there is no feasible nominal pattern to plan with.
  bool lacks_nominal(ReplanResult* r, double start_ms) const;
  //! The nominal recomputed with this aim correction and aim offset; both and the nominal kept as they were
  //! when it is infeasible (its reason returned).
  std::string reaim(const Eigen::Vector3d& aim, const Eigen::Vector2d& offset);
  //! The nominal tail (release at tr, return, catch, stop) appended with its windows.
  void append_tail(Plan* plan, double tr, int ball_id, int next_ball_id) const;
  RobotDescription robot_;
  PlannerConfig cfg_;
  Arm arm_;
  LimitChecker checker_;
  JointLimits limits_;
  Nominal nominal_;
  JointVector
      q_single_[2];  //!< [throw, catch] for one ball, as constructed (set_pattern picks per ball count)
  Eigen::Vector3d aim_ = Eigen::Vector3d::Zero();         //!< [m/s] applied by set_pattern
  Eigen::Vector2d aim_offset_ = Eigen::Vector2d::Zero();  //!< [m] applied by set_pattern (centre_aim)
};

//! A dwell chosen for a pattern whose configured dwell is infeasible (choose_dwell).
struct DwellChoice {
  bool ok = false;
  PatternSpec spec;     //!< the pattern with the chosen dwell
  double coverage = 0;  //!< its Planner::replan_coverage over the probe offsets
  int feasible = 0;     //!< dwells tried that were feasible
  std::string why;      //!< the configured dwell's reason when none is feasible
};

//! Of the dwells from d0_s to d1_s (step_s) with a feasible nominal, the one whose re-plans absorb the most
//! catch offsets (replan_coverage over rings of 10 and 20 mm, 8 directions; the shortest dwell of equals):
//! the first feasible dwell sits on the edge of some limit, where a ball landing a few mm off is a drop.
//! Leaves the planner's pattern set to the choice (or to `spec` when none is feasible).
DwellChoice choose_dwell(Planner& planner, const PatternSpec& spec, double splice_after_s, double d0_s = 0.1,
                         double d1_s = 1.5, double step_s = 0.025);

//! Boundary from a spline evaluated at local time t (q, qd, qdd all set).
Boundary boundary_at(const BSpline& s, double t_local);

}  // namespace juggler::planner

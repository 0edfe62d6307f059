// The juggling envelope of a robot and limit profile: the highest one-ball throw, and for 2, 3, 4 balls
// whether a one-hand pattern exists, with its heights, beat and dwell, and the limit that binds.
#pragma once

#include <string>
#include <vector>

#include "daemon/planner/planner.hpp"

namespace juggler::planner {

//! The best pattern found for one ball count.
struct EnvelopeEntry {
  int balls = 0;
  bool exists = false;
  double apex_m = 0, beat_s = 0, dwell_s = 0, flight_s = 0;  //!< of the highest feasible pattern
  double throw_speed_mps = 0;                                //!< [m/s] ball speed at the throw
  std::string binding;     //!< limit nearest at the best pattern, e.g. "acceleration joint 2"
  std::string blocked_by;  //!< why the next higher apex fails (dwell giving the best attempt)
  int patterns_tried = 0;
  std::vector<std::pair<double, bool>> heights;  //!< (apex, feasible for some dwell) for the scanned grid
};

//! Search grid of the envelope.
struct EnvelopeOptions {
  double apex_min_m = 0.05, apex_max_m = 3.0, apex_step_m = 0.05;
  double dwell_min_s = 0.1, dwell_max_s = 1.2, dwell_step_s = 0.025;
  std::vector<double> extra_heights_m{0.2, 0.75, 2.0};  //!< always scanned (the seed's heights)
};

//! Scans apex x dwell for `balls`; the planner's pattern is left at the last one tried.
EnvelopeEntry search_pattern(Planner& planner, int balls, const EnvelopeOptions& options = {});

//! True when a pattern with `balls` and `apex_m` exists for some dwell on the grid (dwell out if so).
bool feasible_apex(Planner& planner, int balls, double apex_m, const EnvelopeOptions& options,
                   double* dwell_s, std::string* why = nullptr);

//! Upper bound of the hand's vertical acceleration over sampled configurations: sum_i |J_z,i| qdd_max,i,
//! every joint at its acceleration limit in the helpful direction (no velocity terms, no torque limit: it can
//! only be less in motion).
struct AccelCapacity {
  double gripper_up_mps2 = 0;  //!< [m/s^2] best with the gripper axis within max_tilt of up (a catching hand)
  double any_mps2 = 0;         //!< [m/s^2] best over all samples
  JointVector q_best = JointVector::Zero();  //!< [rad] where gripper_up_mps2 was found
  int samples = 0;
};
//! Samples `samples` configurations within the ranges (seeded); grasp point at least 0.3 m above the floor.
AccelCapacity vertical_accel_capacity(Arm& arm, const JointLimits& limits, double max_tilt_rad, int samples,
                                      unsigned seed = 1);

//! [rad/s^2] per joint, the most its own torque limit can accelerate it on its own inertia, gravity-free, in
//! the stretched-out configuration (q = 0) and `samples` sampled ones within the ranges (seeded):
//! max_q tau_max,i / M_ii(q). An upper
//! bound that no torque-feasible motion exceeds, for a profile whose accelerations only its torques limit
//! (`datasheet`); the planner's torque check along every plan does the real limiting.
JointVector torque_acceleration_bound(const RobotDescription& robot, int samples, unsigned seed = 1);

//! [m/s^2] least peak vertical hand acceleration of an N-ball one-hand pattern's empty phase (throw and catch
//! at one height, flight T, dwell D): the hand turns the throw speed v = g T / 2 into -v within the empty
//! time (T + D) / N - D, so a >= 2 v / that = g T N / (T - (N - 1) D) >= N g.
double empty_phase_accel_mps2(int balls, double flight_s, double dwell_s);

//! One posture of a scan: throw = [0, q2, 0, q4, 0, q6, 0] with the gripper tilted `tilt` forward of up
//! (q6 = tilt - q2 + q4), catch = the same turned `offset` about joint 1; the one-ball envelope there.
struct PostureResult {
  double q2_deg = 0, q4_deg = 0, tilt_deg = 0;
  JointVector q_throw = JointVector::Zero(), q_catch = JointVector::Zero();
  EnvelopeEntry envelope;
};

//! Scans the planar posture grid (joint 2, joint 4, gripper tilt) with `config` (its floor clearance
//! margin applies) for `balls`; best (highest apex) first.
std::vector<PostureResult> scan_postures(const RobotDescription& robot, PlannerConfig config, int balls,
                                         const std::vector<double>& q2_deg, const std::vector<double>& q4_deg,
                                         const std::vector<double>& tilt_deg, double offset_deg,
                                         const EnvelopeOptions& options);

//! "velocity joint 4" etc.
std::string limit_label(LimitKind k, int joint);

}  // namespace juggler::planner

// The figures of one juggling run, computed from its LCM log (issue 7's summary.json).
#pragma once

#include <nlohmann/json.hpp>
#include <map>
#include <string>

#include "robot_description.hpp"

namespace juggler::run {

//! Juggling metrics of a run.
struct Summary {
  int catches = 0;
  int releases = 0;
  int drops = 0;
  int ball_contacts = 0;
  int arm_collisions = 0;
  int launches = 0;
  int max_consecutive_catches = 0;
  double catch_position_error_rms_mm = 0;    //!< [mm] catch point vs the planner's prediction
  double release_velocity_error_rms_pct = 0; //!< [%] release velocity vs the planned one
  std::map<std::string, long> limit_violations;  //!< by kind: velocity, torque, position
  double duration_s = 0;                     //!< [s] simulated time covered by the log
  // controller
  double period_us_p50 = 0, period_us_p99 = 0, period_us_max = 0;
  long missed_cycles = 0, controller_faults = 0, plans_rejected = 0, controller_messages_rejected = 0;
  // planner
  double solve_ms_p50 = 0, solve_ms_p99 = 0;
  long planner_failures = 0, plans = 0;
  // perception
  double perception_position_rms_mm = -1;    //!< [mm] BALL_STATE vs BALL_TRUTH; -1 when no perception
  long perception_samples = 0;
  // simulator
  long sim_rejected = 0;
  long brakes_events = 0;
  std::string log_error;                     //!< where a truncated/corrupt log broke, empty when whole
  long events_read = 0;
};

//! Reads a log and computes the summary; limits from `robot` (its selected profile).
Summary summarize_log(const std::string& log_path, const RobotDescription& robot);

//! The summary as the JSON object of summary.json (the caller adds scenario, faults, ok).
nlohmann::json to_json(const Summary& s);

}  // namespace juggler::run

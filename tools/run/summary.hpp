// The figures of one juggling run, computed from its LCM log (the run's summary.json).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "tools/run/perception_score.hpp"  // BALL_STATE scored against BALL_TRUTH

namespace juggler::run {

//! The bus's counters as of one instant of a run (the newest plausible message of each status channel). A
//! process's counters are its run totals: a restarted process counts from 0 again and its predecessors'
//! counts are kept (a restart shows as a counter going down: *_restarts).
struct Counters {
  int64_t utime = -1;  //!< [us] simulated clock (newest IIWA_STATUS) at that instant
  int catches = 0, drops = 0, releases = 0, launches = 0, brakes_events = 0;
  // simulator (SIM_STATUS)
  int64_t sim_status_utime = -1;
  long sim_rejected = 0;  //!< over every channel
  std::map<std::string, long> sim_rejected_by_channel;
  long statuses_dropped = 0, commands_dropped = 0, releases_perturbed = 0, lockstep_timeouts = 0;
  long commands_late =
      0;  //!< IIWA_COMMAND the robot ignored: answers to a status older than fri.command_max_age_ms
  // controller (CONTROLLER_STATUS)
  long controller_statuses = 0;
  int64_t controller_utime = -1;
  int lifecycle = -1;
  long messages_rejected = 0, plans_rejected = 0, plans_accepted = 0, controller_faults = 0,
       missed_cycles = 0, activations = 0;
  long backlog_statuses = 0;  //!< IIWA_STATUS the controller read too late to answer (a stall's backlog)
  int controller_restarts = 0;
  // planner (PLANNER_STATUS, PLAN)
  long planner_statuses = 0, plan_messages = 0;
  int64_t planner_utime = -1;
  long ball_states_rejected = 0, planner_plans = 0, planner_failures = 0;
  int planner_restarts = 0;
  // perception (PERCEPTION_STATUS, BALL_STATE)
  long perception_statuses = 0, ball_states = 0;
  int64_t perception_utime = -1;
  long frames_rejected = 0;
  int perception_restarts = 0;
  // FRI (IIWA_FRI_STATE)
  int64_t fri_utime = -1;
  bool brakes_engaged = false;
  int session_state = -1, fri_fault = 0;
  std::string fri_fault_detail;
};

//! [ms] RELEASE events after the planned throw instants they were matched to.
struct ReleaseTiming {
  double mean_ms = 0, sd_ms = 0, p95_ms = 0, max_ms = 0;
};

//! Juggling metrics of a run.
struct Summary {
  int catches = 0;
  int releases = 0;
  int drops = 0;
  int ball_contacts = 0;
  int arm_collisions = 0;
  int launches = 0;
  //! catches (SIM_EVENT) in a row, broken by a DROP and by a ball the planner saw fall past the hand
  int max_consecutive_catches = 0;
  long planner_drops = 0;             //!< balls the planner saw fall past the hand (PLANNER_STATUS)
  ReleaseTiming release_timing;       //!< of the releases_scored
  std::vector<int64_t> catch_utimes;  //!< [us] simulated clock of each catch (SIM_EVENT), in log order
  double catch_position_error_rms_mm =
      0;  //!< [mm] planner's predicted catch point vs the true ball at that instant
  double release_velocity_error_rms_pct = 0;  //!< [%] release velocity vs the planned one
  long catches_scored = 0;   //!< planned catch points scored (0: the error above means nothing)
  long releases_scored = 0;  //!< RELEASE events matched to a planned throw
  std::map<std::string, long> limit_violations;  //!< by kind: velocity, torque, position
  double duration_s = 0;                         //!< [s] simulated time covered by the log
  // controller
  //! [us] the controller's command-to-command period as logged (CommandPeriodScorer)
  double period_us_p50 = 0, period_us_p99 = 0, period_us_max = 0;
  long period_us_samples = 0;
  long missed_cycles = 0, controller_faults = 0, plans_rejected = 0, controller_messages_rejected = 0;
  // planner
  double solve_ms_p50 = 0, solve_ms_p99 = 0;
  long planner_failures = 0, plans = 0;
  // perception
  double perception_position_rms_mm = -1;  //!< [mm] BALL_STATE vs BALL_TRUTH; -1 when no perception
  long perception_samples = 0;
  StateScore perception;  //!< every BALL_STATE against BALL_TRUTH at its utime
  // simulator
  long sim_rejected = 0;
  long commands_late = 0;  //!< IIWA_COMMAND the robot ignored as late (fri.command_max_age_ms)
  long brakes_events = 0;
  std::string log_error;  //!< where a truncated/corrupt log broke, empty when whole
  long events_read = 0;
  long implausible = 0;  //!< well-formed messages refused: utime off the simulated clock
  long malformed = 0;    //!< messages that did not decode as their channel's type
  // faults
  Counters end;                    //!< at the end of the log
  std::vector<Counters> at_marks;  //!< at each mark (summarize_log's marks_epoch_us)
  //! The arm after the brakes engaged (after the FRI session had been COMMANDING_ACTIVE), from 0.2 s later
  //! to the end of the log: -1 when they never did.
  int64_t brakes_utime = -1;           //!< [us] first IIWA_FRI_STATE with brakes_engaged
  double braked_speed_max_rad_s = -1;  //!< [rad/s] largest |joint velocity estimated|
  double braked_drift_max_rad = -1;    //!< [rad] largest |q - q(brakes + 0.2 s)|
  //! The arm from 1 s (robot time) after the first mark to the end, brakes or not (a driver's hold): -1 when
  //! there is no mark or no status after it.
  double still_speed_max_rad_s = -1;  //!< [rad/s] largest |joint velocity estimated|
  double still_drift_max_rad = -1;    //!< [rad] largest |q - q(mark + 1 s)|
  //! [Nm] largest |joint_torque_external| per joint over the run (drake-iiwa-driver exits above its limits)
  JointVector ext_torque_max_nm = JointVector::Zero();
};

//! Reads a log and computes the summary; limits from `robot` (its selected profile). `marks_epoch_us` are
//! wall-clock instants (the clock of lcm-logger's event timestamps): Summary::at_marks[i] holds the
//! counters as of the last event logged before marks_epoch_us[i].
//! The log may carry injected garbage: every message is decoded with its size, count and string lengths
//! checked, and one whose utime is off the simulated clock (more than 1 s from the newest IIWA_STATUS, or
//! older than its channel's previous message) is not counted.
Summary summarize_log(const std::string& log_path, const RobotDescription& robot,
                      const std::vector<int64_t>& marks_epoch_us = {});

//! The summary as the JSON object of summary.json (the caller adds scenario, faults, ok).
nlohmann::json to_json(const Summary& s);

//! The counters as JSON (summary.json's faults: before / after).
nlohmann::json to_json(const Counters& c);

}  // namespace juggler::run

// Time series of a run, extracted from a log for plotting: joint states, ball heights, simulator events.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "msgs/lcm_schema.hpp"

namespace juggler::tools {

//! One simulator event on the run's time axis.
struct RunEvent {
  double t_s = 0;    //!< [s] robot clock since the run's start
  std::string type;  //!< CATCH, RELEASE, DROP, ...
  int ball_id = -1;
};

//! Series of one ball.
struct BallSeries {
  std::vector<double> t_s, z_m;  //!< [s], [m] centre height
};

//! What juggler-plot draws. Robot-clock times are relative to the first IIWA_STATUS (t0_utime).
struct RunData {
  int64_t t0_utime = 0;                                  //!< [us] origin of the time axis
  std::vector<double> t_s;                               //!< [s] IIWA_STATUS utime - t0
  std::vector<double> arrival_s;                         //!< [s] IIWA_STATUS log timestamps - first
  std::array<std::vector<double>, 7> q, q_cmd, qd;       //!< [rad], [rad], [rad/s]
  std::array<std::vector<double>, 7> tau_meas, tau_cmd;  //!< [Nm] multibody sign (Drake's negation undone)
  std::map<int, BallSeries> balls;                       //!< by ball id (BALL_TRUTH)
  std::vector<RunEvent> events;                          //!< SIM_EVENT
  std::string damage;                                    //!< where the log breaks ("" when intact)
  int64_t messages = 0;
};

//! Reads IIWA_STATUS, BALL_TRUTH and SIM_EVENT (by fingerprint) from a log; throws lcmtypes::LogError.
RunData load_run(const std::string& log_path, const lcmtypes::TypeRegistry& reg);

//! Central-difference derivative of y(t) (one-sided at the ends); 0 where dt is 0.
std::vector<double> derivative(const std::vector<double>& t, const std::vector<double>& y);

}  // namespace juggler::tools

// Configuration of juggler-sim (configs/sim.yaml) as plain structs with defaults.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/common/config.hpp"
#include "daemon/common/robot_description.hpp"
#include "sim/engine/faults.hpp"
#include "sim/engine/iiwa_driver.hpp"
#include "sim/engine/wsg_driver.hpp"
#include "sim/model/sim_model.hpp"

namespace juggler::sim {

//! The robot's FRI-side behaviour.
struct FriConfig {
  double command_timeout_ms = 50;  //!< [ms] of sim time without a command -> brakes, back to monitoring
  double start_guard_s = 0.25;     //!< [s] commands this soon after the first status are ignored
  double command_max_age_ms = 10;  //!< [ms] a command answering an older status is late: ignored
  int steady_commands = 5;         //!< consecutive periods with a command before COMMANDING_ACTIVE
  JointVector stiffness_nm_rad;    //!< TORQUE mode joint impedance (0 = torque-only)
  JointVector damping_nms_rad;     //!< TORQUE mode joint damping
  JointVector position_stiffness_nm_rad;  //!< POSITION mode servo
  JointVector position_damping_nms_rad;
  double speed_fault_factor = 1.0;   //!< fault when |qd| > factor * profile velocity limit
  double position_margin_rad = 0.0;  //!< commanded positions may exceed the joint range by this much
};

//! WSG 50 servo.
struct WsgConfig {
  double initial_opening_mm = 110;
  double initial_force_n = 40;
};

//! Clock and lockstep.
struct ClockConfig {
  bool lockstep = false;                //!< false: real time
  int64_t period_us = 1000;             //!< FRI period: 1000, 2000 or 5000
  int64_t wsg_status_period_us = 5000;  //!< SCHUNK_WSG_STATUS period (drake-schunk-driver: 50 ms)
  double lockstep_timeout_s = 0.2;      //!< [s] wall-clock wait for answers before stepping on
  int lockstep_drop_after = 3;          //!< consecutive timeouts after which a participant is not waited for
  std::vector<std::string> participants{"controller"};  //!< "controller" answers with IIWA_COMMAND
  double duration_s = 0;                                //!< [s] sim time to run; 0 = forever
  //! Real time: SCHED_FIFO priority of the status clock's thread (above the controller's 80: the robot's
  //! clock is the reference the cell keeps to).
  int realtime_priority = 90;
  //! Real time: the physics of a period starts at the latest this long before the next status is due, with
  //! or without the controller's answer (a command later than that applies one period on).
  int64_t realtime_step_margin_us = 250;
  bool realtime_enforce =
      false;  //!< real time: fail at start if the status clock's settings are not obtained
};

//! Launcher of balls.
struct LauncherConfig {
  Eigen::Vector3d position{0.0, 1.5, 0.8};  //!< [m] where balls are thrown from
  double flight_time_s = 0.6;               //!< [s] time to reach the grasp point
  double noise_mps = 0.01;                  //!< [m/s] std dev of seeded noise on each velocity component
};

//! Event detection thresholds.
struct EventConfig {
  double catch_ms = 20;          //!< [ms] resting between both fingers before CATCH
  double release_ms = 10;        //!< [ms] off a finger before RELEASE
  double catch_speed_mps = 0.2;  //!< [m/s] max mean speed relative to the grasp point over catch_ms
  double contact_hold_ms = 5;    //!< [ms] a finger touched this recently still counts as touching
};

//! Everything juggler-sim needs.
struct SimConfig {
  std::string robot_name = "iiwa7";
  std::string profile = "manufacturer";
  std::string gripper_profile = "wsg50";  //!< gripper profile (configs/robots/wsg50.yaml `profiles`)
  RobotDescription robot;                 //!< loaded from robot_name / profile / gripper_profile
  JointVector initial_q_rad;
  uint64_t seed = 1;
  std::string lcm_url;  //!< empty: LCM's default (udpm)
  ModelOptions model;
  FriConfig fri;
  IiwaDriverConfig driver;  //!< the FRI client: the simulator's ideal one or drake-iiwa-driver emulated
  WsgConfig wsg;
  //! The WSG's LCM client: the simulator's ideal one or drake-schunk-driver emulated (its stroke and speed
  //! are the robot description's gripper's, its host clock drake-iiwa-driver's when that is emulated: one
  //! host)
  WsgDriverConfig wsg_driver;
  ClockConfig clock;
  LauncherConfig launcher;
  EventConfig events;
  FaultConfig faults;  //!< injected faults (all off by default)
};

//! Reads a sim config; every value has a default except what the file names wrongly. Throws ConfigError.
SimConfig load_sim_config(const ConfigNode& root);

//! load_sim_config of a file (configs/sim.yaml by default).
SimConfig load_sim_config_file(const std::string& path);

//! (Re)loads the robot description named in cfg and checks cross-field constraints; throws ConfigError.
void finish_sim_config(SimConfig& cfg);

}  // namespace juggler::sim

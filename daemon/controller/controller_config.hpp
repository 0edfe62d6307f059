// Configuration of juggler-controller (configs/controller.yaml), loaded into a plain struct.
#pragma once

#include <string>

#include "daemon/common/config.hpp"
#include "daemon/common/gripper_driver.hpp"
#include "daemon/common/robot_description.hpp"

namespace juggler::controller {

//! Everything the controller core and process read from configs/controller.yaml.
struct ControllerConfig {
  std::string robot = "iiwa7";                  //!< robot file name
  std::string profile = "manufacturer";         //!< limit profile
  double period_us = 1000;                      //!< [us] expected FRI period
  JointVector kp = JointVector::Constant(500);  //!< [Nm/rad] PD stiffness on the tracking error
  JointVector kd = JointVector::Constant(20);   //!< [Nm s/rad] PD damping
  bool robot_compensates_gravity = true;        //!< true: the overlay excludes g(q) (FRI torque mode)
  bool dynamics_at_measured = true;             //!< true: M(q), C(q, qd) at the measured state
  JointVector robot_damping =
      JointVector::Zero();  //!< [Nm s/rad] robot-side impedance damping on qd, compensated
  //! > 0: the robot's damping is a ratio (KUKA's joint impedance: D_i = 2 ratio sqrt(K_i M_ii(q))) of the
  //! stiffness below, evaluated every cycle at the measured pose instead of the constant robot_damping
  double robot_damping_ratio = 0;
  JointVector robot_stiffness =
      JointVector::Zero();      //!< [Nm/rad] the robot's joint stiffness (with the ratio)
  double held_mass_kg = 0.024;  //!< [kg] ball model while holding
  double held_radius_m = 0.02;  //!< [m]
  //! The cell's WSG driver: gripper targets go out as it takes them (drake-schunk-driver: base separation)
  GripperDriverConfig gripper;
  double splice_position_rad = 2e-3;  //!< splice tolerances
  double splice_velocity_rad_s = 2e-2;
  double splice_acceleration_rad_s2 = 0.5;
  double range_margin_rad = 0.035;  //!< [rad] margin inside the hard joint ranges
  double limit_tolerance = 0.0;     //!< fraction over the profile's speed / acceleration accepted
  //! [rad] |desired - measured| beyond this on any joint while tracking: the robot is not following (a driver
  //! holding the arm on its own, a collision): fault, smooth stop from the measured state
  double tracking_error_fault_rad = 0.02;
  double status_timeout_ms = 50;  //!< [ms] stale status
  //! [s] of statuses (counted at the period) before the first command: drake-iiwa-driver exits on a command
  //! within 0.25 s of its first status
  double first_command_after_s = 0.5;
  //! The simulator runs in lockstep: a status comes only when every participant has answered, so a long wall
  //! gap is a slow participant, not a lost robot (nothing moves meanwhile): no stale-status watchdog
  bool lockstep = false;
  double plan_stale_s = 10;                 //!< [s] no PLAN while tracking -> smooth stop (0: off)
  double plan_max_past_s = 0.1;             //!< [s]
  double plan_max_future_s = 10;            //!< [s]
  double stop_acceleration_fraction = 0.5;  //!< of the profile's acceleration limit
  double stop_min_duration_s = 0.2;         //!< [s]
  int fault_history_cycles = 500;           //!< cycles in a fault dump
  std::string fault_dump_dir = "/tmp";      //!< where fault dumps go
  //! [s] of robot time: at most one dump per this interval (a fault repeated every cycle, e.g. a torque
  //! clamped while the robot ignores commands, is one episode; the faults themselves are all counted in
  //! CONTROLLER_STATUS)
  double fault_dump_interval_s = 10;
  double status_rate_hz = 50;  //!< CONTROLLER_STATUS rate
  int rt_priority = 80;        //!< SCHED_FIFO priority
  int rt_cpu = -1;             //!< CPU affinity, -1 none
  bool rt_lock_memory = true;  //!< mlockall
  std::string lcm_url;         //!< empty: $LCM_DEFAULT_URL, else LCM's default
  //! Lockstep: the lab bus on which LOCKSTEP_ACK goes (empty: the robot bus); the robot side joins it only
  //! then
  std::string lockstep_lcm_url;
};

//! Reads a controller config; throws ConfigError naming the file and key of anything wrong.
ControllerConfig load_controller_config(const ConfigNode& root);

//! Reads configs/controller.yaml (or `path` when not empty).
ControllerConfig load_controller_config_file(const std::string& path = "");

}  // namespace juggler::controller

// Plain data the simulator engine takes and gives; translated to/from LCM only in sim/node/translate.*.
// Enum values equal the constants of the matching msgs/*.lcm types.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "daemon/common/robot_description.hpp"

namespace juggler::sim {

//! FRI session states (fri_state_t.SESSION_*).
enum class Session : int8_t {
  kIdle = 0,
  kMonitoringWait = 1,
  kMonitoringReady = 2,
  kCommandingWait = 3,
  kCommandingActive = 4
};
//! FRI connection quality (fri_state_t.QUALITY_*).
enum class Quality : int8_t { kPoor = 0, kFair = 1, kGood = 2, kExcellent = 3 };
//! FRI client command mode (fri_state_t.MODE_*).
enum class CommandMode : int8_t { kNone = 0, kPosition = 1, kWrench = 2, kTorque = 3 };
//! Latched safety faults (fri_state_t.FAULT_*).
enum class Fault : int8_t {
  kNone = 0,
  kJointSpeed = 1,
  kJointLimit = 2,
  kCommandTimeout = 3,
  kSecondCommander = 4,
  kDriverExited = 5
};
//! Ball phases (ball_truth_t.PHASE_*).
enum class BallPhase : int8_t { kIdle = 0, kFlight = 1, kHeld = 2, kDropped = 3 };
//! Event types (sim_event_t.TYPE_*).
enum class EventType : int8_t {
  kLaunch = 0,
  kCatch = 1,
  kRelease = 2,
  kDrop = 3,
  kBallContact = 4,
  kArmCollision = 5,
  kFault = 6,
  kBrakes = 7,
  kSession = 8,
  kReset = 9
};
//! Control request types (sim_control_t.TYPE_*).
enum class ControlType : int8_t {
  kReset = 0,
  kLaunch = 1,
  kPause = 2,
  kResume = 3,
  kPerturb = 4,
  kLaunchToGripper = 5
};

//! An IIWA_COMMAND: impedance set-points and/or a torque overlay.
struct ArmCommand {
  int64_t utime = 0;           //!< [us] the status it answers
  bool has_positions = false;  //!< false: torque-only (stiffness ignored)
  JointVector q_rad = JointVector::Zero();
  bool has_torques = false;                  //!< false: POSITION mode
  JointVector tau_nm = JointVector::Zero();  //!< [Nm] overlay, multibody sign convention
};

//! A SCHUNK_WSG_COMMAND.
struct WsgCommand {
  int64_t utime = 0;
  double target_mm = 110;  //!< [mm] opening
  double force_n = 40;     //!< [N] grip force limit
};

//! IIWA_STATUS content, filled as drake-iiwa-driver fills it.
struct ArmStatus {
  int64_t utime = 0;
  JointVector q_rad = JointVector::Zero();             //!< measured
  JointVector qd_est_rad_s = JointVector::Zero();      //!< finite difference of measured positions
  JointVector q_commanded_rad = JointVector::Zero();   //!< set-point in use (= ipo)
  JointVector tau_measured_nm = JointVector::Zero();   //!< NEGATED joint torque (Drake's convention)
  JointVector tau_commanded_nm = JointVector::Zero();  //!< NEGATED commanded overlay (Drake's convention)
  JointVector tau_external_nm =
      JointVector::Zero();  //!< external torque (contacts, hard stops), correct sign
  //! the session is COMMANDING_WAIT or COMMANDING_ACTIVE: drake-iiwa-driver sends joint_position_ipo then,
  //! NaN otherwise (a robot-side process learns from it whether the robot follows commands)
  bool ipo_valid = false;
};

//! SCHUNK_WSG_STATUS content.
struct WsgStatus {
  int64_t utime = 0;
  double position_mm = 0;  //!< opening
  double force_n = 0;      //!< squeezing force (>= 0)
  double speed_mm_s = 0;   //!< opening rate
};

//! IIWA_FRI_STATE content.
struct FriState {
  int64_t utime = 0;
  Session session = Session::kMonitoringReady;
  Quality quality = Quality::kPoor;
  CommandMode mode = CommandMode::kNone;
  bool brakes = true;
  Fault fault = Fault::kNone;
  std::string fault_detail;
  double command_age_ms = -1;  //!< -1 before the first accepted command
};

//! One ball's ground truth.
struct BallState {
  int id = 0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();  //!< [m] world
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();  //!< [m/s] world
  double radius_m = 0;
  BallPhase phase = BallPhase::kIdle;
};

//! A SIM_EVENT.
struct SimEvent {
  int64_t utime = 0;
  EventType type = EventType::kLaunch;
  int ball_id = -1;
  int other_id = -1;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  std::string detail;
};

//! A SIM_CONTROL request.
struct ControlRequest {
  int64_t utime = 0;  //!< [us] lockstep: applied at this sim time if in the future
  ControlType type = ControlType::kReset;
  int ball_id = -1;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  int64_t seed = 0;
};

}  // namespace juggler::sim

// Plain data exchanged between the controller core and its process (no LCM here).
#pragma once

#include <cstdint>

#include "daemon/common/robot_description.hpp"

namespace juggler::controller {

//! Lifecycle of the controller (values as controller_status_t's LIFECYCLE_*).
enum class Lifecycle : std::int8_t { kUnconfigured = 0, kInactive = 1, kActive = 2, kFault = 3 };
//! What the commanded trajectory follows (values as controller_status_t's MODE_*).
//! Why a plan was rejected (controller_status_t's REJECT_*).
enum class RejectReason : std::int8_t {
  kNone = 0,
  kMalformed = 1,
  kLimits = 2,
  kNotReady = 3,
  kTiming = 4,
  kQueueFull = 5,
  kSplice = 6
};

enum class Mode : std::int8_t {
  kHold = 0,
  kTracking = 1,
  kStopping = 2,
  kStaleStatus = 3,
  kRobotStopped = 4
};

//! One robot status, translated from IIWA_STATUS.
struct RobotState {
  std::int64_t utime = 0;                //!< [us] robot clock
  JointVector q = JointVector::Zero();   //!< [rad] measured
  JointVector qd = JointVector::Zero();  //!< [rad/s] estimated
  //! the robot follows commands: drake-iiwa-driver's joint_position_ipo is finite in COMMANDING_WAIT and
  //! COMMANDING_ACTIVE and NaN in every other session state (brakes, faults, monitoring)
  bool commanding = false;
};

//! One command, translated to IIWA_COMMAND (FRI torque mode: set-points + overlay).
struct Command {
  std::int64_t utime = 0;                    //!< [us] = the status it answers
  JointVector q_rad = JointVector::Zero();   //!< [rad] impedance set-points (the plan's positions)
  JointVector tau_nm = JointVector::Zero();  //!< [Nm] torque overlay, multibody sign convention
};

//! A timed gripper command (SCHUNK_WSG_COMMAND).
struct GripperCommand {
  std::int64_t utime = 0;  //!< [us] robot clock at which it was due
  double width_mm =
      0;  //!< [mm] target as the cell's WSG driver takes it (finger gap + gripper.base_offset_mm)
  double force_n = 0;  //!< [N] grip force
};

//! A gripper event of a plan, as queued in the controller.
struct GripperEvent {
  std::int64_t utime = 0;     //!< [us] when to send it
  double width_mm = 0;        //!< [mm] finger gap
  double force_n = 0;         //!< [N]
  std::int32_t ball_id = -1;  //!< ball concerned, -1 none
  bool close = false;         //!< true: CLOSE (start holding), false: OPEN (release)
  bool holds_mass = false;    //!< CLOSE of a plan with held_mass_kg > 0
};

constexpr int kReasonLength = 200;  //!< fixed capacity of reason strings (no allocation in the loop)

//! Health of the controller core (the timing fields are filled by the process).
struct ControllerStatus {
  std::int64_t utime = 0;  //!< [us] newest status
  Lifecycle lifecycle = Lifecycle::kUnconfigured;
  Mode mode = Mode::kHold;
  std::int64_t active_segment_id = -1;  //!< -1 when none
  int queued_segments = 0;
  JointVector tracking_error_rad = JointVector::Zero();  //!< [rad] desired - measured, newest cycle
  JointVector tracking_sq_sum = JointVector::Zero();     //!< [rad^2] since reset_interval()
  std::int64_t tracking_samples = 0;                     //!< samples in tracking_sq_sum
  JointVector desired_q_rad = JointVector::Zero();       //!< [rad] newest commanded position
  std::int64_t cycles = 0;                               //!< statuses answered
  std::int64_t missed_cycles = 0;                        //!< watchdog ticks without a status (while active)
  std::int64_t plans_accepted = 0;
  std::int64_t plans_rejected = 0;
  std::int64_t messages_rejected = 0;  //!< malformed inputs on any channel
  std::int64_t backlog_statuses = 0;   //!< statuses superseded before they were answered (a backlog)
  std::int64_t faults = 0;
  std::int64_t activations = 0;              //!< times the measured pose was latched
  bool robot_commanding = false;             //!< the robot follows our commands (brakes off, no fault)
  char last_rejection[kReasonLength] = {0};  //!< the newest rejected plan
  std::int64_t rejected_plan_id = -1;        //!< its plan_id (-1: none, or not decodable)
  RejectReason rejection_reason = RejectReason::kNone;
  char last_message_rejection[kReasonLength] = {0};  //!< the newest rejected input message
  char last_fault[kReasonLength] = {0};
  bool holding_ball = false;
};

}  // namespace juggler::controller

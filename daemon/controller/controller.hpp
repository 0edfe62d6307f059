// The controller core: lifecycle, plan splicing, the mode machine (hold / tracking / stopping), the control
// law and the safety functions, with no knowledge of LCM or clocks (times are passed in).
// Real-time entry points (after construction): update(), submit(), take_retired(), watchdog(),
// take_gripper_commands(), reject_message(), count_missed_cycle(). None allocates, locks or throws.
#pragma once

#include <array>

#include "daemon/controller/control_law.hpp"
#include "daemon/controller/controller_config.hpp"
#include "daemon/controller/controller_types.hpp"
#include "daemon/controller/fault_recorder.hpp"
#include "daemon/controller/plan_queue.hpp"
#include "daemon/controller/safety.hpp"
#include "daemon/controller/stop_trajectory.hpp"

namespace juggler::controller {

constexpr int kMaxQueuedEvents = 64;  //!< gripper events waiting for their time
constexpr double kImplausibleRangeExcessRad =
    0.1;  //!< [rad] a measured position this far beyond a hard stop is corrupt
constexpr double kImplausibleSpeedFactor = 10;  //!< a measured speed this many times the profile's is corrupt

//! The allocation-free torque-streaming controller of one arm.
class Controller {
 public:
  //! Configures (allocates every buffer): the lifecycle becomes INACTIVE.
  Controller(const ControllerConfig& config, const RobotDescription& robot);

  //! Real-time: answers one status. False when no command must be sent (invalid status).
  bool update(const RobotState& s, Command& out);
  //! Real-time: whether `s` can be a robot state (finite, within the hard stops, not far beyond the speed
  //! limits); `why` receives the reason when not. update() rejects what this refuses.
  bool plausible(const RobotState& s, char* why, int len) const;
  //! Real-time: splices a prepared plan; true = accepted (owned now), false = rejected (caller keeps it).
  bool submit(PreparedPlan* plan);
  //! Real-time: a plan the controller no longer uses (caller deletes it off the loop); false when none.
  bool take_retired(PreparedPlan*& out) { return queue_.take_retired(out); }
  //! Real-time: stale status check; on a stale status the controller stops commanding and deactivates.
  bool watchdog(std::int64_t now_wall_us, std::int64_t last_status_wall_us);
  //! Real-time: the same from the robot clock (lockstep, where the wall clock is the simulation's pace): a
  //! status more than timeouts.status_ms of robot time after the last one means the robot went on without
  //! this process (it stalled) and braked meanwhile; the controller deactivates, and this status re-latches
  //! it at the measured pose instead of tracking the plan that ran on.
  bool robot_clock_gap(std::int64_t now_utime, std::int64_t last_status_utime);
  //! Real-time: true when this status's robot clock leaps more than timeouts.status_ms ahead of the newest
  //! one answered and no second status has continued from it yet: one implausible status (forged, stray) is
  //! ignored and counted as a rejected message, not obeyed. A second status within timeouts.status_ms after
  //! it confirms the leap (the robot clock really went on), and robot_clock_gap() takes it from there.
  bool unconfirmed_leap(std::int64_t now_utime, std::int64_t last_status_utime);
  //! Real-time: whether the robot follows commands, from each IIWA_STATUS (RobotState::commanding: the
  //! driver's interpolator position is finite only in the commanding session states). On the change to not
  //! commanding the controller deactivates: the next status latches the measured (braked) pose, so that when
  //! the robot takes commands again the arm is held where it is, not pulled toward a plan that ran on
  //! meanwhile; plans are rejected until it commands again.
  void set_robot_commanding(bool commanding);
  //! Real-time: counts a watchdog period that passed without a status (while active).
  void count_missed_cycle();
  //! Real-time: counts a status superseded by a newer one before it was answered (a backlog after a stall).
  void count_backlog_status() { ++status_.backlog_statuses; }
  //! Real-time: counts a malformed message and keeps its reason.
  void reject_message(const char* why);
  //! Real-time: gripper commands that fell due in the last update(); returns how many were written.
  int take_gripper_commands(GripperCommand* out, int max);

  //! Lifecycle: latches the measured pose as the hold pose and becomes ACTIVE.
  void activate(const RobotState& s);
  //! Lifecycle: drops the plan and becomes INACTIVE (commands stop until the next status re-activates).
  void deactivate(Mode why);

  const ControllerStatus& status() const { return status_; }
  //! Starts a new report interval (tracking RMS).
  void reset_interval();
  //! The desired sample of the newest update().
  const JointSample& desired() const { return desired_; }
  //! The latched / current hold pose [rad].
  const JointVector& hold_pose() const { return hold_; }
  FaultRecorder& fault_recorder() { return recorder_; }
  const ControllerConfig& config() const { return config_; }
  const RobotDescription& robot() const { return robot_; }

 private:
  JointSample reference(std::int64_t utime) const;
  JointSample advance(std::int64_t now);
  void start_stop(std::int64_t from_utime, const JointSample& from);
  void raise_fault(const char* why);
  void fire_events(std::int64_t now);
  void splice_events(const PreparedPlan& plan, std::int64_t from_utime);

  ControllerConfig config_;
  RobotDescription robot_;
  JointVector lower_, upper_;
  ControlLaw law_;
  PlanQueue queue_;
  StopTrajectory stop_;
  FaultRecorder recorder_;
  ControllerStatus status_;
  JointSample desired_;
  JointVector hold_ = JointVector::Zero();
  std::int64_t last_plan_utime_ = 0;
  bool have_status_ = false;
  std::int64_t leap_utime_ = -1;  //!< [us] an unconfirmed leap of the robot clock, -1 none
  bool holding_ = false;
  bool freeze_pending_ = false;
  std::int8_t robot_commanding_ =
      -1;  //!< the newest status: -1 none yet, 0 the robot not commanding, 1 commanding
  std::int64_t last_freeze_utime_ = -1;  //!< robot time of the last fault dump frozen (-1: none yet)
  std::array<GripperEvent, kMaxQueuedEvents> events_{};
  int num_events_ = 0;
  std::array<GripperCommand, kMaxQueuedEvents> due_{};
  int num_due_ = 0;
};

//! Human-readable name of a lifecycle state / mode.
const char* to_string(Lifecycle l);
const char* to_string(Mode m);

}  // namespace juggler::controller

// drake-iiwa-driver, emulated: the LCM client that sits between the robot side's IIWA_COMMAND / IIWA_STATUS
// and the robot's FRI session. It answers every FRI period itself (so the session reaches COMMANDING_ACTIVE
// whether or not LCM commands come), keeps the newest LCM command for ever (no expiry, no brakes on a stale
// command) or, in the TorqueOnly app, holds with its own PD once a command is older than command_expire_s,
// exits on a command within its start guard or on an external torque over its limits, ignores LCM after the
// session re-entered commanding (unless restart_fri), stamps statuses with the host clock (-1 while its clock
// filter settles) and low-passes the velocity estimate. Pure logic on sim time; no physics, no LCM.
#pragma once

#include <cstdint>
#include <string>

#include "daemon/common/iiwa_driver_limits.hpp"
#include "daemon/common/robot_description.hpp"
#include "sim/engine/sim_types.hpp"

namespace juggler::sim {

//! Which client talks FRI to the simulated robot.
enum class DriverModel : int8_t {
  kIdeal = 0,  //!< the simulator's own FRI client: command timeout and brakes, late commands ignored
  kDrake = 1,  //!< drake-iiwa-driver's behaviour, as emulated by IiwaDriver
};

//! The KUKA Sunrise application that runs FRI on the robot controller (drake-iiwa-driver's sunrise apps).
enum class KukaApp : int8_t {
  kTorqueOnly = 0,  //!< FRI TORQUE mode at 1 ms, joint stiffness and damping 0 (the driver's --torque_only)
  kTorque = 1,      //!< FRI TORQUE mode at 5 ms, joint impedance (stiffness below, damping ratio 1.0)
  kPosition = 2,    //!< FRI POSITION mode at 5 ms
};

//! The app's FRI period [us].
int64_t app_period_us(KukaApp app);
//! "torque_only" | "torque" | "position".
const char* app_name(KukaApp app);
//! Parses an app name; false if it is none of app_name()'s.
bool parse_app(const std::string& name, KukaApp& out);
//! "ideal" | "drake_iiwa_driver"; false for anything else.
bool parse_driver_model(const std::string& name, DriverModel& out);

//! drake-iiwa-driver's flags and constants.
struct IiwaDriverConfig {
  DriverModel model = DriverModel::kIdeal;
  KukaApp app = KukaApp::kTorqueOnly;
  double start_command_guard_s =
      0.25;  //!< --start_command_guard: a command this soon after the first status: exit
  double command_expire_s = 0.05;  //!< --command_expire (TorqueOnly): older commands give way to the hold PD
  JointVector hold_kp = (JointVector() << 1000, 1000, 1000, 500, 500, 500, 500).finished();  //!< [Nm/rad]
  JointVector hold_kd = (JointVector() << 50, 50, 50, 50, 35, 35, 35).finished();            //!< [Nm s/rad]
  //! [Nm] --ext_trq_limit 60 x [1, 1, 1, 0.5, 0.2, 0.2, 0.1]: |external torque| above this on any joint: exit
  JointVector ext_torque_limit_nm = drake_driver_ext_torque_limit_nm();
  bool restart_fri = false;      //!< --restart_fri: follow LCM again after the session re-entered commanding
  int clock_sync_samples = 200;  //!< statuses before the host-clock filter is trusted (utime -1 until then)
  int64_t host_clock_offset_us = 0;  //!< [us] host clock minus robot clock (the robot clock is sim time)
  double velocity_cutoff_hz = 40;    //!< velocity low-pass cut-off ...
  double velocity_filter_dt_s =
      0.005;  //!< ... designed for this step (the driver's fixed kTimeStep, whatever the app)
  double joint_limit_margin_rad =
      0.017453292519943295;  //!< commanded positions clamped 1 deg inside the ranges
  //! [Nm/rad] the Torque app's joint stiffness (the TorqueOnly app: 0)
  JointVector app_stiffness_nm_rad = (JointVector() << 1000, 1000, 1000, 500, 500, 500, 500).finished();
  double app_damping_ratio = 1.0;  //!< the Torque app's joint damping ratio
};

//! What the driver sends the robot this period.
struct DriverCommand {
  JointVector q_rad = JointVector::Zero();   //!< position set-point (ignored by the robot at zero stiffness)
  JointVector tau_nm = JointVector::Zero();  //!< torque overlay (TORQUE mode)
  enum class Source : int8_t { kEntryHold, kLcm, kExpiredHold } source = Source::kEntryHold;
};

//! The emulated driver process. Not thread-safe; the engine calls everything.
class IiwaDriver {
 public:
  IiwaDriver(const IiwaDriverConfig& cfg, const JointVector& lower_rad, const JointVector& upper_rad);

  //! A fresh driver process (started or restarted by a person): guard, clock filter and command forgotten.
  void restart();
  bool running() const { return exit_reason_.empty(); }
  //! Why the driver exited ("" while it runs).
  const std::string& exit_reason() const { return exit_reason_; }

  //! An IIWA_COMMAND (already checked well-formed) at robot time now_us. Inside the start guard the driver
  //! exits; after it the command is the newest one and is kept. Returns false if the driver exited on it or
  //! was not running.
  bool on_command(int64_t now_us, const ArmCommand& cmd);

  //! The FRI session entered COMMANDING_ACTIVE with the arm at q. A second entry inhibits motion (the driver
  //! holds this pose and ignores LCM) unless restart_fri.
  void on_commanding_entered(const JointVector& q);
  bool inhibited() const { return inhibited_; }

  //! The command for this period: the newest LCM command (positions clamped inside the ranges), or the pose
  //! held since entering commanding, or (TorqueOnly, command expired) the driver's PD around the pose where
  //! it expired, from the measured q and the driver's filtered velocity.
  DriverCommand command(int64_t now_us, const JointVector& q_measured);

  //! A status is published: its measurements go through the driver. Returns false (and the driver exits)
  //! when an external torque exceeds its limit.
  bool on_robot_state(int64_t robot_utime, const JointVector& q_measured, const JointVector& tau_external_nm);
  //! The status utime: the robot clock on the host clock, -1 while the clock filter settles.
  int64_t status_utime() const { return utime_; }
  //! The filtered velocity estimate [rad/s].
  const JointVector& velocity() const { return qd_filtered_; }
  //! IIWA_STATUS_TELEMETRY: host and robot utimes of the last status, and the estimated offset.
  int64_t host_utime() const { return host_utime_; }
  int64_t robot_utime() const { return robot_utime_; }
  int64_t estimated_offset_us() const { return have_state_ ? offset_estimate_us_ : 0; }

  const IiwaDriverConfig& config() const { return cfg_; }

 private:
  IiwaDriverConfig cfg_;
  JointVector lower_, upper_;
  std::string exit_reason_;
  int64_t first_status_us_ = -1;
  bool have_command_ = false;
  ArmCommand cmd_;
  int64_t cmd_received_us_ = -1;
  bool entered_before_ = false, inhibited_ = false;
  JointVector q_entry_ = JointVector::Zero(), q_expired_hold_ = JointVector::Zero();
  bool expired_ = false;
  // status side
  bool have_state_ = false;
  int samples_ = 0;
  int64_t utime_ = -1, host_utime_ = 0, robot_utime_ = 0, last_robot_utime_ = -1, offset_estimate_us_ = 0;
  JointVector q_last_ = JointVector::Zero(), qd_filtered_ = JointVector::Zero();
  double alpha_ = 0;
};

}  // namespace juggler::sim

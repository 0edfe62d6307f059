#include "sim/engine/iiwa_driver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace juggler::sim {

int64_t app_period_us(KukaApp app) { return app == KukaApp::kTorqueOnly ? 1000 : 5000; }

const char* app_name(KukaApp app) {
  switch (app) {
    case KukaApp::kTorqueOnly:
      return "torque_only";
    case KukaApp::kTorque:
      return "torque";
    case KukaApp::kPosition:
      return "position";
  }
  return "?";
}

bool parse_app(const std::string& name, KukaApp& out) {
  for (KukaApp a : {KukaApp::kTorqueOnly, KukaApp::kTorque, KukaApp::kPosition})
    if (name == app_name(a)) {
      out = a;
      return true;
    }
  return false;
}

bool parse_driver_model(const std::string& name, DriverModel& out) {
  if (name == "ideal")
    out = DriverModel::kIdeal;
  else if (name == "drake_iiwa_driver")
    out = DriverModel::kDrake;
  else
    return false;
  return true;
}

IiwaDriver::IiwaDriver(const IiwaDriverConfig& cfg, const JointVector& lower_rad,
                       const JointVector& upper_rad)
    : cfg_(cfg), lower_(lower_rad), upper_(upper_rad) {
  // The driver's first-order filter: val = alpha val + (1 - alpha) input, alpha = 1 - dt / (dt + RC).
  const double rc = 1.0 / (2 * M_PI * cfg_.velocity_cutoff_hz);
  alpha_ = 1.0 - cfg_.velocity_filter_dt_s / (cfg_.velocity_filter_dt_s + rc);
  restart();
}

void IiwaDriver::restart() {
  exit_reason_.clear();
  first_status_us_ = -1;
  have_command_ = false;
  cmd_ = ArmCommand();
  cmd_received_us_ = -1;
  entered_before_ = inhibited_ = expired_ = false;
  have_state_ = false;
  samples_ = 0;
  utime_ = -1;
  last_robot_utime_ = -1;
  qd_filtered_.setZero();
}

bool IiwaDriver::on_command(int64_t now_us, const ArmCommand& cmd) {
  if (!running()) return false;
  // The guard runs from the first status the driver published; a command before any status is inside it too.
  const auto guard_us = static_cast<int64_t>(cfg_.start_command_guard_s * 1e6);
  if (first_status_us_ < 0 || now_us - first_status_us_ < guard_us) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "first command received within guard time (%.3f s after the first status, guard %.3f s)",
                  first_status_us_ < 0 ? 0.0 : (now_us - first_status_us_) * 1e-6,
                  cfg_.start_command_guard_s);
    exit_reason_ = why;
    return false;
  }
  cmd_ = cmd;
  have_command_ = true;
  cmd_received_us_ = now_us;
  expired_ = false;
  return true;
}

void IiwaDriver::on_commanding_entered(const JointVector& q) {
  q_entry_ = q;
  if (entered_before_ && !cfg_.restart_fri)
    inhibited_ = true;  // something went wrong: hold, ignore LCM for good
  entered_before_ = true;
}

DriverCommand IiwaDriver::command(int64_t now_us, const JointVector& q_measured) {
  DriverCommand out;
  out.q_rad = q_entry_;
  if (inhibited_) return out;
  const bool torque_only = cfg_.app == KukaApp::kTorqueOnly;
  const bool fresh = have_command_ && (!torque_only || now_us - cmd_received_us_ <=
                                                           static_cast<int64_t>(cfg_.command_expire_s * 1e6));
  if (fresh) {
    out.source = DriverCommand::Source::kLcm;
    for (int i = 0; i < kNumJoints; ++i)
      out.q_rad(i) = std::clamp(cmd_.q_rad(i), lower_(i) + cfg_.joint_limit_margin_rad,
                                upper_(i) - cfg_.joint_limit_margin_rad);
    if (!cmd_.has_positions) out.q_rad = q_measured;
    if (cmd_.has_torques) out.tau_nm = cmd_.tau_nm;
    return out;
  }
  if (!torque_only) return out;  // Torque / Position apps before the first command: the entry pose, no torque
  // TorqueOnly without a live command (none yet, or expired): the driver's own PD around where it took over.
  if (!expired_) {
    q_expired_hold_ = have_command_ ? q_measured : q_entry_;
    expired_ = true;
  }
  out.source = DriverCommand::Source::kExpiredHold;
  out.q_rad = q_measured;
  out.tau_nm =
      cfg_.hold_kp.cwiseProduct(q_expired_hold_ - q_measured) - cfg_.hold_kd.cwiseProduct(qd_filtered_);
  return out;
}

bool IiwaDriver::on_robot_state(int64_t robot_utime, const JointVector& q_measured,
                                const JointVector& tau_external_nm) {
  if (!running()) return false;
  if (first_status_us_ < 0) first_status_us_ = robot_utime;
  // Velocity: the filtered difference of measured positions over the robot clock's step.
  if (last_robot_utime_ >= 0 && robot_utime != last_robot_utime_) {
    const double dt = (robot_utime - last_robot_utime_) * 1e-6;
    const JointVector raw = (q_measured - q_last_) / dt;
    qd_filtered_ = alpha_ * qd_filtered_ + (1 - alpha_) * raw;
  }
  last_robot_utime_ = robot_utime;
  q_last_ = q_measured;
  // Host clock: the filter of (host - robot) is trusted after clock_sync_samples measurements.
  robot_utime_ = robot_utime;
  host_utime_ = robot_utime + cfg_.host_clock_offset_us;
  offset_estimate_us_ = cfg_.host_clock_offset_us;
  have_state_ = true;
  if (samples_ < cfg_.clock_sync_samples) ++samples_;
  utime_ = samples_ >= cfg_.clock_sync_samples ? host_utime_ : -1;
  for (int i = 0; i < kNumJoints; ++i) {
    if (std::abs(tau_external_nm(i)) > cfg_.ext_torque_limit_nm(i)) {
      char why[160];
      std::snprintf(why, sizeof why, "unsafe state: joint %d external torque %.2f Nm beyond the limit %.2f",
                    i + 1, tau_external_nm(i), cfg_.ext_torque_limit_nm(i));
      exit_reason_ = why;
      return false;
    }
  }
  return true;
}

}  // namespace juggler::sim

#include "sim/engine/wsg_driver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace juggler::sim {

bool parse_wsg_driver_model(const std::string& name, WsgDriverModel& out) {
  if (name == "ideal")
    out = WsgDriverModel::kIdeal;
  else if (name == "drake_schunk_driver")
    out = WsgDriverModel::kDrake;
  else
    return false;
  return true;
}

WsgDriver::WsgDriver(const WsgDriverConfig& cfg) : cfg_(cfg) { restart(); }

void WsgDriver::restart() {
  // Without homing it listens from the start and its first step is a pass.
  phase_ = cfg_.home_at_start ? Phase::kStart : Phase::kRunning;
  command_ = WsgCommand{0, 0, 0};  // before any command the driver acts on a zeroed message: 0 mm, 0 N
  executing_target_mm_ = 0;        // it believes the gripper executes a move to 0 mm until it sends one
  seen_ = GripperState();
  next_update_us_ = -1;
  pushed_us_ = -1;
  next_pass_us_ = std::numeric_limits<int64_t>::min();
  leg_start_us_ = 0;
  rest_since_us_ = -1;
}

bool WsgDriver::on_command(const WsgCommand& c) {
  // It subscribes only after homing: earlier messages are not queued anywhere.
  if (phase_ != Phase::kRunning) return false;
  // A pass drains every pending message, so the last one to arrive wins; utime is never looked at.
  command_ = c;
  return true;
}

WsgMove WsgDriver::home_leg(int64_t now_us, double base_mm) {
  leg_start_us_ = now_us;
  rest_since_us_ = -1;
  return WsgMove{base_mm - cfg_.base_offset_mm, cfg_.home_force_n, cfg_.max_speed_mm_s};
}

WsgDriver::Pass WsgDriver::step(int64_t now_us, const GripperState& g) {
  Pass p;
  // The gripper pushes its width, speed and force at a fixed interval; the driver only knows the last push.
  const int64_t up = cfg_.gripper_update_period_us;
  if (up <= 0 || next_update_us_ < 0 || now_us >= next_update_us_) {
    const GripperState before = seen_;
    seen_ = g;
    if (cfg_.speed_from_pushes && pushed_us_ >= 0 &&
        now_us > pushed_us_)  // the encoder's change since the last push
      seen_.speed_mm_s = (g.gap_mm - before.gap_mm) / (1e-6 * static_cast<double>(now_us - pushed_us_));
    pushed_us_ = now_us;
    const double res = cfg_.speed_resolution_mm_s;
    if (res > 0) seen_.speed_mm_s = res * std::round(seen_.speed_mm_s / res);
    if (next_update_us_ < 0) next_update_us_ = now_us;
    while (up > 0 && next_update_us_ <= now_us) next_update_us_ += up;
  }

  if (phase_ == Phase::kStart) {
    // Calibration homes in the negative direction first (fingers closed) ...
    phase_ = Phase::kHomeClose;
    p.moved = true;
    p.move = home_leg(now_us, 0);
  } else if (homing()) {
    // Each homing command blocks until the gripper replies (motion over) or 4 s pass, then the next one goes.
    if (now_us > leg_start_us_) {
      const bool rest = std::abs(g.speed_mm_s) <= cfg_.home_rest_speed_mm_s;
      rest_since_us_ = rest ? (rest_since_us_ < 0 ? now_us : rest_since_us_) : -1;
    }
    const bool done = (rest_since_us_ >= 0 && now_us - rest_since_us_ >= cfg_.home_settle_us) ||
                      now_us - leg_start_us_ >= cfg_.home_timeout_us;
    if (done && phase_ == Phase::kHomeClose) {
      // ... then in the positive direction: fully open (base separation = stroke).
      phase_ = Phase::kHomeOpen;
      p.moved = true;
      p.move = home_leg(now_us, cfg_.stroke_mm);
    } else if (done) {
      // Homed: it subscribes and runs its first pass at once.
      phase_ = Phase::kRunning;
      next_pass_us_ = now_us;
    }
  }
  p.homing = homing();

  if (phase_ == Phase::kRunning && now_us >= next_pass_us_) run_pass(now_us, &p);
  return p;
}

void WsgDriver::run_pass(int64_t now_us, Pass* p) {
  // The sleep starts after the pass: the next pass is one loop period after this one.
  next_pass_us_ = now_us + cfg_.loop_period_us;
  p->ran = true;

  const double position_mm = seen_.gap_mm + cfg_.base_offset_mm;  // the WSG reports base separation
  // Positions are capped at the stroke (no lower bound); the force sign is dropped, then capped at overdrive.
  const double target_mm = std::min(command_.target_mm, cfg_.stroke_mm);
  const double force_n = std::min(std::abs(command_.force_n), cfg_.max_force_n);

  // Resend when the commanded force is off the MEASURED force by more than the deadband ...
  bool resend = std::abs(force_n - seen_.force_n) > cfg_.force_deadband_n;
  // ... or when the new target and the executing one lie on opposite sides of the current position.
  if (target_mm > position_mm && position_mm > executing_target_mm_) resend = true;
  if (target_mm < position_mm && position_mm < executing_target_mm_) resend = true;
  if (resend) {
    executing_target_mm_ = target_mm;
    p->moved = true;
    p->move = WsgMove{target_mm - cfg_.base_offset_mm, force_n, cfg_.max_speed_mm_s};  // always at full speed
  }

  p->status.utime = now_us + cfg_.host_clock_offset_us;  // stamped with the host clock
  p->status.position_mm = position_mm;
  p->status.speed_mm_s = seen_.speed_mm_s;
  // The WSG's force has no sign: the driver negates it unless the fingers are opening (speed > 0).
  p->status.force_n = seen_.speed_mm_s > 0 ? seen_.force_n : -seen_.force_n;
}

}  // namespace juggler::sim

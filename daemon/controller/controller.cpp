#include "daemon/controller/controller.hpp"

#include <cmath>
#include <cstdio>

namespace juggler::controller {

const char* to_string(Lifecycle l) {
  switch (l) {
    case Lifecycle::kUnconfigured:
      return "unconfigured";
    case Lifecycle::kInactive:
      return "inactive";
    case Lifecycle::kActive:
      return "active";
    case Lifecycle::kFault:
      return "fault";
  }
  return "?";
}

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kHold:
      return "hold";
    case Mode::kTracking:
      return "tracking";
    case Mode::kStopping:
      return "stopping";
    case Mode::kStaleStatus:
      return "stale-status";
    case Mode::kRobotStopped:
      return "robot-stopped";
  }
  return "?";
}

Controller::Controller(const ControllerConfig& config, const RobotDescription& robot)
    : config_(config),
      robot_(robot),
      lower_(robot.lower()),
      upper_(robot.upper()),
      law_(robot, config),
      recorder_(config.fault_history_cycles) {
  status_.lifecycle = Lifecycle::kInactive;
}

void Controller::activate(const RobotState& s) {
  hold_ = s.q;
  desired_ = JointSample();
  desired_.q = s.q;
  queue_.clear();
  num_events_ = 0;
  status_.mode = Mode::kHold;
  status_.lifecycle = Lifecycle::kActive;
  status_.active_segment_id = -1;
  ++status_.activations;
}

void Controller::deactivate(Mode why) {
  queue_.clear();
  num_events_ = 0;
  status_.lifecycle = Lifecycle::kInactive;
  status_.mode = why;
  status_.active_segment_id = -1;
  status_.queued_segments = 0;
}

bool Controller::watchdog(std::int64_t now_wall_us, std::int64_t last_status_wall_us) {
  const bool active = status_.lifecycle == Lifecycle::kActive || status_.lifecycle == Lifecycle::kFault;
  if (!active || config_.lockstep) return false;
  if (!status_is_stale(now_wall_us, last_status_wall_us,
                       static_cast<std::int64_t>(config_.status_timeout_ms * 1000)))
    return false;
  deactivate(Mode::kStaleStatus);
  return true;
}

void Controller::set_robot_commanding(bool commanding) {
  const bool active = status_.lifecycle == Lifecycle::kActive || status_.lifecycle == Lifecycle::kFault;
  // only a robot seen commanding that stops drops the plan (at start-up it has not commanded yet)
  if (!commanding && robot_commanding_ == 1 && active) deactivate(Mode::kRobotStopped);
  robot_commanding_ = commanding ? 1 : 0;
  status_.robot_commanding = commanding;
}

bool Controller::robot_clock_gap(std::int64_t now_utime, std::int64_t last_status_utime) {
  const bool active = status_.lifecycle == Lifecycle::kActive || status_.lifecycle == Lifecycle::kFault;
  if (!active || last_status_utime < 0 || now_utime <= last_status_utime) return false;
  if (now_utime - last_status_utime <= static_cast<std::int64_t>(config_.status_timeout_ms * 1000))
    return false;
  deactivate(Mode::kStaleStatus);
  return true;
}

bool Controller::unconfirmed_leap(std::int64_t now_utime, std::int64_t last_status_utime) {
  const auto limit = static_cast<std::int64_t>(config_.status_timeout_ms * 1000);
  const bool leap = last_status_utime >= 0 && now_utime - last_status_utime > limit;
  const bool confirms = leap_utime_ >= 0 && now_utime > leap_utime_ && now_utime - leap_utime_ <= limit;
  if (!leap || confirms) {
    leap_utime_ = -1;
    return false;
  }
  leap_utime_ = now_utime;
  char why[kReasonLength];
  std::snprintf(
      why, sizeof why,
      "IIWA_STATUS: robot clock %.1f ms ahead of the last status and not yet confirmed by a second; ignored",
      (now_utime - last_status_utime) * 1e-3);
  reject_message(why);
  return true;
}

void Controller::count_missed_cycle() {
  if (status_.lifecycle == Lifecycle::kActive || status_.lifecycle == Lifecycle::kFault)
    ++status_.missed_cycles;
}

void Controller::reject_message(const char* why) {
  ++status_.messages_rejected;
  std::snprintf(status_.last_message_rejection, sizeof status_.last_message_rejection, "%s", why);
}

void Controller::raise_fault(const char* why) {
  ++status_.faults;
  std::snprintf(status_.last_fault, sizeof status_.last_fault, "%s", why);
  freeze_pending_ = true;  // the dump is frozen after this cycle is recorded
}

void Controller::reset_interval() {
  status_.tracking_sq_sum.setZero();
  status_.tracking_samples = 0;
}

int Controller::take_gripper_commands(GripperCommand* out, int max) {
  const int n = num_due_ < max ? num_due_ : max;
  for (int i = 0; i < n; ++i) out[i] = due_[i];
  num_due_ = 0;
  return n;
}

void Controller::start_stop(std::int64_t from_utime, const JointSample& from) {
  queue_.clear();
  stop_.plan(from_utime, from, robot_.profile.acceleration_rad_s2, config_.stop_acceleration_fraction,
             config_.stop_min_duration_s, lower_.array() + config_.range_margin_rad,
             upper_.array() - config_.range_margin_rad);
  status_.mode = Mode::kStopping;
  status_.active_segment_id = -1;
}

JointSample Controller::reference(std::int64_t utime) const {
  if (const auto* e = queue_.find(utime)) return e->segment->sample(utime);
  if (!queue_.empty() && utime >= queue_.end_utime()) {
    const auto& tail = queue_.at(queue_.size() - 1);  // the plan's final state
    return tail.segment->sample(tail.end_utime);
  }
  if (status_.mode == Mode::kStopping) return stop_.sample(utime);
  JointSample h;
  h.q = hold_;
  return h;
}

// The mode machine: what to command at `now`.
JointSample Controller::advance(std::int64_t now) {
  if (!queue_.empty() && now >= queue_.end_utime()) {
    // The plan ran out: come smoothly to rest from its final state.
    const auto& tail = queue_.at(queue_.size() - 1);
    start_stop(tail.end_utime, tail.segment->sample(tail.end_utime));
  } else if (status_.mode == Mode::kTracking &&
             plan_is_stale(now, last_plan_utime_, static_cast<std::int64_t>(config_.plan_stale_s * 1e6))) {
    start_stop(now, desired_);
    raise_fault("stale plan: no PLAN for longer than timeouts.plan_stale_s; stopping");
  }
  if (const auto* e = queue_.find(now)) {
    status_.mode = Mode::kTracking;
    status_.active_segment_id = e->segment->segment_id;
    JointSample s = e->segment->sample(now);
    queue_.drop_before(now);
    return s;
  }
  if (status_.mode == Mode::kTracking) status_.mode = Mode::kHold;  // (cannot happen: no gaps are accepted)
  if (status_.mode == Mode::kStopping) {
    if (!stop_.done(now)) return stop_.sample(now);
    hold_ = stop_.final();
    status_.mode = Mode::kHold;
  }
  JointSample h;
  h.q = hold_;
  return h;
}

void Controller::fire_events(std::int64_t now) {
  int fired = 0;
  const auto lead_us = static_cast<std::int64_t>(config_.gripper.command_lead_ms() * 1e3);
  while (fired < num_events_ && events_[fired].utime - lead_us <= now) {
    const auto& e = events_[fired];
    if (num_due_ < kMaxQueuedEvents)
      due_[num_due_++] = GripperCommand{now, config_.gripper.to_driver_mm(e.width_mm), e.force_n};
    holding_ = e.close && e.holds_mass;
    ++fired;
  }
  if (fired) {
    for (int i = fired; i < num_events_; ++i) events_[i - fired] = events_[i];
    num_events_ -= fired;
  }
  status_.holding_ball = holding_;
}

void Controller::splice_events(const PreparedPlan& plan, std::int64_t from_utime) {
  int kept = 0;
  for (int i = 0; i < num_events_; ++i)
    if (events_[i].utime < from_utime) events_[kept++] = events_[i];
  num_events_ = kept;
  for (const auto& e : plan.events) {
    if (num_events_ >= kMaxQueuedEvents) break;
    int pos = num_events_;
    while (pos > 0 && events_[pos - 1].utime > e.utime) {
      events_[pos] = events_[pos - 1];
      --pos;
    }
    events_[pos] = e;
    ++num_events_;
  }
}

bool Controller::submit(PreparedPlan* plan) {
  char why[kReasonLength];
  auto reject = [&](const char* text, RejectReason reason) {
    ++status_.plans_rejected;
    status_.rejected_plan_id = plan->plan_id;
    status_.rejection_reason = reason;
    std::snprintf(status_.last_rejection, sizeof status_.last_rejection, "%s", text);
    return false;
  };
  if (!plan) return false;
  if (!plan->rejection.empty())
    return reject(plan->rejection.c_str(),
                  plan->reason == RejectReason::kNone ? RejectReason::kMalformed : plan->reason);
  const long long id = static_cast<long long>(plan->plan_id);
  if (status_.lifecycle != Lifecycle::kActive && status_.lifecycle != Lifecycle::kFault) {
    std::snprintf(why, sizeof why, "plan %lld: controller is %s (no robot status yet)", id,
                  to_string(status_.lifecycle));
    return reject(why, RejectReason::kNotReady);
  }
  if (robot_commanding_ == 0) {  // (-1: no status yet)
    std::snprintf(why, sizeof why,
                  "plan %lld: the robot is not commanding (its status has no interpolator position)", id);
    return reject(why, RejectReason::kNotReady);
  }
  const auto& first = plan->segments.front();
  const std::int64_t now = status_.utime, from = first.begin_utime;
  if (from < now - static_cast<std::int64_t>(config_.plan_max_past_s * 1e6)) {
    std::snprintf(why, sizeof why, "plan %lld: starts %.1f ms in the past (timeouts.plan_max_past_s)", id,
                  (now - from) * 1e-3);
    return reject(why, RejectReason::kTiming);
  }
  if (from > now + static_cast<std::int64_t>(config_.plan_max_future_s * 1e6)) {
    std::snprintf(why, sizeof why, "plan %lld: starts %.3f s in the future (timeouts.plan_max_future_s)", id,
                  (from - now) * 1e-6);
    return reject(why, RejectReason::kTiming);
  }
  if (plan->segments.back().end_utime <= now) {
    std::snprintf(why, sizeof why, "plan %lld: ends before the robot clock", id);
    return reject(why, RejectReason::kTiming);
  }
  if (!queue_.empty() && from > queue_.end_utime()) {
    std::snprintf(why, sizeof why, "plan %lld: starts %.1f ms after the current plan ends (gap)", id,
                  (from - queue_.end_utime()) * 1e-3);
    return reject(why, RejectReason::kTiming);
  }
  if (!queue_.can_splice(static_cast<int>(plan->segments.size()), from)) {
    std::snprintf(why, sizeof why, "plan %lld: plan queue full", id);
    return reject(why, RejectReason::kQueueFull);
  }
  // Continuity where the new plan takes over: at its start, or now if it starts in the past.
  const std::int64_t at = from > now ? from : now;
  const JointSample old = reference(at);
  const JointSample neu = first.sample(at);
  char jump[kReasonLength - 40];
  if (!splice_continuous(old, neu, config_, jump, sizeof jump)) {
    std::snprintf(why, sizeof why, "plan %lld: %s", id, jump);
    return reject(why, RejectReason::kSplice);
  }
  queue_.splice(plan);
  splice_events(*plan, from);
  last_plan_utime_ = now;
  ++status_.plans_accepted;
  status_.queued_segments = queue_.size();
  if (status_.lifecycle == Lifecycle::kFault) status_.lifecycle = Lifecycle::kActive;
  return true;
}

bool Controller::plausible(const RobotState& s, char* why, int len) const {
  if (const auto bad = find_non_finite(s.q)) {
    std::snprintf(why, len, "IIWA_STATUS: joint %d measured position is not finite", bad.joint + 1);
    return false;
  }
  if (const auto bad = find_non_finite(s.qd)) {
    std::snprintf(why, len, "IIWA_STATUS: joint %d estimated velocity is not finite", bad.joint + 1);
    return false;
  }
  // Physically impossible readings (beyond the hard stops, or far beyond the speed limits) are corrupt data,
  // not a robot state: rejected like non-finite ones, so they can neither re-latch nor move the hold pose.
  JointVector q_check = s.q;
  if (const auto p = clamp_position_to_range(q_check, lower_, upper_, -kImplausibleRangeExcessRad)) {
    std::snprintf(why, len, "IIWA_STATUS: joint %d measured position %.3g rad beyond its hard stop",
                  p.joint + 1, p.value);
    return false;
  }
  if (const auto v = check_speed(s.qd, robot_.profile.velocity_rad_s, kImplausibleSpeedFactor - 1)) {
    std::snprintf(why, len, "IIWA_STATUS: joint %d estimated velocity %.3g rad/s is implausible", v.joint + 1,
                  v.value);
    return false;
  }
  return true;
}

bool Controller::update(const RobotState& s, Command& out) {
  if (status_.lifecycle == Lifecycle::kUnconfigured) return false;
  {
    char why[kReasonLength];
    if (!plausible(s, why, sizeof why)) {
      reject_message(why);
      return false;
    }
  }
  if (status_.lifecycle == Lifecycle::kInactive || (have_status_ && s.utime < status_.utime)) activate(s);
  have_status_ = true;
  const std::int64_t now = s.utime;
  status_.utime = now;
  ++status_.cycles;
  fire_events(now);

  JointSample des = advance(now);
  char why[kReasonLength];
  const bool moving = status_.mode != Mode::kHold;
  // Speed beyond the profile: fault, come to rest.
  if (status_.mode == Mode::kTracking) {
    if (const auto v = check_speed(des.qd, robot_.profile.velocity_rad_s, config_.limit_tolerance)) {
      std::snprintf(why, sizeof why, "desired joint %d speed %.3f rad/s beyond the profile's %.3f; stopping",
                    v.joint + 1, v.value, v.limit);
      raise_fault(why);
      start_stop(now, des);
      des = stop_.sample(now);
    }
  }
  // The robot does not follow (a driver holding the arm with its own PD, a collision): fault, come to rest
  // from where the arm really is instead of winding the PD up against it.
  if (status_.mode == Mode::kTracking) {
    const JointVector err = (des.q - s.q).cwiseAbs();
    int j = 0;
    if (err.maxCoeff(&j) > config_.tracking_error_fault_rad) {
      std::snprintf(why, sizeof why,
                    "joint %d tracking error %.1f mrad beyond %.1f: the robot does not follow; stopping",
                    j + 1, 1e3 * err(j), 1e3 * config_.tracking_error_fault_rad);
      raise_fault(why);
      JointSample measured;
      measured.q = s.q;
      measured.qd = s.qd;
      start_stop(now, measured);
      des = stop_.sample(now);
    }
  }
  // Position beyond the ranges (with margin while moving): clamp, fault, hold there.
  if (const auto p =
          clamp_position_to_range(des.q, lower_, upper_, moving ? config_.range_margin_rad : 0.0)) {
    std::snprintf(why, sizeof why, "desired joint %d position %.4f rad beyond its range, clamped to %.4f",
                  p.joint + 1, p.value, p.limit);
    raise_fault(why);
    queue_.clear();
    hold_ = des.q;
    des.qd.setZero();
    des.qdd.setZero();
    status_.mode = Mode::kHold;
    status_.active_segment_id = -1;
  }
  JointVector tau = law_.torque(des, s, holding_);
  if (const auto t = clamp_torque(tau, robot_.profile.torque_nm)) {
    std::snprintf(why, sizeof why, "joint %d torque %.2f Nm beyond the profile's %.2f, clamped", t.joint + 1,
                  t.value, t.limit);
    raise_fault(why);
  }
  if (find_non_finite(des.q) || find_non_finite(tau)) {
    raise_fault("non-finite command replaced by a hold at the measured pose");
    queue_.clear();
    hold_ = s.q;
    des = JointSample();
    des.q = s.q;
    tau = law_.feedforward(s.q, JointVector::Zero(), JointVector::Zero(), holding_);
    if (find_non_finite(tau)) tau.setZero();
    status_.mode = Mode::kHold;
    status_.lifecycle = Lifecycle::kFault;
  }
  desired_ = des;
  out.utime = now;
  out.q_rad = des.q;
  out.tau_nm = tau;

  status_.tracking_error_rad = des.q - s.q;
  status_.tracking_sq_sum += status_.tracking_error_rad.cwiseAbs2();
  ++status_.tracking_samples;
  status_.desired_q_rad = des.q;
  status_.queued_segments = queue_.size();
  CycleRecord r;
  r.utime = now;
  r.mode = static_cast<std::int8_t>(status_.mode);
  r.q = s.q;
  r.qd = s.qd;
  r.q_des = des.q;
  r.qd_des = des.qd;
  r.qdd_des = des.qdd;
  r.tau = tau;
  recorder_.record(r);
  if (freeze_pending_) {  // one dump per episode: the first fault, then again after dump_interval_s
    const auto interval = static_cast<std::int64_t>(config_.fault_dump_interval_s * 1e6);
    if ((last_freeze_utime_ < 0 || now - last_freeze_utime_ >= interval || now < last_freeze_utime_) &&
        recorder_.freeze(status_.last_fault))
      last_freeze_utime_ = now;
    freeze_pending_ = false;
  }
  return true;
}

}  // namespace juggler::controller

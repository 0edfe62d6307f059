#include "sim/engine/fri_session.hpp"

namespace juggler::sim {

FriSession::FriSession(const FriConfig& cfg) : cfg_(cfg) { reset(0); }

void FriSession::reset(int64_t now_us) {
  state_ = FriState();
  state_.utime = now_us;
  guard_until_us_ = now_us + static_cast<int64_t>(cfg_.start_guard_s * 1e6);
  last_command_us_ = -1;
  steady_ = 0;
  window_.fill(false);
  window_pos_ = window_count_ = 0;
}

std::string FriSession::on_command(int64_t now_us, CommandMode mode) {
  if (now_us < guard_until_us_)
    return "start guard: command " + std::to_string((guard_until_us_ - now_us) / 1000) + " ms too early";
  if (latched()) return "fault latched (" + state_.fault_detail + "); send SIM_CONTROL RESET";
  if (active() && mode != state_.mode) return "command mode change while commanding";
  if (!active()) state_.mode = mode;
  last_command_us_ = now_us;
  return "";
}

FriSession::Transition FriSession::update(int64_t now_us, bool fresh) {
  Transition t;
  const FriState before = state_;
  state_.utime = now_us;
  window_count_ += (fresh ? 1 : 0) - (window_[window_pos_] ? 1 : 0);
  window_[window_pos_] = fresh;
  window_pos_ = (window_pos_ + 1) % static_cast<int>(window_.size());
  const double rate = window_count_ / static_cast<double>(window_.size());
  state_.quality = rate >= 0.95  ? Quality::kExcellent
                   : rate >= 0.8 ? Quality::kGood
                   : rate >= 0.5 ? Quality::kFair
                                 : Quality::kPoor;
  state_.command_age_ms = last_command_us_ < 0 ? -1 : (now_us - last_command_us_) * 1e-3;
  steady_ = fresh ? steady_ + 1 : 0;

  if (active()) {
    if (state_.command_age_ms > cfg_.command_timeout_ms) {
      state_.session = Session::kMonitoringReady;
      state_.brakes = true;
      state_.fault = Fault::kCommandTimeout;
      state_.fault_detail =
          "no command for " + std::to_string(static_cast<int>(state_.command_age_ms)) + " ms";
      steady_ = 0;
      t.timed_out = true;
    }
  } else if (!latched()) {
    if (steady_ >= cfg_.steady_commands) {
      state_.session = Session::kCommandingActive;
      state_.brakes = false;
      state_.fault = Fault::kNone;
      state_.fault_detail.clear();
      t.activated = true;
    } else if (steady_ > 0) {
      state_.session = Session::kCommandingWait;
    } else if (state_.session == Session::kCommandingWait) {
      state_.session = Session::kMonitoringReady;
    }
  }
  t.changed = before.session != state_.session || before.mode != state_.mode ||
              before.quality != state_.quality || before.brakes != state_.brakes ||
              before.fault != state_.fault;
  return t;
}

void FriSession::fault(Fault f, const std::string& detail) {
  state_.session = Session::kMonitoringReady;
  state_.brakes = true;
  state_.fault = f;
  state_.fault_detail = detail;
  steady_ = 0;
}

}  // namespace juggler::sim

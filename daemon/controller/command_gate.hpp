// When the controller may send its first command. drake-iiwa-driver exits on a command that arrives within
// its start guard (0.25 s after its first status) and stamps its first statuses utime -1 while its host-clock
// filter settles; a controller started with (or before) the driver must stay silent through both. The gate
// counts statuses from the first one seen and opens after `hold_off_s` of them, counted at the FRI period
// (a lost status only makes the wait longer), once the clock is synced. A -1 after that is a restarted
// driver: the gate closes and counts again. Pure logic; allocation-free.
#pragma once

#include <cstdint>

namespace juggler::controller {

class CommandGate {
 public:
  //! Utime of a status whose robot clock the driver has not synced to the host yet.
  static constexpr std::int64_t kUnsynced = -1;

  CommandGate(double hold_off_s, std::int64_t period_us)
      : needed_(static_cast<std::int64_t>(hold_off_s * 1e6 / static_cast<double>(period_us) + 0.999999)) {}

  //! A well-formed status with this utime arrived; true if it may be answered with a command.
  bool on_status(std::int64_t utime) {
    if (utime == kUnsynced && open_) {
      open_ = false;  // the driver restarted
      seen_ = 0;
      ++restarts_;
    }
    if (utime != kUnsynced && utime == last_) return open_;  // the same status again (a lockstep re-publish)
    last_ = utime;
    ++seen_;
    open_ = utime != kUnsynced && seen_ > needed_;
    if (!open_) ++held_;
    return open_;
  }
  bool open() const { return open_; }
  //! Statuses left unanswered by the gate (total).
  std::int64_t held() const { return held_; }
  //! Times the gate closed again on a restarted driver's unsynced clock.
  std::int64_t restarts() const { return restarts_; }
  std::int64_t statuses_needed() const { return needed_; }

 private:
  std::int64_t needed_;
  std::int64_t seen_ = 0, held_ = 0, restarts_ = 0, last_ = kUnsynced;
  bool open_ = false;
};

}  // namespace juggler::controller

// The simulated clock of a run, live from IIWA_STATUS, for faults scheduled in simulated time; and the
// checks that keep injected garbage from moving it (shared with juggler-run's log reader).
#pragma once

#include <atomic>
#include <cstdint>
#include <juggler/iiwa_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "daemon/bus/receive_filter.hpp"

namespace juggler::launch {

//! Decodes IIWA_STATUS bytes that may be injected garbage: the joint count is checked before the generated
//! decoder sizes its arrays, the whole buffer must be one message of 7 joints with finite q and qd.
bool decode_status_checked(const void* data, uint32_t size, juggler::iiwa_status_t& m);

//! The simulated clock from IIWA_STATUS utimes that may include injected garbage (fixed, negative or huge
//! utimes): a utime moves it when it is >= 0 and, before any, at most 2 s, after, later than the clock by at
//! most 0.5 s; a longer gap (statuses lost) is taken once 3 utimes in a row confirm it (each later than the
//! previous one by at most 0.5 s).
class StatusClock {
 public:
  int64_t now() const { return now_; }
  bool advance(int64_t utime) {
    if (utime < 0) return false;
    if (now_ < 0 ? utime <= 2'000'000 : utime > now_ && utime - now_ <= kStepUs) return take(utime);
    if (utime <= now_) return false;
    run_ = (cand_ >= 0 && utime > cand_ && utime - cand_ <= kStepUs) ? run_ + 1 : 1;
    cand_ = utime;
    return run_ >= 3 ? take(utime) : false;
  }

 private:
  static constexpr int64_t kStepUs = 500'000;
  bool take(int64_t utime) {
    now_ = utime;
    cand_ = -1;
    run_ = 0;
    return true;
  }
  int64_t now_ = -1, cand_ = -1;
  int run_ = 0;
};

//! Listens to IIWA_STATUS on `url` in a thread of its own.
class SimClock {
 public:
  explicit SimClock(const std::string& url);
  ~SimClock();
  SimClock(const SimClock&) = delete;
  SimClock& operator=(const SimClock&) = delete;
  double seconds() const;  //!< [s] newest plausible status time; -1 before the first

 private:
  void on_status(const lcm::ReceiveBuffer* rb, const std::string&);
  lcm::LCM lcm_;
  std::unique_ptr<bus::ReceiveFilter> filter_;
  StatusClock clock_;  // the LCM thread's
  std::atomic<int64_t> utime_{-1};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

//! The simulated clock a supervisor's faults are timed by: a SimClock on `url` only when `needed` (the
//! scenario schedules faults); its socket on the robot bus would be woken by every message for nothing
//! else (a sixth of a lockstep run's CPU). seconds() is -1 without one.
class FaultClock {
 public:
  FaultClock(const std::string& url, bool needed) {
    if (needed) clock_.emplace(url);
  }
  double seconds() const { return clock_ ? clock_->seconds() : -1.0; }

 private:
  std::optional<SimClock> clock_;
};

}  // namespace juggler::launch

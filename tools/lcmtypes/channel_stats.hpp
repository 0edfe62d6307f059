// Per-channel traffic statistics (count, rate, bandwidth, arrival jitter) over a sliding wall-clock window.
#pragma once

#include <cstdint>
#include <deque>

namespace juggler::lcmtypes {

//! Statistics of one channel's arrivals; feed it every message, ask it at any time. Not thread-safe.
class ChannelStats {
 public:
  //! `window_s`: span of the rate, bandwidth and jitter figures [s].
  explicit ChannelStats(double window_s = 2.0) : window_s_(window_s) {}

  //! Records one message of `bytes` arriving at wall time `t_s` [s].
  void add(double t_s, int64_t bytes);

  int64_t count() const { return count_; }        //!< messages since start
  int64_t total_bytes() const { return bytes_; }  //!< bytes since start
  //! Messages per second over the window ending at `now_s` [Hz].
  double rate_hz(double now_s) const;
  //! Bytes per second over the window ending at `now_s` [B/s].
  double bandwidth_bps(double now_s) const;
  //! Standard deviation of the arrival intervals in the window [ms] (0 with fewer than 3 arrivals).
  double jitter_ms() const;
  //! Mean arrival interval in the window [ms] (0 with fewer than 2 arrivals).
  double mean_interval_ms() const;
  //! Largest arrival interval in the window [ms].
  double max_interval_ms() const;
  //! Mean rate from the first to the newest message [Hz] (0 with fewer than 2).
  double average_rate_hz() const;
  //! Wall time of the newest message [s] (0 before any).
  double last_s() const { return last_s_; }

 private:
  struct Arrival {
    double t_s;
    int64_t bytes;
  };
  void trim(double now_s) const;
  double span_s(double now_s) const;

  double window_s_;
  int64_t count_ = 0;
  int64_t bytes_ = 0;
  double first_s_ = 0.0;
  double last_s_ = 0.0;
  mutable std::deque<Arrival> recent_;
};

}  // namespace juggler::lcmtypes

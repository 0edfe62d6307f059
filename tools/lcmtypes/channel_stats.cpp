// ChannelStats: sliding-window rate, bandwidth and interval statistics.
#include "tools/lcmtypes/channel_stats.hpp"

#include <algorithm>
#include <cmath>

namespace juggler::lcmtypes {

void ChannelStats::add(double t_s, int64_t bytes) {
  if (count_ == 0) first_s_ = t_s;
  ++count_;
  bytes_ += bytes;
  last_s_ = t_s;
  recent_.push_back({t_s, bytes});
  trim(t_s);
}

void ChannelStats::trim(double now_s) const {
  while (!recent_.empty() && recent_.front().t_s < now_s - window_s_) recent_.pop_front();
}

double ChannelStats::span_s(double now_s) const {
  // Before a full window has passed since the first message, rates are over the time actually observed.
  return std::min(window_s_, std::max(now_s - first_s_, 1e-3));
}

double ChannelStats::rate_hz(double now_s) const {
  trim(now_s);
  return static_cast<double>(recent_.size()) / span_s(now_s);
}

double ChannelStats::bandwidth_bps(double now_s) const {
  trim(now_s);
  int64_t sum = 0;
  for (const auto& a : recent_) sum += a.bytes;
  return static_cast<double>(sum) / span_s(now_s);
}

double ChannelStats::mean_interval_ms() const {
  if (recent_.size() < 2) return 0.0;
  return 1e3 * (recent_.back().t_s - recent_.front().t_s) / static_cast<double>(recent_.size() - 1);
}

double ChannelStats::jitter_ms() const {
  if (recent_.size() < 3) return 0.0;
  const double mean = mean_interval_ms();
  double ss = 0.0;
  for (size_t i = 1; i < recent_.size(); ++i) {
    const double d = 1e3 * (recent_[i].t_s - recent_[i - 1].t_s) - mean;
    ss += d * d;
  }
  return std::sqrt(ss / static_cast<double>(recent_.size() - 1));
}

double ChannelStats::average_rate_hz() const {
  return count_ < 2 || last_s_ <= first_s_ ? 0.0 : static_cast<double>(count_ - 1) / (last_s_ - first_s_);
}

double ChannelStats::max_interval_ms() const {
  double m = 0.0;
  for (size_t i = 1; i < recent_.size(); ++i) m = std::max(m, 1e3 * (recent_[i].t_s - recent_[i - 1].t_s));
  return m;
}

}  // namespace juggler::lcmtypes

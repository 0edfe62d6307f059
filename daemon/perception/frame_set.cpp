#include "daemon/perception/frame_set.hpp"

#include <algorithm>
#include <cmath>

namespace juggler::perception {

FrameSetAssembler::FrameSetAssembler(int num_cameras, std::int64_t timeout_us)
    : timeout_us_(timeout_us), health_(num_cameras) {}

bool FrameSetAssembler::camera_ok(int i, std::int64_t utime) const {
  const auto& h = health_.at(i);
  return h.last_utime >= 0 && h.last_utime >= utime - timeout_us_;
}

std::int64_t FrameSetAssembler::rejected_total() const {
  std::int64_t n = 0;
  for (const auto& h : health_) n += h.rejected;
  return n;
}

void FrameSetAssembler::reject(int camera, const std::string& reason) {
  if (camera < 0 || camera >= static_cast<int>(health_.size())) return;
  ++health_[camera].rejected;
  health_[camera].last_error = reason;
}

bool FrameSetAssembler::complete() const {
  for (int i = 0; i < static_cast<int>(health_.size()); ++i) {
    if (!camera_ok(i, pending_.utime)) continue;  // a stopped camera is not waited for
    bool have = false;
    for (const auto& f : pending_.frames) have = have || f.camera == i;
    if (!have) return false;
  }
  return true;
}

std::optional<FrameSet> FrameSetAssembler::flush() {
  if (!has_pending_) return std::nullopt;
  has_pending_ = false;
  last_flushed_utime_ = pending_.utime;
  return std::move(pending_);
}

std::optional<FrameSet> FrameSetAssembler::add(DecodedFrame f) {
  if (f.camera < 0 || f.camera >= static_cast<int>(health_.size())) return std::nullopt;
  auto& h = health_[f.camera];
  if (f.utime <= last_flushed_utime_ || (has_pending_ && f.utime < pending_.utime)) {
    ++h.late;
    h.last_utime = std::max(h.last_utime, f.utime);  // late, but alive
    return std::nullopt;
  }
  std::optional<FrameSet> out;
  if (has_pending_ && f.utime > pending_.utime) {  // the pending set will not complete: flush it
    out = std::move(pending_);
    last_flushed_utime_ = out->utime;
    has_pending_ = false;
  }
  if (!has_pending_) {
    pending_ = FrameSet{f.utime, {}};
    has_pending_ = true;
  }
  for (auto& g : pending_.frames)
    if (g.camera == f.camera) {  // duplicate frame of a camera: keep the newest copy
      g = f;
      return out;
    }
  h.last_utime = f.utime;
  ++h.frames;
  pending_.frames.push_back(std::move(f));
  if (!out && complete()) {
    out = std::move(pending_);
    last_flushed_utime_ = out->utime;
    has_pending_ = false;
  }
  return out;
}

bool frame_set_due(std::int64_t previous_utime, std::int64_t utime, double rate_hz) {
  if (previous_utime < 0 || utime <= previous_utime || rate_hz <= 0) return false;
  if (previous_utime == 0) return true;  // slot 0, rendered after the first period
  const double slot_us = 1e6 / rate_hz;
  // the first slot after previous_utime
  auto k = static_cast<std::int64_t>(std::floor(static_cast<double>(previous_utime) / slot_us));
  while (std::llround(static_cast<double>(k) * slot_us) <= previous_utime) ++k;
  return std::llround(static_cast<double>(k) * slot_us) <= utime;
}

}  // namespace juggler::perception

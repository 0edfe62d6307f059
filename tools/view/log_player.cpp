#include "tools/view/log_player.hpp"

#include <algorithm>

#include "daemon/controller/translate.hpp"  // check_status_bytes, status_utime

namespace juggler::view {

namespace {

// The utime of an event that is a well-formed IIWA_STATUS, else -1.
std::int64_t status_utime_of(const lcm::LogEvent& e) {
  if (e.channel != "IIWA_STATUS") return -1;
  char why[128];
  if (!controller::check_status_bytes(e.data, static_cast<int>(e.datalen), why, sizeof why)) return -1;
  return controller::status_utime(e.data);
}

}  // namespace

LogPlayer::LogPlayer(const std::string& path, StateFeed& feed)
    : reader_(std::make_unique<lcmtypes::LogReader>(path)), feed_(feed) {
  while (const auto* e = reader_->next()) {
    const std::int64_t u = status_utime_of(*e);
    if (u < 0) continue;
    if (first_utime_ < 0) first_utime_ = u;
    last_utime_ = std::max(last_utime_, u);
  }
  reader_->rewind();
}

void LogPlayer::restart() {
  reader_->rewind();
  feed_.reset();
  pending_ = at_end_ = false;
  fed_until_ = -1;
}

void LogPlayer::advance_to(std::int64_t utime) {
  if (utime < fed_until_) restart();
  fed_until_ = utime;
  if (pending_) {
    if (pending_utime_ > utime) return;
    feed_.take(pending_channel_, pending_data_.data(), pending_data_.size());
    pending_ = false;
  }
  while (const auto* e = reader_->next()) {
    const std::int64_t u = status_utime_of(*e);
    if (u > utime) {
      pending_ = true;
      pending_utime_ = u;
      pending_channel_ = e->channel;
      const auto* bytes = static_cast<const std::uint8_t*>(e->data);
      pending_data_.assign(bytes, bytes + e->datalen);
      return;
    }
    feed_.take(e->channel, e->data, static_cast<std::size_t>(e->datalen));
  }
  at_end_ = true;
}

}  // namespace juggler::view

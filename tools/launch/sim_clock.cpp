#include "tools/launch/sim_clock.hpp"

#include <cmath>

#include "daemon/bus/checked_subscriptions.hpp"

namespace juggler::launch {

bool decode_status_checked(const void* data, uint32_t size, juggler::iiwa_status_t& m) {
  constexpr int kJoints = 7;
  if (size < 20) return false;
  const auto* p = static_cast<const uint8_t*>(data);  // the count after fingerprint and utime
  const auto n =
      static_cast<int32_t>(static_cast<uint32_t>(p[16]) << 24 | static_cast<uint32_t>(p[17]) << 16 |
                           static_cast<uint32_t>(p[18]) << 8 | p[19]);
  if (n != kJoints) return false;
  lcm::ReceiveBuffer rb{};
  rb.data = const_cast<void*>(data);
  rb.data_size = size;
  if (!bus::decode_checked(&rb, m).empty() || m.num_joints != kJoints) return false;
  for (int j = 0; j < kJoints; ++j)
    if (!std::isfinite(m.joint_position_measured[j]) || !std::isfinite(m.joint_velocity_estimated[j]))
      return false;
  return true;
}

SimClock::SimClock(const std::string& url) : lcm_(url) {
  if (!lcm_.good()) return;
  filter_ = std::make_unique<bus::ReceiveFilter>(lcm_, url);  // only statuses wake it
  filter_->allow("IIWA_STATUS");
  lcm_.subscribe("IIWA_STATUS", &SimClock::on_status, this);
  thread_ = std::thread([this] {
    while (!stop_) lcm_.handleTimeout(50);
  });
}

SimClock::~SimClock() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

double SimClock::seconds() const {
  const int64_t u = utime_;
  return u < 0 ? -1.0 : u * 1e-6;
}

void SimClock::on_status(const lcm::ReceiveBuffer* rb, const std::string&) {
  juggler::iiwa_status_t m;
  if (decode_status_checked(rb->data, rb->data_size, m) && clock_.advance(m.utime)) utime_ = clock_.now();
}

}  // namespace juggler::launch

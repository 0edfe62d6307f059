#include "tools/logtools/bus_recorder.hpp"

#include <poll.h>

#include <cstdio>
#include <stdexcept>

namespace juggler::tools {

BusRecorder::BusRecorder(const std::string& url, const std::string& channels, const std::string& path)
    : lcm_(url), log_(path, "w") {
  if (!lcm_.good()) throw std::runtime_error("LCM is not available at '" + url + "' (multicast route?)");
  if (!log_.good()) throw std::runtime_error("cannot write " + path);
  // LCM queues 30 messages a subscription by default and drops the rest: a recorder descheduled for 6 ms on a
  // lockstep lab bus (5000 messages a second) lost 5 BALL_TRUTH in a row. The queue is then bounded by LCM's
  // own receive buffers and the socket's.
  lcm_.subscribe(channels, &BusRecorder::on_message, this)->setQueueCapacity(kQueueCapacity);
}

int BusRecorder::handle(int timeout_ms) {
  const int before = static_cast<int>(events_);
  pollfd p{lcm_.getFileno(), POLLIN, 0};
  int wait = timeout_ms;
  // one message a handle(); what is already queued is written without sleeping in between
  while (poll(&p, 1, wait) > 0 && (p.revents & POLLIN)) {
    if (lcm_.handle() != 0) break;
    wait = 0;
  }
  if (write_failed_) throw std::runtime_error("cannot write the log (disk full?)");
  return static_cast<int>(events_) - before;
}

void BusRecorder::flush() { std::fflush(log_.getFilePtr()); }

void BusRecorder::on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) {
  lcm::LogEvent ev{};
  ev.eventnum = events_;
  ev.timestamp = rb->recv_utime;  // the arrival, as lcm-logger stamps it
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(rb->data_size);
  ev.data = rb->data;
  if (log_.writeEvent(&ev) != 0) {  // not thrown here: this runs inside LCM's C dispatch
    write_failed_ = true;
    return;
  }
  ++events_;
  bytes_ += rb->data_size;
  ++counts_[channel];
}

}  // namespace juggler::tools

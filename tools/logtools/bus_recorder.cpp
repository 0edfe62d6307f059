#include "tools/logtools/bus_recorder.hpp"

#include <poll.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace juggler::tools {

BusRecorder::BusRecorder(const std::string& url, const std::string& channels, const std::string& path)
    : lcm_(url), log_(path, "w") {
  if (!lcm_.good()) throw std::runtime_error("LCM is not available at '" + url + "' (multicast route?)");
  if (!log_.good()) throw std::runtime_error("cannot write " + path);
  if (channels == bus::kEveryChannel && bus::DatagramReceiver::supports(url)) {
    filter_ = std::make_unique<bus::ReceiveFilter>(lcm_, url);  // allows nothing: fragments only
    direct_ = std::make_unique<bus::DatagramReceiver>(url, std::vector<std::string>{bus::kEveryChannel});
  }
  // LCM queues 30 messages a subscription by default and drops the rest: a recorder descheduled for 6 ms on a
  // lockstep lab bus (5000 messages a second) lost 5 BALL_TRUTH in a row. The queue is then bounded by LCM's
  // own receive buffers and the socket's.
  lcm_.subscribe(channels, &BusRecorder::on_message, this)->setQueueCapacity(kQueueCapacity);
}

int BusRecorder::handle(int timeout_ms) {
  const int before = static_cast<int>(events_);
  pollfd p[2] = {{lcm_.getFileno(), POLLIN, 0}, {direct_ ? direct_->fd() : -1, POLLIN, 0}};
  int wait = timeout_ms;
  // what is already queued is written without sleeping in between
  while (poll(p, 2, wait) > 0 && ((p[0].revents | p[1].revents) & POLLIN)) {
    if (wait != 0 && batch_us_ > 0 && direct_)
      std::this_thread::sleep_for(std::chrono::microseconds(batch_us_));
    if (direct_) {
      lcm_recv_buf_t rb{};
      const char* channel = nullptr;
      while (direct_->read(rb, channel)) write(rb.data, rb.data_size, rb.recv_utime, channel);
    }
    if ((p[0].revents & POLLIN) && lcm_.handle() != 0) break;  // one LCM message a pass
    wait = 0;
  }
  if (write_failed_) throw std::runtime_error("cannot write the log (disk full?)");
  return static_cast<int>(events_) - before;
}

void BusRecorder::flush() { std::fflush(log_.getFilePtr()); }

std::string BusRecorder::describe() const {
  if (!direct_) return "through LCM";
  return direct_->describe() + ", batches of " + std::to_string(batch_us_) + " us; larger messages " +
         filter_->describe();
}

void BusRecorder::on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) {
  write(rb->data, rb->data_size, rb->recv_utime, channel);
}

void BusRecorder::write(const void* data, uint32_t size, int64_t utime, const std::string& channel) {
  if (write_failed_) return;
  lcm::LogEvent ev{};
  ev.eventnum = events_;
  ev.timestamp = utime;  // the arrival, as lcm-logger stamps it
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(size);
  ev.data = const_cast<void*>(data);
  if (log_.writeEvent(&ev) != 0) {  // not thrown here: this may run inside LCM's C dispatch
    write_failed_ = true;
    return;
  }
  ++events_;
  bytes_ += size;
  ++counts_[channel];
}

}  // namespace juggler::tools

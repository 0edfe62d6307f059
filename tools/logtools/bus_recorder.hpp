// Records one LCM bus into an lcm-logger format log file, on the thread that calls it: each message is
// written (stdio-buffered) as it is handled, and the file is flushed at an interval. Debian's lcm-logger
// hands every message from its handler thread to a writer thread as well; on this project's 2-core machines
// those two hand-overs per message made its two loggers the busiest processes of a lockstep run.
// Recording a whole udpm bus (".*"), the recorder reads the messages of one datagram itself from a socket of
// its own (daemon/bus/datagram_receiver.hpp) and lets them gather for a batch interval after the first one:
// one wake-up a batch instead of two a message. Messages of several datagrams (camera images) still come
// through LCM, whose socket's kernel filter then passes fragments only.
#pragma once

#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <string>

#include "daemon/bus/datagram_receiver.hpp"
#include "daemon/bus/receive_filter.hpp"

namespace juggler::tools {

class BusRecorder {
 public:
  //! Subscribes to the channels matching `channels` (an LCM regex) on `url` ("" = LCM's default) and opens
  //! `path` for writing (replacing it). Throws std::runtime_error naming what failed (no LCM, no file).
  BusRecorder(const std::string& url, const std::string& channels, const std::string& path);
  BusRecorder(const BusRecorder&) = delete;
  BusRecorder& operator=(const BusRecorder&) = delete;

  //! Once a message has arrived, wait this long for more before writing them (0: at once). Only where the
  //! recorder reads its own socket: LCM's receive thread wakes for each packet anyway.
  void set_batch_us(int us) { batch_us_ = us; }
  //! Handles what has arrived, waiting at most `timeout_ms` for the first message; returns the messages
  //! written. Throws std::runtime_error when the file cannot be written.
  int handle(int timeout_ms);
  //! Writes the buffered events to the file.
  void flush();

  int64_t events() const { return events_; }
  int64_t bytes() const { return bytes_; }
  const std::map<std::string, int64_t>& counts() const { return counts_; }
  //! How it reads the bus ("reads every channel itself on port P ..." or "through LCM").
  std::string describe() const;

 private:
  static constexpr int kQueueCapacity = 100000;  //!< messages LCM may queue for the recorder
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel);
  void write(const void* data, uint32_t size, int64_t utime, const std::string& channel);

  lcm::LCM lcm_;
  lcm::LogFile log_;
  std::unique_ptr<bus::DatagramReceiver> direct_;  // a whole udpm bus: its short messages
  std::unique_ptr<bus::ReceiveFilter> filter_;     // then LCM's socket passes fragments only
  int64_t events_ = 0, bytes_ = 0;
  bool write_failed_ = false;
  int batch_us_ = 0;
  std::map<std::string, int64_t> counts_;
};

}  // namespace juggler::tools

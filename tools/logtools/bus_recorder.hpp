// Records one LCM bus into an lcm-logger format log file, on the thread that calls it: each message is
// written (stdio-buffered) as it is handled, and the file is flushed at an interval. Debian's lcm-logger
// hands every message from its handler thread to a writer thread as well; on this project's 2-core machines
// those two hand-overs per message made its two loggers the busiest processes of a lockstep run.
#pragma once

#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <string>

namespace juggler::tools {

class BusRecorder {
 public:
  //! Subscribes to the channels matching `channels` (an LCM regex) on `url` ("" = LCM's default) and opens
  //! `path` for writing (replacing it). Throws std::runtime_error naming what failed (no LCM, no file).
  BusRecorder(const std::string& url, const std::string& channels, const std::string& path);
  BusRecorder(const BusRecorder&) = delete;
  BusRecorder& operator=(const BusRecorder&) = delete;

  //! Handles what has arrived, waiting at most `timeout_ms` for the first message; returns the messages
  //! written. Throws std::runtime_error when the file cannot be written.
  int handle(int timeout_ms);
  //! Writes the buffered events to the file.
  void flush();

  int64_t events() const { return events_; }
  int64_t bytes() const { return bytes_; }
  const std::map<std::string, int64_t>& counts() const { return counts_; }

 private:
  static constexpr int kQueueCapacity = 100000;  //!< messages LCM may queue for the recorder
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel);

  lcm::LCM lcm_;
  lcm::LogFile log_;
  int64_t events_ = 0, bytes_ = 0;
  bool write_failed_ = false;
  std::map<std::string, int64_t> counts_;
};

}  // namespace juggler::tools

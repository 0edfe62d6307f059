// A log played into a StateFeed on the robot clock (IIWA_STATUS utime), paced by the caller: the viewer's
// wall clock with pause, step and speed, or the renderer's frame times.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tools/lcmtypes/log_reader.hpp"
#include "tools/view/view_state.hpp"

namespace juggler::view {

//! Reads a log (and its lab log, lcmtypes::LogReader) into `feed`.
class LogPlayer {
 public:
  //! Opens the log; throws lcmtypes::LogError when it cannot be read.
  LogPlayer(const std::string& path, StateFeed& feed);

  //! Feeds every event in log order up to the first IIWA_STATUS later than `utime` [us], which waits for a
  //! later call. A time before the one fed last starts the log over (the feed is reset).
  void advance_to(std::int64_t utime);
  //! The first and last IIWA_STATUS utime of the log [us] (-1 when it has none).
  std::int64_t first_utime() const { return first_utime_; }
  std::int64_t last_utime() const { return last_utime_; }
  //! True once every event was fed.
  bool at_end() const { return at_end_; }
  //! Where the log is damaged ("" when intact, or not yet read to its end).
  std::string damage() const { return reader_->damage_description(); }

 private:
  void restart();
  std::unique_ptr<lcmtypes::LogReader> reader_;
  StateFeed& feed_;
  std::int64_t first_utime_ = -1, last_utime_ = -1, fed_until_ = -1, pending_utime_ = -1;
  bool pending_ = false, at_end_ = false;
  std::string pending_channel_;
  std::vector<std::uint8_t> pending_data_;
};

//! Robot seconds since a log's first status, advanced by the wall clock times a speed.
struct PlaybackClock {
  double t_s = 0;
  double speed = 1;
  bool paused = false;
  static constexpr double kMinSpeed = 1.0 / 64, kMaxSpeed = 64;

  void tick(double wall_dt_s) {
    if (!paused) t_s += wall_dt_s * speed;
  }
  //! Pauses and moves on by dt_s.
  void step(double dt_s) {
    paused = true;
    t_s += dt_s;
  }
  void faster() { speed = speed * 2 > kMaxSpeed ? kMaxSpeed : speed * 2; }
  void slower() { speed = speed / 2 < kMinSpeed ? kMinSpeed : speed / 2; }
};

}  // namespace juggler::view

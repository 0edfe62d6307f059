// Reads LCM log files (lcm-logger's format) with every length checked against what the file still holds, and
// keeps track of where a damaged log breaks. liblcm's own reader trusts the length fields; this one does not.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace juggler::lcmtypes {

//! A log that cannot be opened or holds no LCM event at all; what() names the file and the reason.
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A non-empty log in which no complete event survives (damaged beyond reading, or not an lcm-logger file).
class LogUnreadable : public LogError {
 public:
  using LogError::LogError;
};

//! Bytes the reader had to skip to find the next event's sync word.
struct LogGap {
  int64_t offset = 0;  //!< [bytes] where the unreadable bytes start
  int64_t bytes = 0;   //!< how many were skipped
};

//! Sequential reader of one LCM log file (lcm-logger's format) that records damage instead of hiding it.
class LogFileReader {
 public:
  //! Opens the log; throws LogError if it does not exist, is not a regular file or is empty.
  explicit LogFileReader(const std::string& path);

  //! Next event, or nullptr at the end (complete or broken). Valid until the next call.
  const lcm::LogEvent* next();
  //! Starts again from the first event (for --loop).
  void rewind();

  const std::string& path() const { return path_; }
  int64_t file_size() const { return file_size_; }  //!< [bytes]
  int64_t events_read() const { return events_; }   //!< complete events returned so far
  int64_t good_end() const { return good_end_; }    //!< [bytes] offset just after the last complete event
  const std::vector<LogGap>& gaps() const { return gaps_; }
  //! True once the end was reached with bytes after the last complete event (a truncated or damaged tail).
  bool truncated() const { return at_end_ && good_end_ < file_size_; }
  //! True once next() has returned nullptr.
  bool at_end() const { return at_end_; }
  //! True when the log is damaged (truncated tail or skipped bytes).
  bool damaged() const { return truncated() || !gaps_.empty(); }
  //! One-line description of the damage ("" when the log is intact or not yet read to its end).
  std::string damage_description() const;

 private:
  void open();
  int64_t find_sync(int64_t from);  // offset of the next sync word at or after `from`, -1 if none
  //! Reads the event at `offset` into event_; false when its header or lengths do not fit the file.
  bool read_event_at(int64_t offset);

  std::string path_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
  lcm::LogEvent event_{};
  std::string channel_;
  std::vector<uint8_t> data_;
  int64_t file_size_ = 0;
  int64_t events_ = 0;
  int64_t good_end_ = 0;
  int64_t last_utime_ = 0;
  bool at_end_ = false;
  std::vector<LogGap> gaps_;
};

//! The lab bus's log of a run, recorded beside the robot bus's: "<stem>.lab.lcmlog" for "<stem>.lcmlog".
std::string lab_log_path(const std::string& robot_log);

//! The camera port's log of a run, recorded beside the robot bus's: "<stem>.cameras.lcmlog".
std::string camera_log_path(const std::string& robot_log);

//! Which bus an event was recorded on.
enum class Bus { kRobot, kLab, kCameras };

//! A run's log: the robot bus's log and, when they exist beside it (lab_log_path, camera_log_path), the lab
//! bus's and the camera port's, read as one stream in receive-time order. Everything a LogFileReader reports
//! is summed over them.
class LogReader {
 public:
  //! Opens the log (and its lab log if present); throws LogError as LogFileReader does.
  explicit LogReader(const std::string& path);

  //! Next event of either log, the earlier timestamp first; nullptr at the end of both. Valid until the next
  //! call.
  const lcm::LogEvent* next();
  //! The bus of the event next() returned last.
  Bus bus() const { return last_ < 0 ? Bus::kRobot : buses_[static_cast<std::size_t>(last_)]; }
  //! Starts again from the first event (for --loop).
  void rewind();
  //! Whether a lab log was found beside the robot log.
  bool has_lab_log() const { return std::find(buses_.begin(), buses_.end(), Bus::kLab) != buses_.end(); }
  //! Whether a camera log was found beside the robot log.
  bool has_camera_log() const {
    return std::find(buses_.begin(), buses_.end(), Bus::kCameras) != buses_.end();
  }

  const std::string& path() const { return files_.front().path(); }
  int64_t file_size() const;    //!< [bytes] both logs
  int64_t events_read() const;  //!< complete events returned so far
  int64_t good_end() const;     //!< [bytes] read up to the last complete event, both logs
  bool truncated() const;
  bool at_end() const;
  bool damaged() const;
  std::string damage_description() const;

 private:
  std::vector<LogFileReader> files_;
  std::vector<Bus> buses_;                   //!< the bus of each of files_
  std::vector<const lcm::LogEvent*> heads_;  //!< each log's next event, nullptr at its end
  int last_ = -1;  //!< the log whose head was returned last (advanced on the next call)
  bool started_ = false;
};

}  // namespace juggler::lcmtypes

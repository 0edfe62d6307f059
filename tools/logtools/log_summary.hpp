// A summary of one LCM log: per-channel traffic, simulator events, controller timing, status period,
// errors reported on the bus, and where a damaged log breaks. Types are found by fingerprint.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "msgs/lcm_schema.hpp"

namespace juggler::tools {

//! Traffic of one channel in a log.
struct ChannelSummary {
  std::string type = "?";  //!< full type name, "?" for an unknown fingerprint
  int64_t fingerprint = 0;
  int64_t count = 0;
  int64_t bytes = 0;
  int64_t decode_errors = 0;
  int64_t first_us = 0;  //!< [us] log timestamp of the first message
  int64_t last_us = 0;   //!< [us] of the newest
  //! Mean rate between first and last message [Hz].
  double rate_hz() const;
};

//! Distribution of intervals [ms].
struct IntervalStats {
  int64_t n = 0;
  double mean_ms = 0, p50_ms = 0, p99_ms = 0, max_ms = 0;
  int64_t late = 0;  //!< intervals longer than 1.5 x the median (missed periods)
};

//! Interval statistics of `intervals_ms` (sorted copy inside).
IntervalStats interval_stats(std::vector<double> intervals_ms);

//! Everything juggler-report prints.
struct LogSummary {
  std::string path;
  int64_t file_size = 0;
  int64_t events = 0;
  double duration_s = 0;  //!< first to last log timestamp
  std::map<std::string, ChannelSummary> channels;
  std::map<std::string, int64_t> sim_events;            //!< count per event type name (CATCH, DROP, ...)
  nlohmann::json event_list = nlohmann::json::array();  //!< first events: {t_s, type, ball_id, detail}
  nlohmann::json controller;        //!< timing and counters from CONTROLLER_STATUS (null if none)
  IntervalStats status_utime;       //!< IIWA_STATUS utime deltas
  IntervalStats status_wall;        //!< IIWA_STATUS arrival (log timestamp) deltas
  std::vector<std::string> errors;  //!< problems reported on the bus or found in the log
  bool damaged = false;
  std::string damage;       //!< where the log breaks ("" when intact)
  nlohmann::json metadata;  //!< LOG.json from juggler-record (null if none)
};

//! Reads the whole log (up to where it breaks); throws lcmtypes::LogError when it is missing or unreadable.
LogSummary summarize_log(const std::string& path, const lcmtypes::TypeRegistry& reg);

//! The summary as one JSON object.
nlohmann::json to_json(const LogSummary& s);

//! Which messages dump_log writes.
struct DumpFilter {
  std::vector<std::string> channels;  //!< exact channel names; empty: every channel
  double from_s = 0;                  //!< [s] after the log's first event
  double to_s = INFINITY;             //!< [s] after the log's first event
  size_t max_array = 64;              //!< elements kept per array level (images are large)
};

//! Counts of a dump.
struct DumpCounts {
  int64_t written = 0;      //!< lines written
  int64_t undecodable = 0;  //!< selected messages of an unknown type or that failed to decode (a line each)
};

//! Writes the selected messages as JSON lines, in log order: {"t_s": seconds after the first event, "bus":
//! "robot"|"lab", "channel", "type", "msg": the decoded fields} ("error" instead of "msg" when a message does
//! not decode). Throws lcmtypes::LogError when the log is missing or unreadable.
DumpCounts dump_log(const std::string& path, const lcmtypes::TypeRegistry& reg, const DumpFilter& filter,
                    std::ostream& out);

//! The summary as human-readable text.
std::string to_text(const LogSummary& s);

//! Name of an integer constant of `type` with prefix (e.g. sim_event_t, "TYPE_", 1 -> "CATCH"); number if
//! none.
std::string constant_name(const lcmtypes::TypeRegistry& reg, const std::string& type,
                          const std::string& prefix, int64_t value);

}  // namespace juggler::tools

// The metadata file juggler-record writes beside a log (LOG.json): what was run, from which source, when.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "msgs/lcm_schema.hpp"

namespace juggler::tools {

//! Path of the metadata file of a log: "<log>.json".
std::string metadata_path(const std::string& log_path);

//! Git revision of the source tree: {"revision", "dirty", "describe"}; {"revision": "unknown"} without git.
nlohmann::json git_revision(const std::string& source_dir);

//! Current UTC time as ISO 8601 with milliseconds ("2026-12-12T11:52:03.123Z").
std::string utc_now_iso();

//! A file's path and text for the metadata; throws std::runtime_error naming the file if unreadable.
nlohmann::json file_entry(const std::string& path);

//! Metadata at the start of a recording: log, start time, host, git revision, lcm URL, scenario, configs.
nlohmann::json start_metadata(const std::string& log_path, const std::string& lcm_url,
                              const std::string& scenario, const std::vector<std::string>& configs);

//! Reads LOG.json if present; null json when absent or unreadable.
nlohmann::json read_metadata(const std::string& log_path);

//! The .lcm texts of `msgs_dir` (empty: those built into this program) as {file name: text}, stored in the
//! metadata so a log stays decodable.
nlohmann::json msgs_texts(const std::string& msgs_dir);

//! Types for reading a log: the definitions recorded in LOG.json when present, else `msgs_dir` (default:
//! the source tree's msgs/). `source` tells which was used.
lcmtypes::TypeRegistry registry_for_log(const std::string& log_path, const std::string& msgs_dir,
                                        std::string* source = nullptr);

}  // namespace juggler::tools

// Metadata of a recording: git revision (the git command, started from an argv), time, host, scenario and
// config texts.
#include "tools/logtools/metadata.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "daemon/common/subprocess.hpp"
#include "msgs/embedded_msgs.hpp"

namespace juggler::tools {
namespace {

//! Runs `argv` and returns its stdout without the trailing newline; ok=false on failure.
std::string run(const std::vector<std::string>& argv, bool& ok) {
  int status = 0;
  std::string out = proc::capture(argv, &status);
  ok = status == 0;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace

std::string metadata_path(const std::string& log_path) { return log_path + ".json"; }

nlohmann::json git_revision(const std::string& source_dir) {
  bool ok = false;
  const std::string rev = run({"git", "-C", source_dir, "rev-parse", "HEAD"}, ok);
  if (!ok || rev.empty()) return {{"revision", "unknown"}};
  bool ok2 = false;
  const std::string status =
      run({"git", "-C", source_dir, "status", "--porcelain", "--untracked-files=no"}, ok2);
  bool ok3 = false;
  const std::string describe = run({"git", "-C", source_dir, "describe", "--always", "--dirty"}, ok3);
  return {
      {"revision", rev}, {"dirty", ok2 && !status.empty()}, {"describe", ok3 ? describe : rev.substr(0, 7)}};
}

std::string utc_now_iso() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

nlohmann::json file_entry(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return {{"path", std::filesystem::absolute(path).string()}, {"text", ss.str()}};
}

nlohmann::json start_metadata(const std::string& log_path, const std::string& lcm_url,
                              const std::string& scenario, const std::vector<std::string>& configs) {
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  nlohmann::json cfg = nlohmann::json::array();
  for (const auto& c : configs) cfg.push_back(file_entry(c));
  return {{"log", std::filesystem::absolute(log_path).string()},
          {"format", "lcm-logger"},
          {"start_time_utc", utc_now_iso()},
          {"host", host},
          {"source_dir", JUGGLER_SOURCE_DIR},
          {"git", git_revision(JUGGLER_SOURCE_DIR)},
          {"lcm_url", lcm_url.empty()
                          ? (std::getenv("LCM_DEFAULT_URL") ? std::getenv("LCM_DEFAULT_URL") : "default")
                          : lcm_url},
          {"scenario", scenario.empty() ? nlohmann::json() : file_entry(scenario)},
          {"configs", cfg},
          {"msgs", msgs_texts("")}};
}

nlohmann::json read_metadata(const std::string& log_path) {
  std::ifstream in(metadata_path(log_path));
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nullptr;
  }
}

nlohmann::json msgs_texts(const std::string& msgs_dir) {
  namespace fs = std::filesystem;
  nlohmann::json out = nlohmann::json::object();
  if (msgs_dir.empty()) {  // the types this binary was built with
    for (const auto& [name, text] : msgs::embedded_lcm_files()) out[name] = text;
    return out;
  }
  if (!fs::is_directory(msgs_dir)) return out;
  for (const auto& e : fs::directory_iterator(msgs_dir))
    if (e.path().extension() == ".lcm")
      out[e.path().filename().string()] = file_entry(e.path().string())["text"];
  return out;
}

lcmtypes::TypeRegistry registry_for_log(const std::string& log_path, const std::string& msgs_dir,
                                        std::string* source) {
  const nlohmann::json meta = read_metadata(log_path);
  if (msgs_dir.empty() && meta.is_object() && meta.contains("msgs") && meta["msgs"].is_object() &&
      !meta["msgs"].empty()) {
    lcmtypes::TypeRegistry reg;
    for (const auto& [file, text] : meta["msgs"].items())
      for (const auto& def :
           lcmtypes::parse_lcm(text.get<std::string>(), metadata_path(log_path) + ":" + file))
        reg.add(def);
    reg.validate();
    if (source) *source = metadata_path(log_path);
    return reg;
  }
  if (source)
    *source = msgs_dir.empty() ? std::string("the message types built into this program") : msgs_dir;
  return lcmtypes::load_project_types(msgs_dir);
}

}  // namespace juggler::tools

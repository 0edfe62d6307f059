// juggler-record: records the bus with juggler-logger and writes LOG.json beside the log (scenario,
// configs, git revision, start/end time, what was recorded). The log is a plain lcm-logger file; a lab
// bus and a camera port, when given, go into logs beside it (LOG.lab.lcmlog, LOG.cameras.lcmlog), which
// every log tool reads with it.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include "daemon/common/config.hpp"
#include "daemon/common/subprocess.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/logtools/metadata.hpp"

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::string default_log_name() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "juggler-%Y%m%d-%H%M%S.lcmlog", &tm);
  return buf;
}

std::vector<std::string> source_configs() {
  std::vector<std::string> out;
  const fs::path dir = juggler::config_dir();
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-record: record the LCM bus with juggler-logger; writes LOG and LOG.json (metadata)"};
  std::string out = default_log_name(), url, lab_url, camera_url, scenario, channels = ".*";
  std::vector<std::string> configs;
  double seconds = 0;
  bool quiet = false;
  app.add_option("--out,-o", out, "log file to write (default: juggler-<UTC time>.lcmlog)");
  app.add_option("--seconds", seconds, "stop after this long [s] (default: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--scenario", scenario, "scenario file to store in the metadata")->check(CLI::ExistingFile);
  app.add_option("--config", configs, "config files to store (default: every configs/**/*.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--channels", channels, "channels to record (an LCM regex)");
  app.add_option("--lcm-url", url, "LCM URL of the robot bus (default: $LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--lab-lcm-url", lab_url,
                 "also record this lab bus, into LOG's lab log (LOG.lab.lcmlog for LOG.lcmlog; default: "
                 "$JUGGLER_LAB_LCM_URL, else none)");
  app.add_option("--camera-lcm-url", camera_url,
                 "also record the cameras' port, into LOG's camera log (LOG.cameras.lcmlog; default: "
                 "$JUGGLER_CAMERA_LCM_URL, else none)");
  app.add_flag("--quiet,-q", quiet, "no progress line");
  CLI11_PARSE(app, argc, argv);

  if (configs.empty()) configs = source_configs();
  for (auto [u, var] :
       {std::pair{&lab_url, "JUGGLER_LAB_LCM_URL"}, std::pair{&camera_url, "JUGGLER_CAMERA_LCM_URL"}})
    if (u->empty()) {
      const char* env = std::getenv(var);
      if (env && *env) *u = env;
    }
  const fs::path out_path(out);
  if (out_path.has_parent_path() && !fs::is_directory(out_path.parent_path())) {
    std::cerr << "juggler-record: directory " << out_path.parent_path() << " does not exist\n";
    return 1;
  }
  nlohmann::json meta;
  try {
    meta = juggler::tools::start_metadata(out, url, scenario, configs);
  } catch (const std::exception& e) {
    std::cerr << "juggler-record: " << e.what() << "\n";
    return 1;
  }
  // One juggler-logger a bus: the robot bus into LOG, the lab bus and the cameras (each when it has a URL of
  // its own) beside it.
  const std::string logger = juggler::proc::self_dir() + "/juggler-logger";
  std::vector<std::vector<std::string>> loggers;
  loggers.push_back({logger, "-q", "-c", channels});
  if (!url.empty()) loggers.back().push_back("--lcm-url=" + url);
  loggers.back().push_back(out);
  const char* robot_env = std::getenv("LCM_DEFAULT_URL");
  const std::string robot_url = !url.empty() ? url : robot_env ? robot_env : "";
  if (!lab_url.empty() && lab_url != robot_url)
    loggers.push_back(
        {logger, "-q", "-c", channels, "--lcm-url=" + lab_url, juggler::lcmtypes::lab_log_path(out)});
  const bool own_cameras = !camera_url.empty() && camera_url != robot_url && camera_url != lab_url;
  if (own_cameras)
    loggers.push_back(
        {logger, "-q", "-c", channels, "--lcm-url=" + camera_url, juggler::lcmtypes::camera_log_path(out)});
  std::string cmdline;
  for (const auto& args : loggers) {
    if (!cmdline.empty()) cmdline += " & ";
    for (std::size_t i = 0; i < args.size(); ++i) cmdline += (i ? " " : "") + args[i];
  }
  meta["command"] = cmdline;
  if (!lab_url.empty() && lab_url != robot_url) meta["lab_lcm_url"] = lab_url;
  if (own_cameras) meta["camera_lcm_url"] = camera_url;
  write_json(juggler::tools::metadata_path(out), meta);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::vector<pid_t> pids;
  for (auto& args : loggers) {
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("juggler-record: fork");
      for (const pid_t p : pids) kill(p, SIGINT);
      return 1;
    }
    if (pid == 0) {
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
      std::vector<char*> cargs = juggler::proc::c_argv(args);
      execv(cargs[0], cargs.data());
      std::perror(("juggler-record: cannot run " + logger).c_str());
      _exit(127);
    }
    pids.push_back(pid);
  }
  if (!quiet) std::cerr << "juggler-record: " << cmdline << "\n";
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  bool exited = false;
  double elapsed = 0;
  while (true) {
    for (const pid_t pid : pids)
      if (waitpid(pid, &status, WNOHANG) == pid) exited = true;
    if (exited) break;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (g_stop || (seconds > 0 && elapsed >= seconds)) break;
    if (!quiet && isatty(STDERR_FILENO)) {
      std::error_code ec;
      const auto size = fs::file_size(out, ec);
      std::fprintf(stderr, "\rrecording %s: %.1f s, %.2f MB   ", out.c_str(), elapsed, ec ? 0.0 : size / 1e6);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (exited) {  // a logger that stops on its own failed (no LCM, bad arguments): stop the other one too
    for (const pid_t pid : pids) {
      kill(pid, SIGINT);
      waitpid(pid, nullptr, 0);
    }
    std::cerr << "\njuggler-record: juggler-logger exited early (status "
              << (WIFEXITED(status) ? WEXITSTATUS(status) : -1)
              << "); no LCM (multicast route?) or bad arguments\n";
    return 1;
  }
  for (const pid_t pid : pids) {
    kill(pid, SIGINT);
    int st = 0;
    for (int i = 0; i < 100 && waitpid(pid, &st, WNOHANG) != pid; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (waitpid(pid, &st, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
    }
  }
  if (!quiet && isatty(STDERR_FILENO)) std::cerr << "\n";

  meta["end_time_utc"] = juggler::tools::utc_now_iso();
  meta["duration_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::map<std::string, int64_t> counts;
  int64_t events = 0;
  std::error_code ec;
  meta["bytes"] = fs::exists(out, ec) ? static_cast<int64_t>(fs::file_size(out, ec)) : 0;
  if (fs::exists(out, ec) && fs::file_size(out, ec) > 0) {
    try {
      juggler::lcmtypes::LogReader reader(out);
      while (const auto* ev = reader.next()) {
        ++counts[ev->channel];
        ++events;
      }
    } catch (const std::exception& e) {
      meta["read_error"] = e.what();
    }
  }
  meta["events"] = events;
  meta["channels"] = counts;
  write_json(juggler::tools::metadata_path(out), meta);
  if (!quiet)
    std::cerr << "juggler-record: wrote " << out << " (" << events << " events on " << counts.size()
              << " channels) and " << juggler::tools::metadata_path(out) << "\n";
  return 0;
}

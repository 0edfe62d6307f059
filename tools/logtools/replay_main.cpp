// juggler-replay: republishes an LCM log (read with LogReader, with its lab and camera logs if there are any:
// their events go to --lab-lcm-url and --camera-lcm-url) at a speed factor, with a channel filter and
// looping. A damaged log is replayed up to where it breaks, and the break is reported.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <thread>

#include "tools/lcmtypes/log_reader.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-replay: republish an LCM log at a speed factor.\n"
      "Exit status: 0 complete, 3 the log is damaged (replayed up to the break), 1 error."};
  std::string log_path, url, lab_url, camera_url, channels = ".*";
  double speed = 1.0;
  bool loop = false, quiet = false;
  app.add_option("LOG", log_path, "lcm-logger file")->required();
  app.add_option("--speed", speed, "speed factor (2 = twice as fast; 0 = as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--channels", channels, "replay only channels matching this regex (whole name)");
  app.add_flag("--loop", loop, "start again at the end, until Ctrl-C");
  app.add_option("--lcm-url", url, "LCM URL of the robot bus (default: $LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--lab-lcm-url", lab_url,
                 "LCM URL for what was recorded on the lab bus (LOG's lab log; default: the robot bus)");
  app.add_option(
      "--camera-lcm-url", camera_url,
      "LCM URL for what was recorded on the camera port (LOG's camera log; default: the robot bus)");
  app.add_flag("--quiet,-q", quiet, "no progress line");
  CLI11_PARSE(app, argc, argv);

  std::regex filter;
  try {
    filter = std::regex(channels);
  } catch (const std::regex_error& e) {
    std::cerr << "juggler-replay: bad --channels regex '" << channels << "': " << e.what() << "\n";
    return 1;
  }
  lcm::LCM lcm(url);
  lcm::LCM lab(lab_url.empty() ? url : lab_url);
  lcm::LCM cameras(camera_url.empty() ? url : camera_url);
  if (!lcm.good() || !lab.good() || !cameras.good()) {
    std::cerr << "juggler-replay: cannot open LCM (no multicast route? ip route add 224.0.0.0/4 dev lo)\n";
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    juggler::lcmtypes::LogReader reader(log_path);
    int64_t published = 0;
    int pass = 0;
    do {
      if (pass++ > 0) reader.rewind();
      int64_t first_ts = -1;
      auto wall_start = std::chrono::steady_clock::now();
      auto last_progress = wall_start;
      while (!g_stop) {
        const lcm::LogEvent* ev = reader.next();
        if (!ev) break;
        if (first_ts < 0) first_ts = ev->timestamp;
        if (!std::regex_match(ev->channel, filter)) continue;
        if (speed > 0) {
          const auto due = wall_start + std::chrono::microseconds(static_cast<int64_t>(
                                            static_cast<double>(ev->timestamp - first_ts) / speed));
          std::this_thread::sleep_until(due);
        }
        (reader.bus() == juggler::lcmtypes::Bus::kLab       ? lab
         : reader.bus() == juggler::lcmtypes::Bus::kCameras ? cameras
                                                            : lcm)
            .publish(ev->channel, ev->data, static_cast<unsigned>(ev->datalen));
        ++published;
        const auto now = std::chrono::steady_clock::now();
        if (!quiet && isatty(STDERR_FILENO) && now - last_progress > std::chrono::milliseconds(500)) {
          last_progress = now;
          std::fprintf(
              stderr, "\rreplay %s: %5.1f%%  t = %.1f s  %lld messages   ", log_path.c_str(),
              100.0 * static_cast<double>(reader.good_end()) / static_cast<double>(reader.file_size()),
              1e-6 * static_cast<double>(ev->timestamp - first_ts), static_cast<long long>(published));
        }
      }
      if (!quiet && isatty(STDERR_FILENO)) std::cerr << "\n";
    } while (loop && !g_stop);
    if (!quiet)
      std::cerr << "juggler-replay: published " << published << " messages from " << log_path << "\n";
    if (reader.damaged()) {
      std::cerr << "juggler-replay: WARNING: damaged log: " << reader.damage_description() << "\n";
      return 3;
    }
  } catch (const juggler::lcmtypes::LogUnreadable& e) {
    std::cerr << "juggler-replay: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "juggler-replay: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

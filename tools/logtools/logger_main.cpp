// juggler-logger: records one LCM bus into LOG (lcm-logger's file format, read by Debian's lcm-logplayer and
// every log tool here) until SIGINT or SIGTERM. What juggler-run and juggler-record record with
// (tools/logtools/bus_recorder.hpp says why not lcm-logger).
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>

#include "daemon/common/lcm_url.hpp"
#include "tools/logtools/bus_recorder.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-logger: record an LCM bus into LOG (lcm-logger's format) until SIGINT / SIGTERM"};
  std::string url, channels = ".*", path;
  int flush_ms = 100, batch_us = 1000;
  bool quiet = false;
  app.add_option("LOG", path, "log file to write (replaced)")->required();
  app.add_option("--lcm-url,-l", url, "LCM URL (default: $LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--channel,-c", channels, "channels to record (an LCM regex)");
  app.add_option("--flush-interval", flush_ms, "[ms] write the buffered events to the file this often")
      ->check(CLI::Range(1, 60000));
  app.add_option("--batch-us", batch_us,
                 "[us] recording a whole udpm bus: after a message arrives, let more gather this long before "
                 "writing them (0: at once)")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--quiet,-q", quiet, "no closing line");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    // A big kernel receive buffer (udpm), as perception's: a burst of images must not overflow it.
    juggler::tools::BusRecorder rec(juggler::lcm_url::with_receive_buffer(url, 4 << 20), channels, path);
    rec.set_batch_us(batch_us);
    if (!quiet) std::fprintf(stderr, "juggler-logger: %s\n", rec.describe().c_str());
    auto flushed = std::chrono::steady_clock::now();
    const auto interval = std::chrono::milliseconds(flush_ms);
    while (!g_stop) {
      rec.handle(20);
      if (std::chrono::steady_clock::now() - flushed >= interval) {
        rec.flush();
        flushed = std::chrono::steady_clock::now();
      }
    }
    rec.handle(0);  // what is already queued
    rec.flush();
    if (!quiet)
      std::fprintf(stderr, "juggler-logger: %lld events (%.2f MB) on %zu channels into %s\n",
                   static_cast<long long>(rec.events()), rec.bytes() / 1e6, rec.counts().size(),
                   path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-logger: %s\n", e.what());
    return 1;
  }
  return 0;
}

// juggler-inject: publishes malformed messages at a high rate on every project channel (fault injection;
// docs/sim.md "Faults"). Every receiver must refuse them, count them and keep running.
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <sstream>
#include <thread>

#include "tools/inject/garbage.hpp"
#include "tools/launch/bus_guard.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-inject: malformed messages on every project channel (random bytes, wrong fingerprints, "
      "truncated messages, NaN/Inf, out-of-range values, wrong array sizes)"};
  double seconds = 5, rate_hz = 2000;
  std::string channels, lcm_url, lab_url;
  std::uint64_t seed = 1;
  app.add_option("--seconds", seconds, "how long to inject [s]")->check(CLI::Range(0.0, 1e6));
  app.add_option("--rate", rate_hz, "messages per second, over all channels")->check(CLI::Range(1.0, 1e6));
  app.add_option("--channels", channels, "comma-separated channels (default: every project channel)");
  app.add_option("--seed", seed, "random seed (same seed, same messages)");
  app.add_option("--lcm-url", lcm_url, "LCM URL of the robot bus (default: LCM's)");
  app.add_option("--lab-lcm-url", lab_url,
                 "LCM URL of the lab bus, where the simulation's own channels go (default: the robot bus)");
  CLI11_PARSE(app, argc, argv);

  const auto list = channels.empty() ? juggler::inject::project_channels() : split(channels);
  if (list.empty()) {
    std::fprintf(stderr, "juggler-inject: --channels names no channel\n");
    return 2;
  }
  lcm::LCM lcm(lcm_url);
  lcm::LCM lab(lab_url.empty() ? lcm_url : lab_url);
  if (!lcm.good() || !lab.good()) {
    std::fprintf(stderr, "juggler-inject: LCM is not available at '%s' / '%s'\n", lcm_url.c_str(),
                 lab_url.c_str());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  juggler::inject::GarbageMaker maker(seed);
  std::mt19937_64 pick(seed ^ 0x1A5EC7ull);
  std::map<std::string, long> per_channel;
  long per_flaw[juggler::inject::kNumFlaws] = {0};
  long sent = 0, failed = 0;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto end =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  std::fprintf(stderr, "juggler-inject: %zu channels, %.0f msg/s for %.1f s, seed %llu\n", list.size(),
               rate_hz, seconds, static_cast<unsigned long long>(seed));
  while (!g_stop) {
    const auto now = Clock::now();
    if (now >= end) break;
    // Catch up in bursts when the scheduler was late, so the mean rate holds.
    const long due = static_cast<long>(std::chrono::duration<double>(now - start) / period) + 1;
    for (; sent + failed < due && !g_stop;) {
      const std::string& ch = list[pick() % list.size()];
      const auto flaw = maker.any_flaw();
      const auto bytes = maker.make(ch, flaw);
      auto& bus = juggler::launch::is_lab_channel(ch) ? lab : lcm;
      if (bus.publish(ch, bytes.data(), static_cast<unsigned>(bytes.size())) == 0) {
        ++sent;
        ++per_channel[ch];
        ++per_flaw[static_cast<int>(flaw)];
      } else {
        ++failed;
      }
    }
    std::this_thread::sleep_until(start +
                                  std::chrono::duration_cast<Clock::duration>(period * (sent + failed)));
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("juggler-inject: sent %ld malformed messages in %.2f s (%.0f msg/s), %ld publish failures\n",
              sent, wall, wall > 0 ? sent / wall : 0.0, failed);
  for (int f = 0; f < juggler::inject::kNumFlaws; ++f)
    std::printf("  %-20s %ld\n", juggler::inject::to_string(static_cast<juggler::inject::Flaw>(f)),
                per_flaw[f]);
  for (const auto& [ch, n] : per_channel) std::printf("  %-20s %ld\n", ch.c_str(), n);
  return 0;
}

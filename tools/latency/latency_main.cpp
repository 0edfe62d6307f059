// juggler-latency: over real udpm LCM against juggler-sim (real time) at the FRI period, the controller's
// loop period histogram, status-to-command latency and missed cycles, with cyclictest beside them; then, in
// the same run and at the same period and priority, the bus's own two-process ping-pong and cyclictest
// alone; and the ratios.
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <juggler/controller_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/common/lcm_url.hpp"
#include "daemon/common/realtime.hpp"
#include "daemon/common/stats.hpp"
#include "daemon/common/subprocess.hpp"
#include "daemon/controller/controller_node.hpp"
#include "tools/latency/latency_figure.hpp"

namespace {

using juggler::controller::monotonic_us;

using juggler::proc::self_dir;

// Starts a process (SCHED_FIFO `priority` when > 0 and permitted), output to `log`.
int spawn(const std::vector<std::string>& args, const std::string& log, int priority = 0) {
  juggler::proc::StartOptions o;
  o.out.path = log;
  o.err_to_out = true;
  o.fifo_priority = priority;
  return juggler::proc::start(args, o);
}

//! p50 / p99 / p99.9 / max of a sample set [us].
struct Pct {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
  long n = 0;
  std::vector<double> sorted;  // the samples, for the figure
};
Pct percentiles(std::vector<double> v) {
  Pct p;
  p.n = static_cast<long>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.sorted = v;
  auto at = [&](double q) { return v[juggler::stats::percentile_rank(v.size(), q)]; };
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = v.back();
  return p;
}
nlohmann::json to_json(const Pct& p) {
  return {{"p50_us", p.p50}, {"p99_us", p.p99}, {"p99_9_us", p.p999}, {"max_us", p.max}, {"samples", p.n}};
}

// --- part 1: controller against the simulator --------------------------------------------------------
struct Observer {
  // utime -> the packet's arrival at this observer's socket [us, CLOCK_REALTIME]: LCM's recv_utime, the
  // kernel's receive timestamp (SO_TIMESTAMP), so that the observer's own wake-up is not in what it measures
  std::map<std::int64_t, std::int64_t> status_at, command_at;
  std::vector<double> dispatch_delay_us;  // arrival to this observer's handler: its own wake-up
  juggler::controller_status_t last{};
  std::int64_t missed_max = 0;
  double ctrl_period_p99_max = 0, ctrl_compute_p99_max = 0;
  bool measuring = false;
  static std::int64_t utime_of(const lcm::ReceiveBuffer* rb) {
    std::int64_t u = 0;
    for (int b = 0; b < 8; ++b) u = (u << 8) | static_cast<const std::uint8_t*>(rb->data)[8 + b];
    return u;
  }
  void stamp(const lcm::ReceiveBuffer* rb, std::map<std::int64_t, std::int64_t>& at) {
    if (!measuring || rb->data_size < 16) return;
    at[utime_of(rb)] = rb->recv_utime;
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    const std::int64_t now_us = now.tv_sec * 1000000LL + now.tv_nsec / 1000;  // whole microseconds
    dispatch_delay_us.push_back(static_cast<double>(now_us - rb->recv_utime));
  }
  void on_status(const lcm::ReceiveBuffer* rb, const std::string&) { stamp(rb, status_at); }
  void on_command(const lcm::ReceiveBuffer* rb, const std::string&) { stamp(rb, command_at); }
  void on_ctrl(const lcm::ReceiveBuffer*, const std::string&, const juggler::controller_status_t* m) {
    last = *m;
    if (!measuring) return;
    ctrl_period_p99_max = std::max(ctrl_period_p99_max, m->period_us_p99);
    ctrl_compute_p99_max = std::max(ctrl_compute_p99_max, m->compute_us_p99);
  }
};

void pump(lcm::LCM& lcm, double seconds) {
  const std::int64_t end = monotonic_us() + static_cast<std::int64_t>(seconds * 1e6);
  while (monotonic_us() < end) lcm.handleTimeout(10);
}

// --- part 2: the bus's own ping-pong -------------------------------------------------------------------
int echo_main(const std::string& url, int priority) {
  juggler::RealtimeRequest r;
  r.priority = priority;
  r.cpu = -1;
  juggler::apply_realtime(r);
  lcm::LCM lcm(url);
  struct E {
    lcm::LCM* l;
    void on(const lcm::ReceiveBuffer* rb, const std::string&) {
      l->publish("LATENCY_PONG", rb->data, rb->data_size);
    }
  } e{&lcm};
  lcm.subscribe("LATENCY_PING", &E::on, &e);
  while (true) lcm.handle();
}

// The echo may run under a prefix (`ip netns exec NS`): the round trip then crosses that link.
Pct ping_pong(const std::string& url, double seconds, int period_us, int priority, long* lost,
              const std::vector<std::string>& echo_prefix = {}) {
  std::vector<std::string> argv = echo_prefix;
  for (const auto& a : {self_dir() + "/juggler-latency", std::string("--echo"), std::string("--lcm-url"), url,
                        std::string("--priority"), std::to_string(priority)})
    argv.push_back(a);
  const pid_t child = spawn(argv, "/dev/null");
  lcm::LCM lcm(url);
  struct P {
    std::int64_t sent = 0, seq = 0;
    std::vector<double> rtt;
    bool got = false;
    void on(const lcm::ReceiveBuffer* rb, const std::string&) {
      std::int64_t s;
      std::memcpy(&s, rb->data, 8);
      if (s == seq) {
        rtt.push_back(static_cast<double>(monotonic_us() - sent));
        got = true;
      }
    }
  } p;
  lcm.subscribe("LATENCY_PONG", &P::on, &p);
  usleep(300000);  // the echo process subscribes
  const long n = static_cast<long>(seconds * 1e6 / period_us);
  *lost = 0;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long i = 0; i < n + 200; ++i) {
    p.seq = i;
    p.got = false;
    p.sent = monotonic_us();
    lcm.publish("LATENCY_PING", &i, sizeof i);
    const std::int64_t deadline = p.sent + 20000;
    while (!p.got && monotonic_us() < deadline) lcm.handleTimeout(20);
    if (!p.got && i >= 200) ++*lost;
    if (i == 199) p.rtt.clear();  // warm-up
    next.tv_nsec += period_us * 1000L;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  juggler::proc::stop(child, 0.0);
  return percentiles(p.rtt);
}

// --- cyclictest: beside the controller and the simulator, and alone -------------------------------------
//! One cyclictest run: its wake-up latencies, and the interval jitter they make (|latency k - latency k-1|:
//! what a thread woken by a timer adds to its own period, the floor of what any woken loop adds).
struct Cyclictest {
  Pct latency, interval_jitter;
};

// A single thread, unpinned, memory locked, every sample printed (-v); it holds a 0 us CPU latency request.
Cyclictest cyclictest(double seconds, int period_us, int priority, std::string* note) {
  const long loops = static_cast<long>(seconds * 1e6 / period_us);
  int rc = 0;
  const std::string text =
      juggler::proc::capture({"cyclictest", "-m", "-p", std::to_string(priority), "-i",
                              std::to_string(period_us), "-l", std::to_string(loops), "-v"},
                             &rc, false);
  Cyclictest c;
  if (rc == 127 && text.empty()) {
    *note = "cyclictest could not start";
    return c;
  }
  std::vector<double> latency, interval_jitter;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    long thread = 0, cycle = 0, us = 0;  // "thread: cycle: latency [us]"
    if (std::sscanf(line.c_str(), " %ld: %ld: %ld", &thread, &cycle, &us) != 3) continue;
    if (!latency.empty()) interval_jitter.push_back(std::abs(static_cast<double>(us) - latency.back()));
    latency.push_back(static_cast<double>(us));
  }
  if (latency.empty()) {
    *note = "cyclictest gave no samples (exit " + std::to_string(rc) + ")";
    return c;
  }
  c.latency = percentiles(std::move(latency));
  c.interval_jitter = percentiles(std::move(interval_jitter));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-latency: controller loop timing against juggler-sim, with the bus's ping-pong and cyclictest"};
  double seconds = 10;
  int period_us = 1000, priority = 80;
  bool json = false, echo = false, bus_only = false;
  std::string url, echo_prefix;
  app.add_option("--seconds", seconds, "measurement time of each part [s]");
  app.add_option("--period-us", period_us, "FRI period [us]: 1000, 2000 or 5000");
  app.add_option("--priority", priority,
                 "SCHED_FIFO priority of the controller, the ping-pong and cyclictest");
  app.add_option("--lcm-url", url, "LCM URL (default: a private udpm port)");
  app.add_flag("--json", json, "one JSON object on stdout");
  std::string png = "juggler-latency.png";
  app.add_option("--png", png, "the figure of the run's distributions ('' for none)");
  app.add_flag("--echo", echo, "(internal) the ping-pong echo process");
  app.add_flag("--bus-only", bus_only, "only the bus's ping-pong round trip");
  app.add_option(
      "--echo-prefix", echo_prefix,
      "run the echo under this command, words split at spaces (e.g. 'ip netns exec NS': across a link)");
  CLI11_PARSE(app, argc, argv);
  if (url.empty()) url = juggler::lcm_url::on_port(7950 + getpid() % 40);
  if (echo) return echo_main(url, priority);
  if (bus_only) {
    std::vector<std::string> prefix;
    std::istringstream words(echo_prefix);
    for (std::string w; words >> w;) prefix.push_back(w);
    long lost = 0;
    const Pct rtt = ping_pong(url, seconds, period_us, priority, &lost, prefix);
    if (json) {
      std::printf(
          "{\"bus_rtt_us\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f}, \"lost\": %ld, \"echo_prefix\": "
          "\"%s\"}\n",
          rtt.p50, rtt.p99, rtt.max, lost, echo_prefix.c_str());
    } else {
      std::printf("bus round trip%s%s: p50 %.1f us, p99 %.1f us, max %.1f us; %ld lost of %ld\n",
                  echo_prefix.empty() ? "" : " via ", echo_prefix.c_str(), rtt.p50, rtt.p99, rtt.max, lost,
                  static_cast<long>(seconds * 1e6 / period_us));
    }
    return 0;
  }

  juggler::RealtimeRequest rq;
  // The observer is the instrument: above the controller and the simulator's physics, below the robot clock
  // (90), so that its receipt times are not queued behind what it measures.
  rq.priority = std::min(89, priority + 5);
  rq.cpu = -1;
  const auto rt = juggler::apply_realtime(rq);
  const std::string bin = self_dir();
  const std::string logdir = "/tmp";
  const pid_t sim =
      spawn({bin + "/juggler-sim", "--realtime", "--period-us", std::to_string(period_us), "--lcm-url", url,
             "--balls", "0"},
            logdir + "/juggler-latency-sim.log", std::max(1, priority - 1));  // the robot side: real time too
  const pid_t ctrl = spawn({bin + "/juggler-controller", "--lcm-url", url, "--rt", "ignore"},
                           logdir + "/juggler-latency-controller.log");
  Observer obs;
  lcm::LCM lcm(url);
  lcm.subscribe("IIWA_STATUS", &Observer::on_status, &obs);
  lcm.subscribe("IIWA_COMMAND", &Observer::on_command, &obs);
  lcm.subscribe("CONTROLLER_STATUS", &Observer::on_ctrl, &obs);
  if (!json)
    std::fprintf(stderr, "juggler-latency: observer %s; warming up 1.5 s, then %.1f s against juggler-sim\n",
                 rt.line.c_str(), seconds);
  pump(lcm, 1.5);
  const auto missed0 = obs.last.missed_cycles;
  // cyclictest in the same seconds as the measurement: the same machine, load and host noise as the clock
  // and the controller it is compared with (it starts in a few ms and ends as many after).
  std::string ct_note;
  Cyclictest beside_run;
  std::thread beside([&] { beside_run = cyclictest(seconds, period_us, priority, &ct_note); });
  obs.measuring = true;
  pump(lcm, seconds);
  obs.measuring = false;
  beside.join();
  const Pct& ct = beside_run.latency;
  pump(lcm, 0.1);
  const auto ctrl_status = obs.last;
  juggler::proc::stop(ctrl);
  juggler::proc::stop(sim);

  // Period: consecutive commands (by utime); latency: status receipt to command receipt, same utime.
  std::vector<double> period, jitter, latency;
  long unanswered = 0;
  std::int64_t prev_u = -1, prev_t = 0;
  for (const auto& [u, t] : obs.command_at) {
    if (prev_u >= 0 && u - prev_u == period_us) {
      period.push_back(static_cast<double>(t - prev_t));
      jitter.push_back(std::abs(static_cast<double>(t - prev_t) - period_us));
    }
    prev_u = u;
    prev_t = t;
  }
  std::vector<double> status_jitter;  // the simulator's own pacing, as seen here
  prev_u = -1;
  for (const auto& [u, t] : obs.status_at) {
    if (prev_u >= 0 && u - prev_u == period_us)
      status_jitter.push_back(std::abs(static_cast<double>(t - prev_t) - period_us));
    prev_u = u;
    prev_t = t;
  }
  // What the controller adds to the statuses' own jitter: each command interval against the interval of the
  // two statuses it answered (0 for a controller that answers every status equally fast, whatever their
  // pacing).
  std::vector<double> added_jitter;
  prev_u = -1;
  std::int64_t prev_lat = 0;
  for (const auto& [u, t] : obs.status_at) {
    const auto it = obs.command_at.find(u);
    if (it == obs.command_at.end()) {
      ++unanswered;
      prev_u = -1;
      continue;
    }
    const std::int64_t lat_us = it->second - t;
    latency.push_back(static_cast<double>(lat_us));
    if (prev_u >= 0 && u - prev_u == period_us)
      added_jitter.push_back(std::abs(static_cast<double>(lat_us - prev_lat)));
    prev_u = u;
    prev_lat = lat_us;
  }
  const Pct per = percentiles(period), jit = percentiles(jitter), lat = percentiles(latency);
  const Pct sjit = percentiles(status_jitter), ajit = percentiles(added_jitter);
  const Pct dispatch = percentiles(obs.dispatch_delay_us);
  std::map<long, long> hist;  // 50 us bins of the period
  for (double p : period) ++hist[static_cast<long>(p / 50) * 50];

  if (!json) std::fprintf(stderr, "juggler-latency: bus ping-pong, %.1f s at %d us\n", seconds, period_us);
  long lost = 0;
  const Pct pp = ping_pong(url, seconds, period_us, priority, &lost);
  if (!json)
    std::fprintf(stderr, "juggler-latency: cyclictest alone, %.1f s at %d us, priority %d\n", seconds,
                 period_us, priority);
  std::string alone_note;
  const Pct ct_alone = cyclictest(seconds, period_us, priority, &alone_note).latency;
  if (ct_note.empty() && !alone_note.empty()) ct_note = "alone: " + alone_note;

  const double jitter_ratio = ct.p99 > 0 ? jit.p99 / ct.p99 : 0;
  const double status_jitter_ratio = ct.p99 > 0 ? sjit.p99 / ct.p99 : 0;
  const double added_jitter_ratio = ct.p99 > 0 ? ajit.p99 / ct.p99 : 0;
  const Pct& ct_jit = beside_run.interval_jitter;
  const double floor_ratio = ct.p99 > 0 ? ct_jit.p99 / ct.p99 : 0;
  const double status_jitter_ratio_alone = ct_alone.p99 > 0 ? sjit.p99 / ct_alone.p99 : 0;
  const double added_jitter_ratio_alone = ct_alone.p99 > 0 ? ajit.p99 / ct_alone.p99 : 0;
  const double latency_ratio = pp.p99 > 0 ? lat.p99 / pp.p99 : 0;
  const long statuses = static_cast<long>(obs.status_at.size());
  const long missed = static_cast<long>(ctrl_status.missed_cycles - missed0);
  if (!png.empty()) {
    namespace jl = juggler::latency;
    namespace color = juggler::plot::color;
    jl::LatencyFigure f;
    char title[160];
    std::snprintf(title, sizeof title, "juggler-latency: %.0f s at %d us, priority %d", seconds, period_us,
                  priority);
    f.title = title;
    f.clock = {{"simulator's status period jitter", sjit.sorted, color::kOrange},
               {"jitter the controller adds", ajit.sorted, color::kBlue},
               {"cyclictest latency beside them", ct.sorted, color::kBlack},
               {"cyclictest latency alone", ct_alone.sorted, color::kPurple}};
    f.turnaround = {{"status-to-command", lat.sorted, color::kBlue},
                    {"bus ping-pong round trip", pp.sorted, color::kBlack}};
    f.period_us = per.sorted;
    f.nominal_period_us = period_us;
    try {
      jl::save_latency_figure(png, f);
      std::fprintf(stderr, "juggler-latency: figure %s\n", png.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler-latency: %s\n", e.what());
      return 1;
    }
  }
  if (json) {
    nlohmann::json h = nlohmann::json::object();
    for (const auto& [bin_us, n] : hist) h[std::to_string(bin_us)] = n;
    nlohmann::json j = {
        {"bench", "latency"},
        {"period_us", period_us},
        {"seconds", seconds},
        {"priority", priority},
        {"controller",
         {{"statuses", statuses},
          {"unanswered_statuses", unanswered},
          {"missed_cycles", missed},
          {"period", to_json(per)},
          {"period_jitter", to_json(jit)},
          {"simulator_status_period_jitter", to_json(sjit)},
          {"added_period_jitter", to_json(ajit)},
          {"period_histogram_50us_bins", h},
          {"status_to_command", to_json(lat)},
          {"self_reported_compute_p99_us_max", obs.ctrl_compute_p99_max},
          {"observer_dispatch_delay", to_json(dispatch)},
          {"lifecycle", ctrl_status.lifecycle}}},
        {"bus_ping_pong_rtt", to_json(pp)},
        {"bus_ping_pong_lost", lost},
        {"cyclictest_latency", to_json(ct)},
        {"cyclictest_alone_latency", to_json(ct_alone)},
        {"cyclictest_interval_jitter", to_json(ct_jit)},
        {"ratio_cyclictest_interval_jitter_p99_to_cyclictest_p99", floor_ratio},
        {"cyclictest_note", ct_note},
        {"ratio_period_jitter_p99_to_cyclictest_p99", jitter_ratio},
        {"ratio_simulator_status_jitter_p99_to_cyclictest_p99", status_jitter_ratio},
        {"ratio_added_jitter_p99_to_cyclictest_p99", added_jitter_ratio},
        {"ratio_simulator_status_jitter_p99_to_cyclictest_alone_p99", status_jitter_ratio_alone},
        {"ratio_added_jitter_p99_to_cyclictest_alone_p99", added_jitter_ratio_alone},
        {"ratio_status_to_command_p99_to_ping_pong_p99", latency_ratio},
        {"targets",
         {{"jitter_ratio_max", 1.5},
          {"latency_ratio_max", 1.5},
          {"simulator_status_jitter_ratio_max", 1.5},
          {"added_jitter_ratio_max", 0.5}}},
        {"definitions",
         "times are each packet's arrival at the observer's socket (the kernel's receive timestamp, as LCM "
         "reports it), not the observer's wake-up (observer_dispatch_delay); status_to_command: the arrival "
         "of "
         "IIWA_STATUS to the arrival of the IIWA_COMMAND with the same utime (the controller's wake-up, "
         "compute "
         "and one bus hop); ping-pong: round trip through a second process (sent to handled); "
         "period jitter: |command-to-command interval - period|; added jitter: |command interval - the "
         "interval of "
         "the two statuses it answers| (what the controller adds to the simulator's pacing); "
         "cyclictest_latency: cyclictest at the controller's priority in the same seconds as the measurement "
         "(the ratios' reference: the same machine, load and host noise); cyclictest_alone_latency: after "
         "the rest, with nothing else running; cyclictest_interval_jitter: |latency k - latency k-1| of the "
         "run beside, what a thread woken by a timer adds to its own period (the floor of added jitter for a "
         "loop that sleeps)"}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("\njuggler-latency: %.1f s at %d us, priority %d (%s)\n", seconds, period_us, priority,
                rt.line.c_str());
    std::printf(
        "controller against juggler-sim (real time): %ld statuses, %ld unanswered, %ld missed cycles\n",
        statuses, unanswered, missed);
    std::printf("  %-34s %9s %9s %9s %9s\n", "[us]", "p50", "p99", "p99.9", "max");
    auto row = [](const char* name, const Pct& p) {
      std::printf("  %-34s %9.1f %9.1f %9.1f %9.1f\n", name, p.p50, p.p99, p.p999, p.max);
    };
    row("loop period", per);
    row("loop period jitter", jit);
    row("(simulator's status period jitter)", sjit);
    row("jitter the controller adds", ajit);
    row("status-to-command", lat);
    row("(observer: arrival to its handler)", dispatch);
    std::printf("  %-34s %9s %9.1f   (the controller's own CONTROLLER_STATUS, worst report)\n",
                "controller compute (receipt->sent)", "", obs.ctrl_compute_p99_max);
    row("bus ping-pong round trip", pp);
    row("cyclictest latency beside them", ct);
    row("cyclictest latency alone", ct_alone);
    row("(cyclictest's own interval jitter)", ct_jit);
    std::printf("  period histogram (50 us bins):");
    for (const auto& [b, n] : hist) std::printf(" %ld:%ld", b, n);
    std::printf(
        "\n  ratios: jitter p99 / cyclictest p99 = %.2f (target <= 1.5); status-to-command p99 / ping-pong "
        "p99 = %.2f (target <= 1.5)\n",
        jitter_ratio, latency_ratio);
    std::printf(
        "  simulator status jitter p99 / cyclictest p99 = %.2f (target <= 1.5); added jitter p99 / "
        "cyclictest "
        "p99 = %.2f (target <= 0.5)\n",
        status_jitter_ratio, added_jitter_ratio);
    std::printf(
        "  cyclictest's own interval jitter p99 / its latency p99 = %.2f (what a thread woken by a timer "
        "adds)\n",
        floor_ratio);
    if (!ct_note.empty()) std::printf("  note: %s\n", ct_note.c_str());
    std::printf("  ping-pong lost: %ld\n", lost);
  }
  return 0;
}

// juggler-bench-controller: one control tick in-process, from the status bytes to the command bytes
// (decode, spline evaluation, inverse dynamics, safety, encode). Google Benchmark for the mean, and a plain
// timed loop for the percentiles. Table by default, one JSON object with --json.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/common/realtime.hpp"
#include "daemon/controller/controller.hpp"
#include "daemon/controller/translate.hpp"

namespace {

using namespace juggler;
using namespace juggler::controller;

// One plan tracked for minutes: the stale-plan stop (no re-plan for plan_stale_s) is off here.
ControllerConfig with_no_stale_plan(ControllerConfig c) {
  c.plan_stale_s = 0;
  return c;
}

// A controller tracking a long smooth plan, and the status bytes of the simulator.
struct Rig {
  ControllerConfig cfg = with_no_stale_plan(load_controller_config_file());
  RobotDescription robot = load_robot(cfg.robot, cfg.profile);
  Controller c{cfg, robot};
  iiwa_status_t in;
  iiwa_command_t out = make_command_message();
  RobotState s;
  Command cmd;
  std::vector<std::uint8_t> status_buf, cmd_buf = std::vector<std::uint8_t>(4096);
  std::int64_t utime = 1000;
  JointVector home;

  Rig() {
    home << 0.0, 0.4, 0.0, -1.2, 0.0, 0.8, 0.0;
    iiwa_status_t m;
    m.utime = utime;
    m.num_joints = kNumJoints;
    for (auto* v : {&m.joint_position_measured, &m.joint_velocity_estimated, &m.joint_position_commanded,
                    &m.joint_position_ipo, &m.joint_torque_measured, &m.joint_torque_commanded,
                    &m.joint_torque_external}) {
      v->assign(kNumJoints, 0.0);
      in.num_joints = kNumJoints;
    }
    std::memcpy(m.joint_position_measured.data(), home.data(), sizeof(double) * kNumJoints);
    in = m;
    status_buf.resize(m.getEncodedSize());
    m.encode(status_buf.data(), 0, static_cast<int>(status_buf.size()));
    cmd.q_rad = home;
    next_status();
    tick();
    // 300 s of a smooth oscillation through the workspace (degree 5, 1500 control points).
    PlanInput p;
    p.plan_id = 1;
    SegmentInput seg;
    seg.segment_id = 1;
    seg.start_utime = utime + 1000;
    seg.degree = 5;
    const int n = 1500;
    seg.knots = BSpline::uniform_knots(5, n, 300.0);
    for (int i = 0; i < n; ++i) {
      const double env = std::clamp((std::min(i, n - 1 - i) - 2) / 30.0, 0.0, 1.0);
      std::array<double, kNumJoints> q;
      for (int j = 0; j < kNumJoints; ++j) q[j] = home(j) + env * 0.4 * std::sin(i * 0.15 + j);
      seg.control_points.push_back(q);
    }
    p.segments.push_back(seg);
    auto prepared = prepare_plan(p, cfg, robot);
    if (!prepared->rejection.empty()) throw std::runtime_error(prepared->rejection);
    plan_end = prepared->segments.back().end_utime;
    plan = prepared.get();
    if (!c.submit(prepared.release())) throw std::runtime_error(c.status().last_rejection);
  }

  std::int64_t plan_end = 0;
  PreparedPlan* plan = nullptr;

  // The simulator's side: the next status bytes (utime + 1 ms; the arm where it was commanded), patched into
  // the encoded message (big-endian: hash 8 bytes, utime 8, num_joints 4, then the measured positions).
  void next_status() {
    utime += 1000;
    if (plan_end && utime > plan_end - 10'000) rewind();
    auto put = [&](int offset, std::uint64_t v) {
      for (int b = 0; b < 8; ++b) status_buf[offset + b] = static_cast<std::uint8_t>(v >> (56 - 8 * b));
    };
    put(8, static_cast<std::uint64_t>(utime));
    for (int j = 0; j < kNumJoints; ++j) {
      std::uint64_t bits;
      std::memcpy(&bits, &cmd.q_rad(j), 8);
      put(20 + 8 * j, bits);
    }
  }
  // Back to the plan's start: the same prepared plan is handed back and spliced again.
  void rewind() {
    c.deactivate(Mode::kHold);
    PreparedPlan* p = nullptr;
    while (c.take_retired(p)) plan = p;
    utime = 2000;
    cmd.q_rad = home;
    next_status();
    tick();
    if (!c.submit(plan)) throw std::runtime_error(c.status().last_rejection);
  }
  // One tick: decode the status bytes, control, encode the command bytes.
  void tick() {
    in.decode(status_buf.data(), 0, static_cast<int>(status_buf.size()));
    char why[kReasonLength];
    from_lcm(in, s, why, sizeof why);
    c.update(s, cmd);
    to_lcm(cmd, out);
    out.encode(cmd_buf.data(), 0, static_cast<int>(cmd_buf.size()));
  }
};

Rig* g_rig = nullptr;

void BM_ControlTick(benchmark::State& state) {
  for (auto _ : state) {
    g_rig->next_status();
    g_rig->tick();
    benchmark::DoNotOptimize(g_rig->cmd_buf.data());
  }
}
BENCHMARK(BM_ControlTick);

// Collects Google Benchmark's results instead of printing them (--json).
class Collect : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) mean_ns = r.GetAdjustedRealTime();
  }
  double mean_ns = 0;
};

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  long ticks = 200000;
  std::string rt = "ignore";
  std::vector<char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--ticks" && i + 1 < argc) {
      ticks = std::stol(argv[++i]);
    } else if (a == "--rt" && i + 1 < argc) {
      rt = argv[++i];
    } else if (a == "--help" || a == "-h") {
      std::cout << "usage: juggler-bench-controller [--json] [--ticks N] [--rt enforce|ignore] [Google "
                   "Benchmark flags]\n"
                   "  runs SCHED_FIFO 80 / mlockall / CPU 1 when permitted, as the controller's loop does\n";
      return 0;
    } else {
      args.push_back(argv[i]);
    }
  }
  try {
    Rig rig;
    g_rig = &rig;
    RealtimeRequest req;
    req.priority = rig.cfg.rt_priority;
    req.cpu = rig.cfg.rt_cpu;
    req.lock_memory = rig.cfg.rt_lock_memory;
    req.enforce = rt == "enforce";
    const auto got = apply_realtime(req);
    if (!json) std::cout << got.line << std::endl;
    int gargc = static_cast<int>(args.size());
    if (ticks < 10000) {
      static char minimal[] = "--benchmark_min_time=0.01";
      args.push_back(minimal);
      gargc = static_cast<int>(args.size());
    }
    benchmark::Initialize(&gargc, args.data());
    Collect collect;
    if (json) {
      benchmark::RunSpecifiedBenchmarks(&collect);
    } else {
      benchmark::RunSpecifiedBenchmarks();
    }
    // Percentiles: each tick timed on its own.
    std::vector<double> ns(ticks);
    const auto faults0 = rig.c.status().faults;
    long tracking_ticks = 0;
    for (long i = 0; i < ticks; ++i) {
      rig.next_status();
      tracking_ticks += rig.c.status().mode == Mode::kTracking;
      const auto t0 = std::chrono::steady_clock::now();
      rig.tick();
      const auto t1 = std::chrono::steady_clock::now();
      ns[i] = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
    std::sort(ns.begin(), ns.end());
    auto pct = [&](double p) { return ns[std::min<long>(ticks - 1, static_cast<long>(p * ticks))] * 1e-3; };
    const double p50 = pct(0.5), p99 = pct(0.99), p999 = pct(0.999), mx = ns.back() * 1e-3;
    const bool tracking = tracking_ticks > 0.99 * ticks;
    const long faults = static_cast<long>(rig.c.status().faults - faults0);
    const bool pass = p50 <= 5.0 && p999 <= 20.0;
    if (json) {
      nlohmann::json j = {
          {"bench", "controller"},
          {"what",
           "one tick: decode IIWA_STATUS bytes, spline, inverse dynamics, safety, encode IIWA_COMMAND"},
          {"ticks", ticks},
          {"mean_us_google_benchmark", collect.mean_ns * 1e-3},
          {"p50_us", p50},
          {"p99_us", p99},
          {"p99_9_us", p999},
          {"max_us", mx},
          {"target_p50_us", 5.0},
          {"target_p99_9_us", 20.0},
          {"tracking", tracking},
          {"faults", faults},
          {"realtime", got.line},
          {"pass", pass}};
      std::cout << j.dump() << std::endl;
    } else {
      std::printf("\none control tick (status bytes -> command bytes), %ld ticks timed one by one%s\n", ticks,
                  tracking ? ", tracking a spline" : ", NOT tracking");
      std::printf("  faults during the run: %ld\n", faults);
      std::printf("  %-8s %10s %10s\n", "", "measured", "target");
      std::printf("  %-8s %8.2f us %7.1f us\n", "p50", p50, 5.0);
      std::printf("  %-8s %8.2f us\n", "p99", p99);
      std::printf("  %-8s %8.2f us %7.1f us\n", "p99.9", p999, 20.0);
      std::printf("  %-8s %8.2f us\n", "max", mx);
      std::printf("  %s\n", pass ? "PASS" : "FAIL (beyond target)");
    }
    PreparedPlan* r = nullptr;
    rig.c.deactivate(Mode::kHold);
    while (rig.c.take_retired(r)) delete r;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "juggler-bench-controller: " << e.what() << std::endl;
    return 1;
  }
}

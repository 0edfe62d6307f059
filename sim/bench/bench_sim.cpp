// juggler-bench-sim: lockstep real-time factor of the simulator at a 1 ms period with three balls and no
// cameras, (a) answered by an in-process zero-overlay responder (physics + status encoding + publishing
// timed), (b) answered by a real second process over LCM; and the round-trip cost of one status/command
// exchange. Prints a table, or with --json one JSON object.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon/common/lcm_url.hpp"
#include "daemon/common/realtime.hpp"
#include "daemon/common/stats.hpp"
#include "daemon/common/subprocess.hpp"
#include "sim/node/runner.hpp"

namespace js = juggler::sim;

namespace {

struct Result {
  double sim_s = 0, wall_s = 0, rtf = 0, us_per_period = 0;
  int64_t timeouts = 0;
  double wait_s = 0, physics_s = 0, publish_s = 0, join_wait_s = 0;
  int64_t periods = 0;
  double rtt_median_us = 0, rtt_p99_us = 0, rtt_max_us = 0, rtt_mean_us = 0;
};

js::SimConfig bench_config(double seconds) {
  js::SimConfig cfg = js::load_sim_config_file("");
  cfg.model.balls.count = 3;
  cfg.model.cameras.clear();
  cfg.clock.lockstep = true;
  cfg.clock.period_us = 1000;
  cfg.clock.duration_s = seconds;
  cfg.clock.lockstep_timeout_s = 1.0;
  js::finish_sim_config(cfg);
  return cfg;
}

// Three balls in play: thrown to the gripper one after another (contacts, bounces, a catch attempt).
void launch_balls(js::Engine& e) {
  for (int i = 0; i < 3; ++i) {
    js::ControlRequest r;
    r.type = js::ControlType::kLaunch;
    r.ball_id = i;
    r.pos = e.grasp_point() + Eigen::Vector3d(0.0, 0.05 * i, 0.3 + 0.25 * i);
    e.control(r);
  }
}

using juggler::stats::percentile;

Result finish(const js::Runner& r) {
  Result out;
  const auto& s = r.stats();
  out.sim_s = s.sim_s;
  // the pace once the answering process is up: its start (the join wait) is not the simulation's cost
  out.wall_s = s.wall_s - s.join_wait_s;
  out.join_wait_s = s.join_wait_s;
  out.rtf = s.steady_realtime_factor();
  out.us_per_period = s.periods > 0 ? 1e6 * out.wall_s / s.periods : 0;
  out.timeouts = s.lockstep_timeouts;
  out.wait_s = s.wait_s;
  out.physics_s = s.physics_s;
  out.publish_s = s.publish_s;
  out.periods = s.periods;
  out.rtt_median_us = percentile(s.answer_us, 0.5);
  out.rtt_p99_us = percentile(s.answer_us, 0.99);
  out.rtt_max_us = percentile(s.answer_us, 1.0);
  double sum = 0;
  for (float x : s.answer_us) sum += x;
  out.rtt_mean_us = s.answer_us.empty() ? 0 : sum / static_cast<double>(s.answer_us.size());
  return out;
}

// Physics and the robot side only: no LCM at all (what (a) costs beyond this is encoding and publishing).
Result run_engine_only(double seconds) {
  js::SimConfig cfg = bench_config(seconds);
  js::Engine engine(cfg);
  launch_balls(engine);
  const juggler::JointVector q0 = engine.arm_status().q_rad;
  const auto start = std::chrono::steady_clock::now();
  const int64_t n = static_cast<int64_t>(seconds * 1000);
  for (int64_t k = 0; k < n; ++k) {
    js::ArmCommand c;
    c.utime = engine.utime();
    c.has_positions = c.has_torques = true;
    c.q_rad = q0;
    engine.submit_arm_command(c);
    engine.step_period();
    engine.take_events();
  }
  Result out;
  out.sim_s = seconds;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.rtf = out.sim_s / out.wall_s;
  out.us_per_period = 1e6 * out.wall_s / static_cast<double>(n);
  return out;
}

Result run_inprocess(const std::string& url, double seconds) {
  js::SimConfig cfg = bench_config(seconds);
  cfg.clock.participants.clear();
  js::Engine engine(cfg);
  launch_balls(engine);
  js::Runner runner(engine, url, url, cfg.clock);
  juggler::JointVector q0 = engine.arm_status().q_rad;
  std::vector<uint8_t> buf(1024);
  runner.set_inprocess_responder([&](const js::ArmStatus& s) {
    js::ArmCommand c;
    c.utime = s.utime;
    c.has_positions = c.has_torques = true;
    c.q_rad = q0;
    // Through the wire format as a controller's command would come.
    const auto msg = js::to_lcm(c);
    const int n = msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    js::ArmCommand back;
    js::decode_arm_command(buf.data(), n, back);
    return back;
  });
  runner.run();
  return finish(runner);
}

// The second process: answers every IIWA_STATUS with a hold command (latched pose, zero overlay).
struct Responder {
  lcm::LCM* lcm;
  std::vector<double> q0;
  juggler::iiwa_command_t cmd;
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const juggler::iiwa_status_t* s) {
    if (q0.empty()) q0 = s->joint_position_measured;
    cmd.utime = s->utime;
    cmd.joint_position = q0;
    lcm->publish("IIWA_COMMAND", &cmd);
  }
};

int responder_main(const std::string& url) {
  // Set up as the controller sets itself up, in lockstep too: SCHED_FIFO, memory locked, and the 0 us CPU
  // latency request, without which every wake-up here waits for a halted vCPU (round trip 130 us, not 50).
  const auto rt = juggler::apply_realtime(juggler::RealtimeRequest{});
  std::fprintf(stderr, "juggler-bench-sim: responder %s\n", rt.line.c_str());
  lcm::LCM lcm(url);
  if (!lcm.good()) return 3;
  Responder r{&lcm, {}, {}};
  r.cmd.num_joints = 7;
  r.cmd.num_torques = 7;
  r.cmd.joint_torque.assign(7, 0.0);
  juggler::bus::ReceiveFilter filter(lcm, url);  // as the controller's: only statuses wake it
  filter.allow("IIWA_STATUS");
  lcm.subscribe("IIWA_STATUS", &Responder::on_status, &r);
  signal(SIGTERM, [](int) { _exit(0); });
  while (lcm.handle() == 0) {
  }
  return 0;
}

Result run_two_process(const std::string& self, const std::string& url, double seconds) {
  js::SimConfig cfg = bench_config(seconds);
  cfg.clock.participants = {"controller"};
  js::Engine engine(cfg);
  launch_balls(engine);
  js::Runner runner(engine, url, url, cfg.clock);
  runner.record_answer_times(static_cast<std::size_t>(seconds * 1000) + 10);
  if (getenv("NO_TRUTH")) runner.set_publish_ball_truth(false);
  const int pid = juggler::proc::start({self, "--responder", "--lcm-url", url});
  runner.run();
  juggler::proc::stop(pid);
  return finish(runner);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-bench-sim: lockstep real-time factor and status/command round trip"};
  bool json = false, responder = false;
  double seconds = 10.0;
  std::string url = juggler::lcm_url::on_port(30000 + getpid() % 20000);
  app.add_flag("--json", json, "one JSON object on stdout");
  app.add_option("--seconds", seconds, "sim seconds per measurement");
  app.add_option("--lcm-url", url, "LCM URL (default: a private udpm port)");
  app.add_flag("--responder", responder, "internal: run as the answering second process");
  CLI11_PARSE(app, argc, argv);
  if (responder) return responder_main(url);

  try {
    const Result e = run_engine_only(seconds);
    const Result a = run_inprocess(url, seconds);
    const Result b = run_two_process("/proc/self/exe", url, seconds);
    if (json) {
      nlohmann::json j;
      j["bench"] = "sim";
      j["period_us"] = 1000;
      j["balls"] = 3;
      j["cameras"] = 0;
      j["sim_seconds"] = seconds;
      j["engine_only"] = {{"realtime_factor", e.rtf}, {"us_per_period", e.us_per_period}};
      j["inprocess"] = {
          {"realtime_factor", a.rtf}, {"us_per_period", a.us_per_period}, {"target_realtime_factor", 20}};
      j["two_process"] = {{"realtime_factor", b.rtf},
                          {"us_per_period", b.us_per_period},
                          {"lockstep_timeouts", b.timeouts},
                          {"join_wait_s", b.join_wait_s}};
      const auto per = [](const Result& r, double x) { return r.periods > 0 ? 1e6 * x / r.periods : 0.0; };
      const auto breakdown = [&per](const Result& r) {
        return nlohmann::json{{"physics", per(r, r.physics_s)},
                              {"publish", per(r, r.publish_s)},
                              {"wait_for_answers", per(r, r.wait_s)},
                              {"other", per(r, r.wall_s - r.physics_s - r.publish_s - r.wait_s)}};
      };
      j["inprocess"]["us_per_period_breakdown"] = breakdown(a);
      j["two_process"]["us_per_period_breakdown"] = breakdown(b);
      j["round_trip_us"] = {
          {"median", b.rtt_median_us}, {"mean", b.rtt_mean_us}, {"p99", b.rtt_p99_us}, {"max", b.rtt_max_us}};
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("juggler-bench-sim: lockstep, 1 ms period, 3 balls, no cameras, %.1f s simulated each\n",
                  seconds);
      std::printf("%-44s %12s %14s\n", "case", "RT factor", "us / period");
      std::printf("%-44s %11.1fx %14.1f\n", "(-) engine only, no LCM (reference)", e.rtf, e.us_per_period);
      std::printf("%-44s %11.1fx %14.1f   (target >= 20x)\n", "(a) in-process zero-overlay responder", a.rtf,
                  a.us_per_period);
      std::printf("%-44s %11.1fx %14.1f   (%lld timeouts; after its %.2f s start)\n",
                  "(b) second process answering over LCM", b.rtf, b.us_per_period,
                  static_cast<long long>(b.timeouts), b.join_wait_s);
      const auto row = [](const char* name, const Result& r) {
        const double n = r.periods > 0 ? static_cast<double>(r.periods) : 1.0;
        std::printf("%-44s physics %.1f, publish %.1f, wait for answers %.1f, other %.1f us / period\n", name,
                    1e6 * r.physics_s / n, 1e6 * r.publish_s / n, 1e6 * r.wait_s / n,
                    1e6 * (r.wall_s - r.physics_s - r.publish_s - r.wait_s) / n);
      };
      row("where a period's wall time goes (a)", a);
      row("where a period's wall time goes (b)", b);
      std::printf("%-44s median %.0f us, mean %.0f us, p99 %.0f us, max %.0f us\n",
                  "status -> command round trip (b)", b.rtt_median_us, b.rtt_mean_us, b.rtt_p99_us,
                  b.rtt_max_us);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-bench-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}

// juggler-test-fakerun (test only): publishes a short, realistic-looking run of the project's messages over
// real LCM, so the log tools can be tested without the simulator. 1 kHz IIWA_STATUS and BALL_TRUTH with a
// ball thrown and caught every cycle (and dropped at the end), SIM_EVENTs, CONTROLLER_STATUS at 50 Hz,
// WSG status at 100 Hz, FRI state, SIM_STATUS, and every 0.25 s one message of every project type on
// ONE_<type>.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <thread>

#include "all_msgs.hpp"

namespace {

constexpr double kPi = 3.14159265358979;
constexpr double kReleaseZ = 1.0;    // [m]
constexpr double kThrowSpeed = 3.0;  // [m/s]
constexpr double kG = 9.81;
constexpr double kCycle = 1.0;  // [s] release to release

juggler::iiwa_status_t make_status(int64_t utime) {
  const double t = 1e-6 * static_cast<double>(utime);
  juggler::iiwa_status_t s{};
  s.utime = utime;
  s.num_joints = 7;
  for (int i = 0; i < 7; ++i) {
    const double w = 2 * kPi * 0.5, ph = 0.7 * i, a = 0.3 + 0.05 * i, lag = 0.004;
    const double qd = a * std::sin(w * t + ph);
    const double q = a * std::sin(w * (t - lag) + ph) + 0.001 * std::sin(40 * t + i);
    s.joint_position_commanded.push_back(qd);
    s.joint_position_ipo.push_back(qd);
    s.joint_position_measured.push_back(q);
    s.joint_velocity_estimated.push_back(a * w * std::cos(w * (t - lag) + ph));
    const double limit = i < 2 ? 176 : (i < 5 ? 110 : 40);
    const double tau = 0.6 * limit * std::sin(w * t + ph + 0.3);
    s.joint_torque_commanded.push_back(-tau);  // negated, as Drake
    s.joint_torque_measured.push_back(-tau * 1.02);
    s.joint_torque_external.push_back(0.1 * std::sin(t));
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-test-fakerun: publish a short synthetic run over LCM (test helper)"};
  double seconds = 2.0;
  std::string url;
  app.add_option("--seconds", seconds, "duration [s]");
  app.add_option("--lcm-url", url, "LCM URL");
  CLI11_PARSE(app, argc, argv);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "fakerun: LCM not good\n";
    return 1;
  }
  int types = 0;
  auto publish_types = [&]() {
    types = 0;
    for_each_generated_type([&](auto msg, const char* name) {
      lcm.publish(std::string("ONE_") + (name + 8), &msg);  // strip "juggler."
      ++types;
    });
  };

  const int64_t period_us = 1000;
  const auto start = std::chrono::steady_clock::now();
  const int64_t steps = static_cast<int64_t>(seconds * 1e6) / period_us;
  const double drop_after = seconds - 0.6;  // the last throw is not caught
  int phase = juggler::ball_truth_t::PHASE_HELD;
  double flight_start = 0;
  int cycle = -1;
  auto event = [&](int64_t utime, int8_t type, const double* p, double vz, const std::string& detail) {
    juggler::sim_event_t e{};
    e.utime = utime;
    e.type = type;
    e.ball_id = 0;
    e.other_id = -1;
    for (int k = 0; k < 3; ++k) e.position[k] = p[k];
    e.velocity[2] = vz;
    e.detail = detail;
    lcm.publish("SIM_EVENT", &e);
  };
  for (int64_t k = 0; k < steps; ++k) {
    const int64_t utime = k * period_us;
    const double t = 1e-6 * static_cast<double>(utime);
    if (k % 250 == 0) publish_types();  // every 0.25 s, so a late listener still sees each type
    const auto status = make_status(utime);
    lcm.publish("IIWA_STATUS", &status);

    // Ball: released every kCycle seconds from the gripper, caught on the way down at the release height.
    double p[3] = {0.5, 0.0, kReleaseZ}, vz = 0;
    const int c = static_cast<int>(std::floor(t / kCycle));
    if (c != cycle && phase != juggler::ball_truth_t::PHASE_DROPPED) {
      cycle = c;
      phase = juggler::ball_truth_t::PHASE_FLIGHT;
      flight_start = c * kCycle;
      event(utime, juggler::sim_event_t::TYPE_RELEASE, p, kThrowSpeed, "released");
    }
    if (phase == juggler::ball_truth_t::PHASE_FLIGHT) {
      const double tf = t - flight_start;
      p[2] = kReleaseZ + kThrowSpeed * tf - 0.5 * kG * tf * tf;
      vz = kThrowSpeed - kG * tf;
      if (p[2] <= kReleaseZ && tf > 0.1 && t < drop_after) {
        phase = juggler::ball_truth_t::PHASE_HELD;
        p[2] = kReleaseZ;
        event(utime, juggler::sim_event_t::TYPE_CATCH, p, vz, "caught");
      } else if (p[2] <= 0.02) {
        phase = juggler::ball_truth_t::PHASE_DROPPED;
        p[2] = 0.02;
        event(utime, juggler::sim_event_t::TYPE_DROP, p, vz, "touched the floor");
      }
    } else if (phase == juggler::ball_truth_t::PHASE_DROPPED) {
      p[2] = 0.02;
    }
    juggler::ball_truth_t b{};
    b.utime = utime;
    b.num_balls = 1;
    b.id = {0};
    b.position = {{p[0], p[1], p[2]}};
    b.velocity = {{0, 0, vz}};
    b.radius = {0.02};
    b.phase = {static_cast<int8_t>(phase)};
    lcm.publish("BALL_TRUTH", &b);

    if (k % 10 == 0) {
      juggler::schunk_wsg_status_t w{};
      w.utime = utime;
      w.actual_position_mm = phase == juggler::ball_truth_t::PHASE_HELD ? 38.0 : 60.0;
      w.actual_force = phase == juggler::ball_truth_t::PHASE_HELD ? 20.0 : 0.0;
      lcm.publish("SCHUNK_WSG_STATUS", &w);
      juggler::fri_state_t f{};
      f.utime = utime;
      f.session_state = juggler::fri_state_t::SESSION_COMMANDING_ACTIVE;
      f.connection_quality = juggler::fri_state_t::QUALITY_EXCELLENT;
      f.command_mode = juggler::fri_state_t::MODE_TORQUE;
      lcm.publish("IIWA_FRI_STATE", &f);
    }
    if (k % 20 == 0) {
      juggler::controller_status_t cs{};
      cs.utime = utime;
      cs.lifecycle = juggler::controller_status_t::LIFECYCLE_ACTIVE;
      cs.mode = juggler::controller_status_t::MODE_TRACKING;
      cs.period_us_p50 = 1000 + 5 * std::sin(t);
      cs.period_us_p99 = 1150;
      cs.period_us_max = 1400 + 100 * (k % 3);
      cs.compute_us_p50 = 35;
      cs.compute_us_p99 = 60;
      cs.compute_us_max = 90;
      cs.cycles = k;
      cs.missed_cycles = k / 1000;
      lcm.publish("CONTROLLER_STATUS", &cs);
    }
    if (k % 100 == 0) {
      juggler::sim_status_t ss{};
      ss.utime = utime;
      ss.realtime_factor = 1.0;
      ss.steps = k;
      ss.commands_accepted = k;
      ss.num_rejected = 1;
      ss.rejected_channel = {"IIWA_COMMAND"};
      ss.rejected_count = {k / 500};
      ss.last_rejection = k >= 500 ? "IIWA_COMMAND: non-finite joint_torque[2]" : "";
      lcm.publish("SIM_STATUS", &ss);
    }
    std::this_thread::sleep_until(start + std::chrono::microseconds(utime + period_us));
  }
  std::cout << "published " << steps << " steps and " << types << " types\n";
  return 0;
}

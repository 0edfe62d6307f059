// juggler-sim: the FRI-like MuJoCo simulator of the iiwa + WSG 50 + balls on the LCM bus (docs/sim.md).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "daemon/common/cli_checks.hpp"
#include "sim/cameras/camera_publisher.hpp"
#include "sim/node/runner.hpp"

namespace {
juggler::sim::Runner* g_runner = nullptr;
void on_signal(int) {
  if (g_runner) g_runner->request_stop();
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty() && item != "none") out.push_back(item);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-sim: MuJoCo iiwa + WSG 50 + balls behind an FRI-like LCM interface (docs/sim.md)"};
  std::string config, robot, profile, gripper, lcm_url, lab_url, camera_url, participants;
  bool lockstep = false, realtime = false;
  int64_t seed = -1, period_us = 0;
  int balls = -1;
  double duration = -1;
  app.add_option("--config", config, "sim config (default configs/sim.yaml)");
  app.add_option("--robot", robot, "iiwa7 | iiwa14");
  app.add_option("--profile", profile, "limit profile: manufacturer | seed");
  app.add_option("--gripper", gripper, "gripper profile: wsg50 | seed | ideal (configs/robots/wsg50.yaml)");
  double ball_radius = -1;
  app.add_option("--ball-radius", ball_radius, "[m] radius of every ball (overrides balls.radius_m)")
      ->check(CLI::Range(0.005, 0.05));
  auto* ls = app.add_flag("--lockstep", lockstep, "advance sim time only as the participants answer");
  app.add_flag("--realtime", realtime, "pace to the wall clock")->excludes(ls);
  std::string rt = "ignore";
  app.add_option(
         "--rt", rt,
         "real time: the status clock's SCHED_FIFO / mlockall: enforce (fail if not obtained) | ignore")
      ->check(CLI::IsMember({"enforce", "ignore"}));
  app.add_option("--seed", seed, "random seed (launcher noise)");
  app.add_option("--period-us", period_us, "FRI period: 1000, 2000 or 5000");
  app.add_option("--balls", balls, "number of balls")->check(CLI::Range(0, 16));
  app.add_option("--duration", duration, "sim seconds to run (0 = forever)")
      ->check(juggler::cli::non_negative_finite());
  app.add_option("--lcm-url", lcm_url,
                 "LCM provider URL of the robot bus (the drivers' channels, ball states)");
  app.add_option("--camera-lcm-url", camera_url,
                 "LCM provider URL for the cameras' images (CAMERA_<name>; default: the robot bus)");
  app.add_option("--lab-lcm-url", lab_url,
                 "LCM provider URL of the lab bus (SIM_*, BALL_TRUTH, IIWA_FRI_STATE, LOCKSTEP_ACK; default: "
                 "the robot bus)");
  app.add_option("--participants", participants, "lockstep participants, comma separated ('none' for none)");
  bool cameras_on = false, truth_states = false, feeder = false;
  std::string camera_config = juggler::config_dir() + "/perception.yaml";
  app.add_flag("--truth-ball-states", truth_states,
               "also publish the true balls as BALL_STATE (source truth): the lab's ground-truth adapter");
  app.add_flag("--feeder", feeder,
               "launch the balls the planner asks for on BALL_FEED_REQUEST (the lab's ball feeder)");
  app.add_flag("--cameras", cameras_on, "render and publish CAMERA_<name> (overrides cameras.enabled)");
  app.add_option("--camera-config", camera_config,
                 "camera rig: section 'cameras' of this file (docs/perception.md)");
  double camera_noise = -1;
  app.add_option("--camera-noise", camera_noise, "depth noise scale (0: off, 1: the config's model)")
      ->check(CLI::Range(0.0, 10.0));
  double drop_fraction = -1, release_sigma = -1;
  app.add_option("--drop-fraction", drop_fraction,
                 "fault: drop this share of IIWA_STATUS sent and IIWA_COMMAND received (sets faults.drop_*)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--release-sigma", release_sigma,
                 "fault: relative std dev of each ball's velocity at RELEASE (faults.release_velocity_sigma)")
      ->check(CLI::Range(0.0, 1.0));
  std::string driver, kuka_app;
  app.add_option("--driver", driver,
                 "FRI client: ideal (the simulator's own) | drake_iiwa_driver (emulated; docs/sim.md)");
  app.add_option("--app", kuka_app,
                 "with drake_iiwa_driver: the KUKA app, torque_only (1 ms) | torque | position (5 ms)");
  std::string wsg_driver;
  double wsg_loop_ms = -1;
  app.add_option("--wsg-driver", wsg_driver,
                 "WSG client: ideal (the simulator's own) | drake_schunk_driver (emulated; docs/sim.md)");
  app.add_option("--wsg-loop-ms", wsg_loop_ms, "with drake_schunk_driver: its loop period in ms (stock 50)")
      ->check(CLI::Range(1.0, 1000.0));
  CLI11_PARSE(app, argc, argv);

  juggler::sim::SimConfig cfg;
  juggler::sim::CameraRigConfig rig;
  try {
    cfg = juggler::sim::load_sim_config_file(config);
    if (!robot.empty()) cfg.robot_name = robot;
    if (!profile.empty()) cfg.profile = profile;
    if (!gripper.empty()) cfg.gripper_profile = gripper;
    if (ball_radius > 0) cfg.model.balls.radius_m = ball_radius;
    if (lockstep) cfg.clock.lockstep = true;
    if (realtime) cfg.clock.lockstep = false;
    cfg.clock.realtime_enforce = rt == "enforce";
    if (seed >= 0) cfg.seed = static_cast<uint64_t>(seed);
    if (!driver.empty() && !juggler::sim::parse_driver_model(driver, cfg.driver.model))
      throw juggler::ConfigError("--driver: expected ideal or drake_iiwa_driver, found '" + driver + "'");
    if (!kuka_app.empty()) {
      if (!juggler::sim::parse_app(kuka_app, cfg.driver.app))
        throw juggler::ConfigError("--app: expected torque_only, torque or position, found '" + kuka_app +
                                   "'");
      cfg.clock.period_us = juggler::sim::app_period_us(cfg.driver.app);  // the app sets the FRI period
    }
    if (period_us > 0) cfg.clock.period_us = period_us;
    if (!wsg_driver.empty() && !juggler::sim::parse_wsg_driver_model(wsg_driver, cfg.wsg_driver.model))
      throw juggler::ConfigError("--wsg-driver: expected ideal or drake_schunk_driver, found '" + wsg_driver +
                                 "'");
    if (wsg_loop_ms > 0) cfg.wsg_driver.loop_period_us = std::llround(wsg_loop_ms * 1e3);
    if (balls >= 0) cfg.model.balls.count = balls;
    if (duration >= 0) cfg.clock.duration_s = duration;
    if (!lcm_url.empty()) cfg.lcm_url = lcm_url;
    if (app.count("--participants")) cfg.clock.participants = split(participants);
    if (drop_fraction >= 0)
      cfg.faults.drop_status_fraction = cfg.faults.drop_command_fraction = drop_fraction;
    if (release_sigma >= 0) cfg.faults.release_velocity_sigma = release_sigma;
    if (cameras_on || app.count("--camera-config") || std::ifstream(camera_config).good()) {
      rig = juggler::sim::load_camera_rig_config_file(camera_config);
      if (cameras_on) rig.enabled = true;
      if (camera_noise >= 0) {
        rig.noise.enabled = camera_noise > 0;
        rig.noise.sigma_coeff_per_m *= camera_noise;
      }
      if (rig.enabled) cfg.model.cameras = juggler::sim::camera_specs(rig);  // the rig's list is the model's
    }
    juggler::sim::finish_sim_config(cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-sim: %s\n", e.what());
    return 2;
  }

  try {
    juggler::sim::Engine engine(cfg);
    juggler::sim::Runner runner(engine, cfg.lcm_url, lab_url, cfg.clock);
    runner.set_publish_truth_states(truth_states);
    if (feeder) runner.enable_feeder();
    g_runner = &runner;
    std::unique_ptr<juggler::sim::CameraPublisher> cameras;
    std::unique_ptr<lcm::LCM> camera_bus;  // publish only: the images' own port, when they have one
    if (rig.enabled) {  // CAMERA HOOK: synchronous in lockstep, on a render thread in real time
      if (!camera_url.empty() && camera_url != cfg.lcm_url) {
        camera_bus = std::make_unique<lcm::LCM>(camera_url);
        if (!camera_bus->good()) throw std::runtime_error("LCM is not available at '" + camera_url + "'");
      }
      cameras = std::make_unique<juggler::sim::CameraPublisher>(
          engine.model(), rig, camera_bus ? *camera_bus : runner.publisher(), !cfg.clock.lockstep);
      runner.set_camera_hook([&](int64_t utime) { cameras->step(engine.data(), utime); });
      std::fprintf(stderr, "juggler-sim: %zu cameras at %.0f Hz (%s)\n", rig.cameras.size(), rig.rate_hz,
                   camera_config.c_str());
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::fprintf(
        stderr, "juggler-sim: %s (%s), gripper %s, %s, period %lld us, %d balls of %.0f mm, seed %llu\n",
        cfg.robot.model.c_str(), cfg.profile.c_str(), cfg.robot.gripper.motion.name.c_str(),
        cfg.clock.lockstep ? "lockstep" : "realtime", static_cast<long long>(cfg.clock.period_us),
        cfg.model.balls.count, 2e3 * cfg.model.balls.radius_m, static_cast<unsigned long long>(cfg.seed));
    for (const auto& f : runner.receive_filters()) std::fprintf(stderr, "juggler-sim: %s\n", f.c_str());
    if (cfg.faults.drop_status_fraction > 0 || cfg.faults.drop_command_fraction > 0 ||
        cfg.faults.release_velocity_sigma > 0)
      std::fprintf(
          stderr,
          "juggler-sim: faults on: drop %.4f of statuses, %.4f of commands; release velocity sigma %.4f\n",
          cfg.faults.drop_status_fraction, cfg.faults.drop_command_fraction,
          cfg.faults.release_velocity_sigma);
    runner.run();
    const auto& s = runner.stats();
    const auto& f = cfg.faults;
    if (f.drop_status_fraction > 0 || f.drop_command_fraction > 0 || f.release_velocity_sigma > 0)
      std::fprintf(
          stderr,
          "juggler-sim: faults: %lld statuses dropped, %lld commands dropped, %lld releases perturbed\n",
          static_cast<long long>(s.statuses_dropped), static_cast<long long>(s.commands_dropped),
          static_cast<long long>(engine.releases_perturbed()));
    char steady[96] = "";
    if (s.join_wait_s > 0)
      std::snprintf(steady, sizeof steady, "; x%.2f after the %.2f s the participants took to join",
                    s.steady_realtime_factor(), s.join_wait_s);
    std::fprintf(stderr,
                 "juggler-sim: %.3f s simulated in %.3f s (x%.2f%s), %lld overruns, %lld lockstep timeouts\n",
                 s.sim_s, s.wall_s, s.wall_s > 0 ? s.sim_s / s.wall_s : 0.0, steady,
                 static_cast<long long>(s.overruns), static_cast<long long>(s.lockstep_timeouts));
    if (const auto& c = s.status_clock; c.frames > 0)
      std::fprintf(
          stderr,
          "juggler-sim: status clock over its last %lld frames on time: wake-up p50 %.1f, p99 %.1f, max "
          "%.1f us; send p50 %.1f, p99 %.1f, max %.1f us\n",
          static_cast<long long>(c.frames), c.wake_p50, c.wake_p99, c.wake_max, c.send_p50, c.send_p99,
          c.send_max);
    if (s.periods > 0) {
      const double n = 1e-6 * static_cast<double>(s.periods);
      std::fprintf(
          stderr,
          "juggler-sim: per period: physics %.1f, publishing %.1f, waiting for answers %.1f, cameras "
          "%.1f us\n",
          s.physics_s / n, s.publish_s / n, s.wait_s / n, s.cameras_s / n);
    }
    g_runner = nullptr;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-sim: %s\n", e.what());
    return 3;
  }
  return 0;
}

// juggler-planner: plans the arm's juggling motion on the LCM bus (planner_node.cpp). This main reads the
// options and the configuration, opens LCM and runs the node.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "cli_checks.hpp"
#include "planner_config.hpp"
#include "planner_node.hpp"

using namespace juggler;
using namespace juggler::planner;

int main(int argc, char** argv) {
  CLI::App app{"juggler-planner: the juggling planner (PLAN, PLANNER_STATUS)"};
  std::string config = default_planner_config(), robot, profile, source, url, contact;
  double apex = 0, dwell = 0, duration = 0;
  int balls = 0;
  bool launch = false, ack = false;
  app.add_option("--config", config, "planner configuration (configs/planner.yaml)");
  app.add_option("--robot", robot, "iiwa7 | iiwa14 (overrides the configuration)");
  app.add_option("--profile", profile, "manufacturer | seed");
  app.add_option("--ball-source", source, "truth | perception");
  app.add_option("--lcm-url", url, "LCM URL (default: LCM's)");
  app.add_option("--contact", contact, "windows (finite finger speed) | instant (the seed's model); default: the configuration's");
  app.add_option("--balls", balls, "pattern balls (0: the configuration's)")->check(CLI::Range(0, 16));
  app.add_option("--apex", apex, "[m] pattern apex above the throw point")->check(juggler::cli::non_negative_finite());
  app.add_option("--dwell", dwell, "[s] pattern dwell")->check(juggler::cli::non_negative_finite());
  app.add_option("--duration", duration, "[s] wall time to run (0: forever)")->check(juggler::cli::non_negative_finite());
  app.add_flag("--launch", launch, "ask the simulator to launch the first ball once at the catch configuration");
  app.add_flag("--lockstep-ack", ack, "answer every IIWA_STATUS with LOCKSTEP_ACK (participant 'planner')");
  CLI11_PARSE(app, argc, argv);
  try {
    PlannerConfig cfg;
    ProcessConfig pc;
    load_planner_config(config, nullptr, &pc);
    if (!robot.empty()) pc.robot = robot;
    if (!profile.empty()) pc.profile = profile;
    if (!source.empty()) pc.ball_source = source;
    if (!url.empty()) pc.lcm_url = url;
    if (pc.ball_source != "truth" && pc.ball_source != "perception")
      throw std::invalid_argument("--ball-source must be truth or perception");
    load_planner_config(config, &cfg, nullptr, pc.profile);
    apply_contact_flag(&cfg, contact);
    if (balls > 0) cfg.pattern.balls = balls;
    if (apex > 0) cfg.pattern.apex_m = apex;
    if (dwell > 0) cfg.pattern.dwell_s = dwell;
    pc.launch_first_ball = pc.launch_first_ball || launch;
    const auto desc = load_robot(pc.robot, pc.profile);
    lcm::LCM lcm(pc.lcm_url);
    if (!lcm.good()) throw std::runtime_error("LCM not available (" + pc.lcm_url + "); a multicast route may be missing");
    juggler::planner::run_node(lcm, desc, cfg, pc, {ack, duration});
  } catch (const std::exception& e) {
    spdlog::error("juggler-planner: {}", e.what());
    return 1;
  }
  return 0;
}

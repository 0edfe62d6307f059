// juggler-controller: the hard-real-time torque streaming daemon. See docs/controller.md.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "daemon/common/realtime.hpp"
#include "daemon/controller/controller_node.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-controller: streams IIWA_COMMAND (positions + torque overlay) from PLAN splines"};
  std::string config_path, robot, profile, lcm_url, lockstep_url, rt = "ignore";
  app.add_option("--config", config_path, "controller config (default configs/controller.yaml)");
  app.add_option("--robot", robot, "robot: iiwa7 | iiwa14 | path to a robot .yaml (overrides the config)");
  app.add_option("--profile", profile, "limit profile: manufacturer | seed (overrides the config)");
  app.add_option("--lcm-url", lcm_url, "LCM URL (overrides the config)");
  double gripper_loop_ms = -1;
  app.add_option("--gripper-loop-ms", gripper_loop_ms,
                 "the cell's WSG driver loop period in ms, 0: none (overrides gripper.driver_loop_ms; "
                 "commands go out half of it early)")
      ->check(CLI::Range(0.0, 1000.0));
  bool lockstep = false, realtime = false;
  app.add_flag("--lockstep", lockstep, "the simulator runs in lockstep: no wall-clock stale-status watchdog");
  app.add_option("--lockstep-lcm-url", lockstep_url,
                 "the lab bus for LOCKSTEP_ACK, joined only with --lockstep (default: the robot bus)");
  app.add_flag("--realtime", realtime,
               "statuses at the robot's rate (the default): the stale-status watchdog is on");
  app.add_option("--rt", rt, "real-time settings: enforce (fail if not obtained) | ignore")
      ->check(CLI::IsMember({"enforce", "ignore"}));
  CLI11_PARSE(app, argc, argv);
  try {
    auto config = juggler::controller::load_controller_config_file(config_path);
    if (!robot.empty()) config.robot = robot;
    if (!profile.empty()) config.profile = profile;
    if (!lcm_url.empty()) config.lcm_url = lcm_url;
    if (gripper_loop_ms >= 0) config.gripper.driver_loop_ms = gripper_loop_ms;
    if (lockstep && realtime) throw std::invalid_argument("--lockstep and --realtime exclude each other");
    config.lockstep = lockstep;
    config.lockstep_lcm_url = lockstep_url;
    const auto description = juggler::load_robot(config.robot, config.profile);
    // The loop's real-time set-up comes before the node opens LCM: LCM's udpm provider reads the socket on a
    // thread of its own, created with the node's subscriptions, which inherits this thread's policy,
    // priority and CPU. Set up afterwards, that thread would stay SCHED_OTHER: every status would wait for
    // the ordinary scheduler before the loop saw it. It gets one priority below the loop, so that the loop,
    // woken for each message, runs before that thread reads the next (after a stall it would otherwise read
    // the whole backlog first, past the end of LCM's queue, and the loop could not tell backlog from live).
    juggler::RealtimeRequest req;
    req.priority = config.rt_priority;
    req.cpu = config.rt_cpu;
    req.lock_memory = config.rt_lock_memory;
    req.enforce = rt == "enforce";
    const auto got = juggler::apply_realtime(req);
    const auto node_ptr = [&] {
      const juggler::ThreadPriorityBelow below(1);  // for the threads the node starts (LCM's)
      return std::make_unique<juggler::controller::ControllerNode>(config, description);
    }();
    auto& node = *node_ptr;
    node.start_intake();  // SCHED_FIFO priority - 20 if permitted, on any CPU
    std::cout << "juggler-controller: " << got.line << std::endl;
    std::cout << "juggler-controller: " << description.model << ", profile " << description.profile.name
              << ", gravity "
              << (config.robot_compensates_gravity ? "compensated by the robot" : "in the overlay")
              << ", period " << config.period_us << " us, gripper commands "
              << config.gripper.command_lead_ms() << " ms early; waiting for IIWA_STATUS" << std::endl;
    std::cout << "juggler-controller: subscribes";
    for (const auto& c : node.channels()) std::cout << ' ' << c;
    std::cout << std::endl;
    for (const auto& f : node.receive_filters()) std::cout << "juggler-controller: " << f << std::endl;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    return node.run(g_stop);
  } catch (const std::exception& e) {
    std::cerr << "juggler-controller: " << e.what() << std::endl;
    return 1;
  }
}

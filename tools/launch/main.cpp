// juggler-launch SCENARIO: start and supervise the processes of a scenario.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

#include "tools/launch/bus_guard.hpp"
#include "tools/launch/scenario.hpp"
#include "tools/launch/sim_clock.hpp"
#include "tools/launch/supervisor.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Start the simulator, controller, planner and perception of a scenario as supervised processes.\n"
      "Output lines are prefixed with the process name; Ctrl-C stops them all."};
  std::string scenario, lcm_url, lab_url, camera_url;
  double max_wall_s = 0;
  bool dry_run = false;
  app.add_option("scenario", scenario, "scenario name (configs/scenarios/NAME.yaml) or path")->required();
  app.add_option("--max-wall-s", max_wall_s, "stop with a failure after this much wall time (0: none)");
  app.add_flag("--dry-run", dry_run, "print the command lines and exit");
  app.add_option("--lcm-url", lcm_url,
                 "LCM URL of the robot bus (default: $LCM_DEFAULT_URL, else a private port of its own)");
  app.add_option("--lab-lcm-url", lab_url,
                 "LCM URL of the lab bus (default: $JUGGLER_LAB_LCM_URL, else the robot bus's port + 1)");
  app.add_option(
      "--camera-lcm-url", camera_url,
      "LCM URL of the cameras' images (default: $JUGGLER_CAMERA_LCM_URL, else the robot bus's port + 2)");
  CLI11_PARSE(app, argc, argv);
  try {
    lcm_url = juggler::launch::choose_lcm_url(lcm_url);
    lab_url = juggler::launch::choose_lab_url(lab_url, lcm_url);
    camera_url = juggler::launch::choose_camera_url(camera_url, lcm_url);
    auto s = juggler::launch::load_scenario(scenario);
    if (dry_run) {
      for (const auto& p : s.processes) {
        std::printf("%s:", p.name.c_str());
        for (const auto& a : p.argv) std::printf(" %s", a.c_str());
        std::printf("\n");
      }
      return 0;
    }
    juggler::launch::require_quiet_buses({lcm_url, lab_url, camera_url});
    std::printf("launch: robot bus %s (tools/juggler spy --lcm-url '%s'), lab bus %s, cameras %s\n",
                lcm_url.c_str(), lcm_url.c_str(), lab_url.c_str(), camera_url.c_str());
    std::fflush(stdout);
    const juggler::launch::FaultClock clock(s.lcm_url, !s.faults.empty());
    juggler::launch::Supervisor sup(s.processes, s.faults, juggler::launch::self_dir(),
                                    [&clock] { return clock.seconds(); });
    const auto out = sup.run(max_wall_s);
    for (const auto& f : out.faults) std::printf("launch: fault: %s\n", f.text.c_str());
    if (out.exit_code == 1)
      std::fprintf(stderr, "launch: process '%s' failed: %s\n", out.failed_process.c_str(),
                   out.reason.c_str());
    return out.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "launch: %s\n", e.what());
    return 2;
  }
}

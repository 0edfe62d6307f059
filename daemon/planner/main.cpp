// juggler-planner: plans the arm's juggling motion on the LCM bus (planner_node.cpp). This main reads the
// options and the configuration (planner_options.cpp), opens LCM and runs the node.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "daemon/planner/planner_options.hpp"

using namespace juggler::planner;

int main(int argc, char** argv) {
  CLI::App app{"juggler-planner: the juggling planner (PLAN, PLANNER_STATUS)"};
  PlannerFlags flags;
  add_planner_options(app, &flags);
  CLI11_PARSE(app, argc, argv);
  try {
    const auto s = resolve_planner_setup(flags);
    lcm::LCM lcm(s.pc.lcm_url);
    if (!lcm.good())
      throw std::runtime_error("LCM not available (" + s.pc.lcm_url + "); a multicast route may be missing");
    run_node(lcm, s.robot, s.cfg, s.pc, s.opt);
  } catch (const std::exception& e) {
    spdlog::error("juggler-planner: {}", e.what());
    return 1;
  }
  return 0;
}

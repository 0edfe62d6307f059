// juggler-feasibility-map (tools/juggler feasibility --map): the highest apex for 1..4 balls over gripper
// closing time x arm acceleration limits, with the binding limit, as a table (or --json) and a PNG heat map.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/planner/planner_config.hpp"
#include "tools/feasibility_map/feasibility_map.hpp"

using namespace juggler;
using namespace juggler::feasibility_map;

int main(int argc, char** argv) {
  CLI::App app{"juggler-feasibility-map: highest apex over gripper closing time x arm acceleration limits"};
  std::string robot = "iiwa7", out, config = planner::default_planner_config();
  bool json = false;
  int max_balls = 4;
  planner::EnvelopeOptions eo;
  eo.dwell_step_s = 0.05;
  app.add_option("--robot", robot, "iiwa7 | iiwa14");
  app.add_option("--config", config, "planner configuration (its windows contact model and postures)");
  app.add_option("--max-balls", max_balls, "1..4")->check(CLI::Range(1, 4));
  app.add_option("--apex-step", eo.apex_step_m, "[m] apex grid step");
  app.add_option("--dwell-step", eo.dwell_step_s, "[s] dwell grid step");
  app.add_option("--png", out, "heat map (default: feasibility-map-ROBOT.png)");
  app.add_flag("--json", json, "one JSON object on stdout");
  CLI11_PARSE(app, argc, argv);
  if (out.empty()) out = "feasibility-map-" + robot + ".png";
  try {
    planner::PlannerConfig cfg;
    load_planner_config(config, &cfg, nullptr, "manufacturer");
    planner::set_contact_model(&cfg, planner::ContactModel::Windows);
    cfg.traj.nlopt_max_time_s = 0.5;  // offline, as juggler-feasibility
    Grid grid = default_grid(load_robot(robot), cfg);
    grid.max_balls = max_balls;
    const auto t0 = std::chrono::steady_clock::now();
    const auto cells = compute_map(robot, grid, cfg, eo);
    const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const cv::Mat img = draw_map("What a cell needs: " + load_robot(robot).model +
                                     ", windows contact, one-hand patterns (juggler-feasibility-map)",
                                 grid, cells);
    if (!cv::imwrite(out, img)) throw std::runtime_error("cannot write " + out);
    nlohmann::json j{
        {"robot", robot}, {"png", out}, {"search_s", took_s}, {"cells", nlohmann::json::array()}};
    for (const auto& c : cells)
      for (const auto& e : c.patterns)
        j["cells"].push_back({{"arm", grid.arms[c.arm].label},
                              {"closing_ms", 1e3 * grid.grippers[c.gripper].closing_s},
                              {"balls", e.balls},
                              {"exists", e.exists},
                              {"apex_m", e.apex_m},
                              {"beat_s", e.beat_s},
                              {"dwell_s", e.dwell_s},
                              {"binding", e.binding},
                              {"blocked_by", e.blocked_by}});
    if (json) {
      std::cout << j.dump() << std::endl;
      return 0;
    }
    std::printf("%-16s %-18s %-6s %-8s %-24s %s\n", "arm", "gripper closing", "balls", "apex_m", "binding",
                "blocked above by");
    for (const auto& c : cells)
      for (const auto& e : c.patterns)
        std::printf("%-16s %-18s %-6d %-8s %-24s %s\n", grid.arms[c.arm].label.c_str(),
                    grid.grippers[c.gripper].label.c_str(), e.balls,
                    e.exists ? std::to_string(e.apex_m).substr(0, 4).c_str() : "none", e.binding.c_str(),
                    e.blocked_by.c_str());
    std::printf("map: %s (search %.0f s)\n", out.c_str(), took_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-feasibility-map: %s\n", e.what());
    return 1;
  }
  return 0;
}

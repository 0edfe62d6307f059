// juggler-bench-juggling: runs every juggling scenario through juggler-run and prints the table of issue 7.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "supervisor.hpp"

namespace {


struct Row {
  std::string scenario;
  int target;  //!< consecutive catches wanted (full length)
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run the juggling scenarios and print catches, drops, errors and timing (issue 7's table)."};
  bool json = false, short_runs = false;
  double seconds = 0;
  std::vector<std::string> only;
  std::string out_root = "runs/bench";
  app.add_flag("--json", json, "print one JSON object");
  app.add_flag("--short", short_runs, "20 s of simulated time per scenario (as CI)");
  app.add_option("--seconds", seconds, "simulated seconds per scenario (overrides --short)");
  app.add_option("--only", only, "scenario names to run");
  app.add_option("--out", out_root, "folder for the runs");
  CLI11_PARSE(app, argc, argv);
  const std::vector<Row> rows = {
      {"one_ball_0p2", 500},  {"one_ball_0p5", 500},     {"one_ball_max", 500},     {"seed_one_ball_0p75", 100},
      {"seed_one_ball_2m", 100}, {"two_balls", 300},     {"three_balls", 200},      {"four_balls", 100},
      {"perception_one_ball", 200}, {"perception_three_balls", 100}, {"realtime_one_ball", 100}};
  if (short_runs && seconds <= 0) seconds = 20;
  nlohmann::json all = nlohmann::json::array();
  for (const auto& r : rows) {
    if (!only.empty() && std::find(only.begin(), only.end(), r.scenario) == only.end()) continue;
    const std::string out = out_root + "/" + r.scenario;
    std::string cmd = "'" + juggler::launch::self_dir() + "/juggler-run' " + r.scenario + " --no-plot --out '" + out + "'";
    if (seconds > 0) cmd += " --seconds " + std::to_string(seconds);
    cmd += " > '" + out + ".log' 2>&1";
    if (std::system(("mkdir -p '" + out_root + "'").c_str()) != 0) return 2;
    if (!json) std::fprintf(stderr, "bench juggling: %s ...\n", r.scenario.c_str());
    const int rc = std::system(cmd.c_str());
    nlohmann::json j;
    std::ifstream in(out + "/summary.json");
    if (in) {
      in >> j;
    } else {
      j = {{"scenario", r.scenario}, {"error", "no summary (see " + out + ".log)"}};
    }
    j["target_consecutive_catches"] = r.target;
    j["exit_code"] = rc;
    all.push_back(j);
  }
  if (json) {
    std::cout << nlohmann::json{{"bench", "juggling"}, {"runs", all}}.dump(2) << "\n";
    return 0;
  }
  std::printf("%-24s %-6s %-13s %5s %7s %6s %8s %9s %9s %7s %8s %s\n", "scenario", "balls", "profile", "sim_s",
              "catches", "drops", "max_row", "catch_mm", "viol", "ctl_p99", "solve99", "ok");
  for (const auto& j : all) {
    if (j.contains("error")) {
      std::printf("%-24s %s\n", j["scenario"].get<std::string>().c_str(), j["error"].get<std::string>().c_str());
      continue;
    }
    long viol = 0;
    for (auto& [k, v] : j["limit_violations"].items()) viol += v.get<long>();
    std::printf("%-24s %-6d %-13s %5.0f %7d %6d %8d %9.1f %9ld %7.0f %8.2f %s\n",
                j["scenario"].get<std::string>().c_str(), j["balls"].get<int>(),
                j["profile"].get<std::string>().c_str(), j["duration_s"].get<double>(), j["catches"].get<int>(),
                j["drops"].get<int>(), j["max_consecutive_catches"].get<int>(),
                j["catch_position_error_rms_mm"].get<double>(), viol,
                j["controller"]["period_us_p99"].get<double>(), j["planner"]["solve_ms_p99"].get<double>(),
                j["ok"].get<bool>() ? "yes" : "no");
  }
  return 0;
}

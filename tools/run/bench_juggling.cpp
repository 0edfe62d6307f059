// juggler-bench-juggling: runs every juggling scenario through juggler-run and prints the juggling table.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "daemon/common/subprocess.hpp"
#include "tools/launch/supervisor.hpp"

namespace {

struct Row {
  std::string scenario;
  int target;  //!< consecutive catches wanted (full length)
  //! [s] simulated time of the full-length run: the target at the pattern's beat plus the start (one ball
  //! 0.85 s, two balls 0.43 s; two balls get 40 % more, as a run is one drop from short); 0: the scenario's
  //! own duration (patterns the envelope has not: they only report why)
  double full_s = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run the juggling scenarios and print catches, drops, errors and timing."};
  bool json = false, short_runs = false, faults = false, soak = false;
  double seconds = 0;
  std::vector<std::string> only;
  std::string out_root = "runs/bench";
  app.add_flag("--json", json, "print one JSON object");
  app.add_flag("--short", short_runs,
               "20 s of simulated time per scenario (as CI; default: long enough for each target)");
  app.add_option("--seconds", seconds, "simulated seconds per scenario (overrides --short)");
  app.add_option("--only", only, "scenario names to run");
  app.add_option("--out", out_root, "folder for the runs");
  app.add_flag("--faults", faults,
               "also the fault scenarios (configs/scenarios/fault_*.yaml): survived or not, why");
  app.add_flag("--soak", soak,
               "also soak_one_ball (30 min simulated unless --seconds): memory growth per process");
  CLI11_PARSE(app, argc, argv);
  const std::vector<Row> rows = {{"one_ball_0p2", 500, 460},
                                 {"one_ball_0p5", 500},
                                 {"one_ball_max", 500, 460},
                                 {"datasheet_one_ball", 500, 460},
                                 {"seed_one_ball_0p2", 100, 130},
                                 {"seed_one_ball_0p75", 100},
                                 {"seed_one_ball_2m", 100},
                                 {"two_balls", 300, 180},
                                 {"demo_seed", 100, 90},
                                 {"three_balls", 200},
                                 {"four_balls", 100},
                                 {"perception_one_ball", 200, 190},
                                 {"perception_two_balls", 100, 50},
                                 {"perception_three_balls", 100},
                                 {"realtime_one_ball", 100, 100},
                                 // the robot side against the emulated drake-iiwa-driver (TorqueOnly 1 ms,
                                 // Torque 5 ms) and drake-schunk-driver
                                 {"cell_torque_only", 200, 200},
                                 {"cell_torque_only_two_balls_wsg5", 200, 130},
                                 {"cell_torque", 100, 100}};
  std::vector<Row> all_rows = rows;
  if (faults)
    for (const char* f :
         {"fault_release_perturbed", "fault_ball_noise", "fault_packet_drops", "fault_planner_kill",
          "fault_perception_restart", "fault_controller_kill", "fault_controller_stall", "fault_malformed"})
      all_rows.push_back({f, 0});
  if (soak) all_rows.push_back({"soak_one_ball", 0});
  if (short_runs && seconds <= 0) seconds = 20;
  nlohmann::json all = nlohmann::json::array();
  for (const auto& r : all_rows) {
    if (!only.empty() && std::find(only.begin(), only.end(), r.scenario) == only.end()) continue;
    const std::string out = out_root + "/" + r.scenario;
    std::vector<std::string> cmd = {juggler::launch::self_dir() + "/juggler-run", r.scenario, "--no-plot",
                                    "--out", out};
    // Fault scenarios keep their own duration (their faults are timed within it); --seconds shortens the
    // soak.
    const double run_s = seconds > 0 ? seconds : r.full_s;
    if (run_s > 0 && r.scenario.rfind("fault_", 0) != 0) {
      cmd.push_back("--seconds");
      cmd.push_back(std::to_string(run_s));
    }
    std::error_code ec;
    std::filesystem::create_directories(out_root, ec);
    if (ec) {
      std::fprintf(stderr, "bench juggling: cannot create %s: %s\n", out_root.c_str(), ec.message().c_str());
      return 2;
    }
    if (!json) std::fprintf(stderr, "bench juggling: %s ...\n", r.scenario.c_str());
    const int rc = juggler::proc::run(cmd, {out + ".log"}, {}, true);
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
  // ctl_p99: the controller's period p99 [us] in real time; in lockstep the period is the simulation's pace,
  // not the controller's timing, and is left out. rel_pct: release velocity error RMS [%]. envelope: why the
  // run's pattern is outside the feasibility envelope (summary.json "envelope"), when it is.
  std::printf("%-24s %-6s %-20s %5s %7s %6s %8s %9s %8s %9s %7s %8s %-3s %s\n", "scenario", "balls",
              "profile/gripper", "sim_s", "catches", "drops", "max_row", "catch_mm", "rel_pct", "viol",
              "ctl_p99", "solve99", "ok", "envelope");
  // a number right-aligned in `width` columns, or "-" when there is none (nothing scored, or lockstep)
  auto cell = [](const nlohmann::json& v, int width, int decimals) {
    char buf[32];
    if (v.is_number())
      std::snprintf(buf, sizeof buf, "%*.*f", width, decimals, v.get<double>());
    else
      std::snprintf(buf, sizeof buf, "%*s", width, "-");
    return std::string(buf);
  };
  for (const auto& j : all) {
    if (j.contains("faults") && !j["faults"]["list"].empty()) continue;  // the fault table below
    if (j.contains("error")) {
      std::printf("%-24s %s\n", j["scenario"].get<std::string>().c_str(),
                  j["error"].get<std::string>().c_str());
      continue;
    }
    long viol = 0;
    for (auto& [k, v] : j["limit_violations"].items()) viol += v.get<long>();
    const bool realtime = j["mode"] == "realtime";
    const auto& env = j["envelope"];
    const std::string outside =
        env.is_object() && env.contains("height_feasible") && !env["height_feasible"].get<bool>()
            ? "outside: " + env["why"].get<std::string>()
            : "";
    const std::string limits =
        j["profile"].get<std::string>() + "/" + j.value("gripper", std::string("wsg50"));
    std::printf("%-24s %-6d %-20s %5.0f %7d %6d %8d %s %s %9ld %s %8.2f %-3s %s\n",
                j["scenario"].get<std::string>().c_str(), j["balls"].get<int>(), limits.c_str(),
                j["duration_s"].get<double>(), j["catches"].get<int>(), j["drops"].get<int>(),
                j["max_consecutive_catches"].get<int>(), cell(j["catch_position_error_rms_mm"], 9, 1).c_str(),
                cell(j["release_velocity_error_rms_pct"], 8, 2).c_str(), viol,
                cell(realtime ? j["controller"]["period_us_p99"] : nlohmann::json(), 7, 0).c_str(),
                j["planner"]["solve_ms_p99"].get<double>(), j["ok"].get<bool>() ? "yes" : "no",
                outside.c_str());
  }
  bool header = false;
  for (const auto& j : all) {
    if (j.contains("error") || j["faults"]["list"].empty()) continue;
    if (!header) std::printf("\n%-26s %-18s %-9s %s\n", "fault scenario", "kind", "survived", "why");
    header = true;
    for (const auto& f : j["faults"]["list"])
      std::printf("%-26s %-18s %-9s %s\n", j["scenario"].get<std::string>().c_str(),
                  f["kind"].get<std::string>().c_str(), f["survived"].get<bool>() ? "yes" : "NO",
                  f["reason"].get<std::string>().c_str());
  }
  header = false;
  for (const auto& j : all) {
    if (j.contains("error") || !j.contains("memory") || j["memory"]["max_growth_mb"].is_null()) continue;
    if (!header)
      std::printf("\n%-16s %-12s %9s %9s %9s %11s %13s %10s\n", "memory", "process", "start_MB", "max_MB",
                  "end_MB", "growth_MB", "after_warm_MB", "MB_per_h");
    header = true;
    for (const auto& [name, m] : j["memory"]["processes"].items())
      std::printf("%-16s %-12s %9.2f %9.2f %9.2f %+11.2f %+13.2f %+10.2f\n",
                  j["scenario"].get<std::string>().c_str(), name.c_str(), m["start_mb"].get<double>(),
                  m["max_mb"].get<double>(), m["end_mb"].get<double>(), m["growth_mb"].get<double>(),
                  m["growth_after_warmup_mb"].get<double>(), m["trend_mb_per_h"].get<double>());
  }
  return 0;
}

// juggler-run SCENARIO: launch the process graph of a scenario, record the bus, summarise the run.
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "daemon/common/cli_checks.hpp"
#include "daemon/common/subprocess.hpp"
#include "tools/launch/bus_guard.hpp"
#include "tools/launch/scenario.hpp"
#include "tools/launch/sim_clock.hpp"
#include "tools/launch/supervisor.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/run/envelope.hpp"
#include "tools/run/faults.hpp"
#include "tools/run/summary.hpp"

namespace {

constexpr double kMemoryPeriodS = 1.0;  // [s] wall time between RSS samples of the children

std::string timestamp() {
  char buf[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::gmtime(&t));
  return buf;
}

//! `x` with `decimals` digits after the point.
std::string fixed(double x, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

//! Writes `text` to `path` through a temporary file and a rename, so that a reader never sees half a file;
//! throws naming the path when the disk refuses (full, read-only).
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + path + " (disk full or not writable)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

// juggler-run --score RUN_DIR: the run's logs scored again with today's scorers (no fault marks: the
// supervisor's outcome is not in the logs), with the robot and profile the run's summary.json names.
int score_recorded_run(const std::string& dir) {
  try {
    std::ifstream in(dir + "/summary.json");
    if (!in) throw std::runtime_error("no " + dir + "/summary.json (the robot and profile of the run)");
    const auto was = nlohmann::json::parse(in);
    for (const char* k : {"robot", "profile"})
      if (!was.contains(k) || !was[k].is_string()) throw std::runtime_error(dir + "/summary.json: no " + k);
    const auto robot =
        juggler::load_robot(was["robot"].get<std::string>(), was["profile"].get<std::string>());
    const auto sum = juggler::run::summarize_log(dir + "/run.lcmlog", robot);
    auto j = juggler::run::to_json(sum);
    for (const char* k : {"scenario", "robot", "profile", "balls", "mode", "ball_source", "seed"})
      if (was.contains(k)) j[k] = was[k];
    std::printf("%s\n", j.dump(2).c_str());
    return sum.log_error.empty() ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run --score: %s\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run a juggling scenario: launch the processes, record the bus, print and write a summary."};
  std::string scenario_name, out_dir, lcm_url, lab_url, camera_url;
  bool lockstep = false, realtime = false, plot = true;
  double seconds = 0, max_wall_s = 0;
  int min_catches = -1;
  std::string score_dir;
  auto* scenario_opt =
      app.add_option("scenario", scenario_name, "scenario name (configs/scenarios/NAME.yaml) or path");
  app.add_option(
         "--score", score_dir,
         "run nothing: score the recorded run in this folder again (its logs and summary.json's robot and "
         "profile) and print the summary as JSON")
      ->excludes(scenario_opt);
  app.add_flag("--lockstep", lockstep, "advance simulated time only as the processes answer (reproducible)");
  app.add_flag("--realtime", realtime, "pace the simulator to the wall clock");
  app.add_option("--seconds", seconds, "simulated duration [s] (default: the scenario's)")
      ->check(juggler::cli::non_negative_finite());
  app.add_option("--out", out_dir, "output folder (default runs/<scenario>-<time>)");
  app.add_option("--max-wall-s", max_wall_s,
                 "fail when the run takes longer than this (0: 10x duration + 60 s)")
      ->check(juggler::cli::non_negative_finite());
  app.add_option("--min-catches", min_catches,
                 "ok needs at least this many consecutive catches (default: scenario target)");
  app.add_flag("!--no-plot", plot, "do not make the PNG figures");
  app.add_option("--lcm-url", lcm_url,
                 "LCM URL of the robot bus (default: $LCM_DEFAULT_URL, else a private port of its own)");
  app.add_option(
      "--lab-lcm-url", lab_url,
      "LCM URL of the lab bus, the simulation's own channels (default: $JUGGLER_LAB_LCM_URL, else the "
      "robot bus's port + 1)");
  app.add_option(
      "--camera-lcm-url", camera_url,
      "LCM URL of the cameras' images (default: $JUGGLER_CAMERA_LCM_URL, else the robot bus's port + 2)");
  CLI11_PARSE(app, argc, argv);
  if (!score_dir.empty()) return score_recorded_run(score_dir);
  if (scenario_name.empty()) {
    std::fprintf(stderr, "run: a scenario is required (or --score RUN_DIR)\n");
    return 2;
  }
  if (lockstep && realtime) {
    std::fprintf(stderr, "run: --lockstep and --realtime exclude each other\n");
    return 2;
  }
  try {
    // ${lcm_url}, and what the children inherit
    lcm_url = juggler::launch::choose_lcm_url(lcm_url);
    lab_url = juggler::launch::choose_lab_url(lab_url, lcm_url);
    camera_url = juggler::launch::choose_camera_url(camera_url, lcm_url);
    auto scen0 = juggler::launch::load_scenario(scenario_name);
    if (out_dir.empty()) out_dir = "runs/" + scen0.name + "-" + timestamp();
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec || !std::filesystem::is_directory(out_dir))
      throw std::runtime_error("cannot create the output folder " + out_dir +
                               (ec ? ": " + ec.message() : ""));
    juggler::launch::require_quiet_buses({lcm_url, lab_url, camera_url});
    write_atomically(out_dir + "/lcm_url",
                     lcm_url + "\n");  // what spy, lcm-spy and record read from the folder
    write_atomically(out_dir + "/lab_lcm_url", lab_url + "\n");
    write_atomically(out_dir + "/camera_lcm_url", camera_url + "\n");
    auto scen = juggler::launch::load_scenario(scenario_name, out_dir);
    // Overrides: rebuild the scenario's variables through a small override file.
    if (lockstep || realtime || seconds > 0) {
      const std::string over = out_dir + "/scenario.yaml";
      std::string base = juggler::launch::scenario_file(scenario_name);
      if (base[0] != '/') {
        char cwd[4096];
        base = std::string(getcwd(cwd, sizeof cwd)) + "/" + base;
      }
      std::ofstream(over) << "include: " << base << "\n"
                          << (lockstep   ? "mode: lockstep\n"
                              : realtime ? "mode: realtime\n"
                                         : "")
                          << (seconds > 0 ? "duration_s: " + std::to_string(seconds) + "\n" : "");
      scen = juggler::launch::load_scenario(over, out_dir);
    }
    std::ofstream(out_dir + "/scenario_merged.yaml") << scen.text;
    const std::string log = out_dir + "/run.lcmlog";
    auto procs = scen.processes;
    // One recorder a bus, first in the list: the robot bus into the log, the lab bus and (perception in the
    // loop) the camera port each into a log beside it, when they have URLs of their own; the log tools read
    // them together.
    auto recorder = [](const char* name, const std::string& url, const std::string& path) {
      juggler::launch::ProcessSpec rec;
      rec.name = name;
      rec.argv = {juggler::launch::self_dir() + "/juggler-logger", "-q", "--lcm-url", url, path};
      return rec;
    };
    std::vector<juggler::launch::ProcessSpec> recorders = {recorder("record", scen.lcm_url, log)};
    if (scen.lab_url != scen.lcm_url)
      recorders.push_back(recorder("record-lab", scen.lab_url, juggler::lcmtypes::lab_log_path(log)));
    if (scen.ball_source == "perception" && scen.camera_url != scen.lcm_url &&
        scen.camera_url != scen.lab_url)
      recorders.push_back(
          recorder("record-cameras", scen.camera_url, juggler::lcmtypes::camera_log_path(log)));
    procs.insert(procs.begin(), recorders.begin(), recorders.end());
    {  // each process's command line as run: what a replay of one process reads (juggler-replay-planner
       // --run)
      nlohmann::json cmds = nlohmann::json::object();
      for (const auto& p : procs) cmds[p.name] = p.argv;
      write_atomically(out_dir + "/commands.json", cmds.dump(1) + "\n");
    }
    if (max_wall_s <= 0) max_wall_s = 10 * scen.duration_s + 60;
    std::printf("run: %s (%s, %s profile, %d ball%s, %s, %.1f s simulated) -> %s\n", scen.name.c_str(),
                scen.robot.c_str(), scen.profile.c_str(), scen.balls, scen.balls > 1 ? "s" : "",
                scen.mode.c_str(), scen.duration_s, out_dir.c_str());
    std::printf("run: LCM robot bus %s, lab bus %s, cameras %s\n", scen.lcm_url.c_str(), scen.lab_url.c_str(),
                scen.camera_url.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    juggler::launch::Outcome outcome;
    {
      const juggler::launch::FaultClock clock(scen.lcm_url, !scen.faults.empty());
      juggler::launch::Supervisor sup(procs, scen.faults, juggler::launch::self_dir(),
                                      [&clock] { return clock.seconds(); });
      outcome = sup.run(max_wall_s, kMemoryPeriodS);
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const auto robot = juggler::load_robot(scen.robot, scen.profile);
    const auto sum = juggler::run::summarize_log(log, robot, juggler::run::fault_marks(outcome, scen.faults));
    auto j = juggler::run::to_json(sum);
    if (min_catches < 0) min_catches = 1;
    long violations = 0;
    for (const auto& [k, v] : sum.limit_violations) violations += v;
    bool survived = true, memory_ok = true;
    j["faults"] = juggler::run::faults_json(scen, outcome, sum, &survived);
    j["memory"] = juggler::run::memory_json(scen, outcome, kMemoryPeriodS, &memory_ok);
    // after the run, so that a real-time run shares its cores with nothing
    try {
      j["envelope"] = juggler::run::envelope_json(scen.robot, scen.balls, scen.height_m, scen.profile,
                                                  scen.gripper, scen.ball_radius_m, scen.contact);
    } catch (const std::exception& e) {
      j["envelope"] = {{"error", e.what()}};
    }
    const bool drops_ok = scen.max_drops < 0 || sum.drops <= scen.max_drops;
    const bool ok = outcome.exit_code == 0 && violations == 0 && sum.max_consecutive_catches >= min_catches &&
                    survived && memory_ok && drops_ok;
    j["scenario"] = scen.name;
    j["robot"] = scen.robot;
    j["profile"] = scen.profile;
    j["gripper"] = scen.gripper;
    j["ball_radius_m"] = scen.ball_radius_m;
    j["balls"] = scen.balls;
    j["mode"] = scen.mode;
    j["ball_source"] = scen.ball_source;
    j["seed"] = scen.seed;
    j["wall_s"] = wall_s;
    j["lcm_url"] = scen.lcm_url;
    j["lab_lcm_url"] = scen.lab_url;
    j["camera_lcm_url"] = scen.camera_url;
    j["min_catches"] = min_catches;
    j["max_drops"] = scen.max_drops >= 0 ? nlohmann::json(scen.max_drops) : nlohmann::json(nullptr);
    j["ok"] = ok;
    write_atomically(out_dir + "/summary.json", j.dump(2) + "\n");
    const std::string plotter = juggler::launch::self_dir() + "/juggler-plot";
    if (plot && access(plotter.c_str(), X_OK) == 0 &&
        juggler::proc::run({plotter, log, "--out", out_dir}, {"/dev/null"}, {"/dev/null"}) != 0)
      std::printf("run: plotting failed (see juggler-plot %s)\n", log.c_str());
    std::printf("\n== %s: %s\n", scen.name.c_str(), ok ? "OK" : "NOT OK");
    std::printf("simulated %.1f s in %.1f s wall; catches %d (max %d in a row), drops %d, releases %d\n",
                sum.duration_s, wall_s, sum.catches, sum.max_consecutive_catches, sum.drops, sum.releases);
    std::printf(
        "catch position error rms %s (%ld catch points); release velocity error rms %s (%ld throws)\n",
        sum.catches_scored ? (fixed(sum.catch_position_error_rms_mm, 1) + " mm").c_str() : "n/a",
        sum.catches_scored,
        sum.releases_scored ? (fixed(sum.release_velocity_error_rms_pct, 2) + " %").c_str() : "n/a",
        sum.releases_scored);
    std::printf("%s\n", j["envelope"].contains("error")
                            ? ("envelope: " + j["envelope"]["error"].get<std::string>()).c_str()
                            : juggler::run::envelope_line(j["envelope"]).c_str());
    std::printf("limit violations: velocity %ld, torque %ld, position %ld\n",
                sum.limit_violations.at("velocity"), sum.limit_violations.at("torque"),
                sum.limit_violations.at("position"));
    {
      const auto& r = j["external_torque"]["max_over_driver_limit"];
      std::printf("external torque max / drake-iiwa-driver's exit limit per joint:");
      for (const auto& x : r) std::printf(" %.2f", x.get<double>());
      std::printf("\n");
    }
    // in lockstep the wall time between statuses is the simulation's pace, not the controller's timing
    std::printf(
        "controller period p50/p99/max %.0f/%.0f/%.0f us%s, missed %ld; planner solve p50/p99 %.2f/%.2f ms, "
        "failures %ld\n",
        sum.period_us_p50, sum.period_us_p99, sum.period_us_max,
        scen.mode == "lockstep" ? " (lockstep: the simulation's pace)" : "", sum.missed_cycles,
        sum.solve_ms_p50, sum.solve_ms_p99, sum.planner_failures);
    if (sum.perception_samples)
      std::printf("perception position error rms %.2f mm over %ld samples\n", sum.perception_position_rms_mm,
                  sum.perception_samples);
    for (const auto& f : j["faults"]["list"])
      std::printf("fault %s: %s: %s\n", f["kind"].get<std::string>().c_str(),
                  f["survived"].get<bool>() ? "survived" : "NOT survived",
                  f["reason"].get<std::string>().c_str());
    for (const auto& [name, m] : j["memory"]["processes"].items())
      std::printf(
          "memory %-12s start %7.1f  max %7.1f  end %7.1f MB; growth %+.2f MB, after warm-up %+.2f MB "
          "(%+.1f MB/h)\n",
          name.c_str(), m["start_mb"].get<double>(), m["max_mb"].get<double>(), m["end_mb"].get<double>(),
          m["growth_mb"].get<double>(), m["growth_after_warmup_mb"].get<double>(),
          m["trend_mb_per_h"].get<double>());
    if (!drops_ok) std::printf("drops: %d, the scenario allows %d\n", sum.drops, scen.max_drops);
    if (!memory_ok)
      std::printf("memory: a process grew more than %.1f MB after the warm-up\n", scen.memory_max_growth_mb);
    if (!outcome.failed_process.empty())
      std::printf("process failure: %s %s\n", outcome.failed_process.c_str(), outcome.reason.c_str());
    std::printf("summary: %s/summary.json\n", out_dir.c_str());
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run: %s\n", e.what());
    return 2;
  }
}

#include "tools/launch/scenario.hpp"

#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "daemon/common/lcm_url.hpp"
#include "daemon/common/robot_description.hpp"
#include "tools/launch/bus_guard.hpp"
#include "tools/launch/supervisor.hpp"  // self_dir

namespace juggler::launch {
namespace {

YAML::Node merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const auto k = kv.first.as<std::string>();
    out[k] = out[k] ? merge(out[k], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

YAML::Node load_with_includes(const std::string& path, int depth) {
  auto node = ConfigNode::load_file(path).yaml();
  if (depth > 4) throw ConfigError(path + ": include: nested too deeply");
  if (node.IsMap() && node["include"]) {
    const std::string dir = path.substr(0, path.find_last_of('/') + 1);
    const auto inc = node["include"].as<std::string>();
    auto base = load_with_includes(inc[0] == '/' ? inc : dir + inc, depth + 1);
    node.remove("include");
    return merge(base, node);
  }
  return node;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

int signal_number(const ConfigNode& n) {
  const auto s = n.as_string();
  if (s == "KILL" || s == "SIGKILL") return SIGKILL;
  if (s == "TERM" || s == "SIGTERM") return SIGTERM;
  if (s == "INT" || s == "SIGINT") return SIGINT;
  if (s == "SEGV" || s == "SIGSEGV") return SIGSEGV;
  n.fail("unknown signal '" + s + "' (KILL, TERM, INT, SEGV)");
}

}  // namespace

std::string scenario_file(const std::string& n) {
  if (n.find('/') != std::string::npos || (n.size() > 5 && n.substr(n.size() - 5) == ".yaml")) return n;
  return config_dir() + "/scenarios/" + n + ".yaml";
}

std::string default_lcm_url() { return lcm_url::default_url(); }

namespace {

// One fault entry of a scenario: its kind and parameters; process-argument kinds edit the processes later.
FaultSpec parse_fault(const ConfigNode& n, Scenario& s) {
  FaultSpec f;
  const bool legacy = n.has("kill");  // {kill: NAME, at_s: T, signal: KILL, restart: true}
  f.kind = legacy ? "kill" : n["kind"].as_string();
  for (const auto& kv : n.yaml()) {
    const auto k = kv.first.as<std::string>();
    if (k == "kind") continue;
    if (kv.second.IsScalar()) {
      f.params[k] = kv.second.as<std::string>();
    } else {
      std::stringstream t;
      t << YAML::Dump(kv.second);
      f.params[k] = t.str();
    }
  }
  auto when = [&] {
    if (n.has("at_s") == n.has("at_sim_s"))
      n.fail("expected one of at_s (wall time) or at_sim_s (simulated time)");
    if (n.has("at_s"))
      f.at_s = n["at_s"].as_double();
    else
      f.at_sim_s = n["at_sim_s"].as_double();
    if (f.at_s < 0 || (n.has("at_sim_s") && f.at_sim_s < 0)) n.fail("a fault time must be >= 0");
  };
  if (legacy || f.kind == "kill" || f.kind == "restart") {
    const bool restart_kind = f.kind == "restart";
    if (legacy)
      n.check_keys({"kill", "at_s", "at_sim_s", "signal", "restart"});
    else if (restart_kind)
      n.check_keys({"kind", "process", "at_s", "at_sim_s", "signal"});
    else
      n.check_keys({"kind", "process", "at_s", "at_sim_s", "signal", "restart"});
    f.action = FaultSpec::Action::kSignal;
    f.process = (legacy ? n["kill"] : n["process"]).as_string();
    f.signal = n.has("signal") ? signal_number(n["signal"]) : restart_kind ? SIGTERM : SIGKILL;
    f.restart = restart_kind || n.get("restart", true);
    when();
  } else if (f.kind == "pause") {
    // a stalled process (swapped out, a debugger, a starved core): SIGSTOP, then SIGCONT `seconds` of wall
    // time later
    n.check_keys({"kind", "process", "at_s", "at_sim_s", "seconds"});
    f.action = FaultSpec::Action::kPause;
    f.process = n["process"].as_string();
    f.pause_s = n["seconds"].as_double();
    if (!(f.pause_s > 0 && f.pause_s <= 60)) n["seconds"].fail("must be in (0, 60] s of wall time");
    when();
  } else if (f.kind == "malformed") {
    n.check_keys({"kind", "at_s", "at_sim_s", "seconds", "rate", "seed", "channels"});
    f.action = FaultSpec::Action::kStart;
    f.process =
        s.processes.empty() ? "inject" : "inject" + std::to_string(s.processes.size() + 1);  // inject2, ...
    when();
    ProcessSpec p;
    p.name = f.process;
    p.deferred = true;
    const double seconds = n.get("seconds", 5.0), rate = n.get("rate", 2000.0);
    if (seconds <= 0 || rate <= 0) n.fail("seconds and rate must be > 0");
    p.argv = {"juggler-inject",
              "--seconds",
              fmt(seconds),
              "--rate",
              fmt(rate),
              "--seed",
              std::to_string(n.get("seed", 1)),
              "--lcm-url",
              s.lcm_url,
              "--lab-lcm-url",
              s.lab_url};
    if (n.has("channels")) {
      p.argv.push_back("--channels");
      p.argv.push_back(n["channels"].as_string());
    }
    s.processes.push_back(p);
  } else if (f.kind == "release_perturbed" || f.kind == "packet_drops" || f.kind == "ball_noise") {
    f.action = FaultSpec::Action::kNone;
    f.process = "sim";
    if (f.kind == "ball_noise") {
      n.check_keys({"kind", "scale"});
      // juggler-sim has no ground-truth noise: ball-state noise is the cameras' depth noise, through
      // perception.
      if (s.ball_source != "perception")
        n.fail("ball_noise needs ball_source: perception (the simulator's ground truth has no noise option)");
      s.noise = n["scale"].as_double();
      if (s.noise <= 0) n["scale"].fail("must be > 0");
    } else {
      const char* key = f.kind == "release_perturbed" ? "sigma" : "fraction";
      n.check_keys({"kind", key});
      const double v = n[key].as_double();
      if (v <= 0 || v > 1) n[key].fail("must be in (0, 1]");
    }
  } else {
    n["kind"].fail("unknown fault kind '" + f.kind +
                   "' (kill, restart, pause, malformed, release_perturbed, packet_drops, ball_noise)");
  }
  return f;
}

}  // namespace

Scenario load_scenario(const std::string& name_or_path, const std::string& out_dir) {
  Scenario s;
  s.file = scenario_file(name_or_path);
  s.lcm_url = default_lcm_url();
  s.lab_url = lab_url_from_environment(s.lcm_url);
  s.camera_url = camera_url_from_environment(s.lcm_url);
  ConfigNode root(load_with_includes(s.file, 0), s.file, "");
  root.check_keys({"name",      "description", "robot",       "profile", "mode",          "ball_source",
                   "balls",     "height_m",    "duration_s",  "seed",    "noise",         "processes",
                   "faults",    "targets",     "planner",     "sim",     "perception",    "memory",
                   "max_drops", "cell",        "wsg_loop_ms", "gripper", "ball_radius_m", "contact"});
  // The name names the run's folder (runs/NAME-TIME): a plain word, never a path or something a shell would
  // read.
  s.name = root.get("name", std::filesystem::path(s.file).stem().string());
  if (s.name.empty() ||
      s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
          std::string::npos ||
      s.name[0] == '.')
    root["name"].fail("'" + s.name +
                      "' may hold only letters, digits, '_', '-' and '.' (and not start with '.')");
  s.robot = root.get("robot", s.robot);
  s.profile = root.get("profile", s.profile);
  s.mode = root.get("mode", s.mode);
  if (s.mode != "lockstep" && s.mode != "realtime") root["mode"].fail("expected lockstep or realtime");
  s.ball_source = root.get("ball_source", s.ball_source);
  if (s.ball_source != "truth" && s.ball_source != "perception")
    root["ball_source"].fail("expected truth or perception");
  s.balls = root.get("balls", s.balls);
  if (s.balls < 1 || s.balls > 4) root["balls"].fail("expected 1 to 4 balls");
  s.height_m = root.get("height_m", s.height_m);
  s.duration_s = root.get("duration_s", s.duration_s);
  s.seed = root.get("seed", s.seed);
  s.noise = root.get("noise", s.noise);
  s.cell = root.get("cell", s.cell);
  if (s.cell != "sim" && s.cell != "torque_only" && s.cell != "torque")
    root["cell"].fail("expected sim, torque_only or torque, found '" + s.cell + "'");
  // The driver cells run drake-schunk-driver (emulated) with this loop period; the sim cell the ideal WSG.
  const double wsg_loop_ms = root.get("wsg_loop_ms", 50.0);
  if (s.cell == "sim" && root.has("wsg_loop_ms"))
    root["wsg_loop_ms"].fail("the sim cell has the ideal WSG, no driver loop");
  if (!(wsg_loop_ms >= 1 && wsg_loop_ms <= 1000)) root["wsg_loop_ms"].fail("expected 1..1000 ms");
  // The gripper profile (configs/robots/wsg50.yaml `profiles`) and the balls' size: the simulator's fingers
  // and balls, and what the planner plans with.
  s.gripper = root.get("gripper", s.gripper);
  try {
    (void)load_robot(s.robot, s.profile);
  } catch (const ConfigError& e) {
    root[root.has("profile") ? "profile" : "robot"].fail(e.what());
  }
  try {
    (void)load_robot(s.robot, s.profile, s.gripper);
  } catch (const ConfigError& e) {
    root["gripper"].fail(e.what());
  }
  if (s.cell != "sim" && s.gripper != "wsg50")
    root["gripper"].fail("the driver cells drive a WSG 50 through its driver: only the wsg50 profile");
  s.contact = root.get("contact", s.contact);
  if (s.contact != "windows" && s.contact != "instant")
    root["contact"].fail("expected windows or instant, found '" + s.contact + "'");
  s.ball_radius_m = root.get("ball_radius_m", s.ball_radius_m);
  if (!(s.ball_radius_m >= 0.005 && s.ball_radius_m <= 0.05))
    root["ball_radius_m"].fail("expected 0.005..0.05 m");
  if (root.has("memory")) {
    const auto m = root["memory"];
    m.check_keys({"max_growth_mb", "warmup_s"});
    s.memory_max_growth_mb = m.get("max_growth_mb", s.memory_max_growth_mb);
    s.memory_warmup_s = m.get("warmup_s", s.memory_warmup_s);
  }
  s.max_drops = root.get("max_drops", s.max_drops);
  std::stringstream text;
  text << root.yaml();
  s.text = text.str();

  // Faults first: ball_noise sets the noise the process arguments use, malformed adds a deferred process.
  std::vector<ProcessSpec> fault_processes;
  if (root.has("faults")) {
    auto f = root["faults"];
    for (std::size_t i = 0; i < f.size(); ++i) s.faults.push_back(parse_fault(f.at(i), s));
    fault_processes.swap(s.processes);
  }

  auto subst = [&](std::string a) {
    const std::pair<const char*, std::string> vars[] = {
        {"${robot}", s.robot},
        {"${profile}", s.profile},
        {"${gripper}", s.gripper},
        {"${contact}", s.contact},
        {"${ball_radius_m}", fmt(s.ball_radius_m)},
        {"${mode}", s.mode},
        {"${balls}", std::to_string(s.balls)},
        {"${height_m}", fmt(s.height_m)},
        {"${duration_s}", fmt(s.duration_s)},
        {"${seed}", std::to_string(s.seed)},
        {"${ball_source}", s.ball_source},
        {"${noise}", fmt(s.noise)},
        {"${out}", out_dir.empty() ? std::string(".") : out_dir},
        {"${config_dir}", config_dir()},
        {"${lcm_url}", s.lcm_url},
        {"${lab_url}", s.lab_url},
        {"${camera_url}", s.camera_url},
        {"${bin_dir}", self_dir()},
        {"${driver}", s.cell == "sim" ? "ideal" : "drake_iiwa_driver"},
        {"${app}", s.cell == "sim" ? "torque_only" : s.cell},
        {"${wsg_driver}", s.cell == "sim" ? "ideal" : "drake_schunk_driver"},
        {"${wsg_loop_ms}", fmt(wsg_loop_ms)},
        {"${gripper_loop_ms}", s.cell == "sim" ? "0" : fmt(wsg_loop_ms)},
        {"${controller_config}",
         s.cell == "sim" ? config_dir() + "/controller.yaml" : config_dir() + "/cells/" + s.cell + ".yaml"}};
    for (const auto& [k, v] : vars)
      for (std::size_t p; (p = a.find(k)) != std::string::npos;) a.replace(p, std::string(k).size(), v);
    return a;
  };

  auto procs = root["processes"];
  for (std::size_t i = 0; i < procs.size(); ++i) {
    auto p = procs.at(i);
    p.check_keys({"name", "cmd", "restart", "max_restarts", "ends_run", "start_delay_s", "enabled", "when"});
    if (!p.get("enabled", true)) continue;
    if (p.has("when")) {  // e.g. when: {ball_source: perception}
      bool ok = true;
      const auto when = p["when"];
      for (const auto& kv : when.yaml()) {
        const auto k = kv.first.as<std::string>(), v = kv.second.as<std::string>();
        if (k == "ball_source")
          ok = ok && s.ball_source == v;
        else if (k == "mode")
          ok = ok && s.mode == v;
        else
          when.fail("unknown condition '" + k + "' (ball_source, mode)");
      }
      if (!ok) continue;
    }
    ProcessSpec ps;
    ps.name = p["name"].as_string();
    auto cmd = p["cmd"];
    if (cmd.size() == 0) cmd.fail("expected a non-empty list of arguments");
    for (std::size_t j = 0; j < cmd.size(); ++j) ps.argv.push_back(subst(cmd.at(j).as_string()));
    try {
      ps.restart = parse_restart(p.get("restart", "never"));
    } catch (const std::invalid_argument& e) {
      p["restart"].fail(e.what());
    }
    ps.max_restarts = p.get("max_restarts", 3);
    ps.ends_run = p.get("ends_run", false);
    ps.start_delay_s = p.get("start_delay_s", 0.0);
    s.processes.push_back(ps);
  }
  for (auto& p : fault_processes) s.processes.push_back(p);

  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    auto& f = s.faults[i];
    ProcessSpec* target = nullptr;
    for (auto& p : s.processes)
      if (p.name == f.process) target = &p;
    const auto node = root["faults"].at(i);
    if (!target) node.fail("no process named '" + f.process + "' in this scenario");
    auto& a = target->argv;
    if (f.kind == "release_perturbed") a.insert(a.end(), {"--release-sigma", f.params.at("sigma")});
    if (f.kind == "packet_drops") a.insert(a.end(), {"--drop-fraction", f.params.at("fraction")});
  }
  return s;
}

}  // namespace juggler::launch

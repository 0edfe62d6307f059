#include "scenario.hpp"

#include <signal.h>

#include <sstream>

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

Scenario load_scenario(const std::string& name_or_path, const std::string& out_dir) {
  Scenario s;
  s.file = scenario_file(name_or_path);
  ConfigNode root(load_with_includes(s.file, 0), s.file, "");
  root.check_keys({"name", "description", "robot", "profile", "mode", "ball_source", "balls", "height_m",
                   "duration_s", "seed", "noise", "processes", "faults", "targets", "planner", "sim", "perception"});
  s.name = root.get("name", s.file);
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
  std::stringstream text;
  text << root.yaml();
  s.text = text.str();

  auto subst = [&](std::string a) {
    const std::pair<const char*, std::string> vars[] = {
        {"${robot}", s.robot},           {"${profile}", s.profile},         {"${mode}", s.mode},
        {"${balls}", std::to_string(s.balls)}, {"${height_m}", fmt(s.height_m)}, {"${duration_s}", fmt(s.duration_s)},
        {"${seed}", std::to_string(s.seed)},   {"${ball_source}", s.ball_source}, {"${noise}", fmt(s.noise)},
        {"${out}", out_dir.empty() ? std::string(".") : out_dir}, {"${config_dir}", config_dir()}};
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
        if (k == "ball_source") ok = ok && s.ball_source == v;
        else if (k == "mode") ok = ok && s.mode == v;
        else when.fail("unknown condition '" + k + "' (ball_source, mode)");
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
  if (root.has("faults")) {
    auto f = root["faults"];
    for (std::size_t i = 0; i < f.size(); ++i) {
      auto n = f.at(i);
      if (!n.has("kill")) continue;  // other fault kinds are handled by the processes themselves
      FaultSpec fs;
      fs.at_s = n["at_s"].as_double();
      fs.process = n["kill"].as_string();
      fs.signal = n.has("signal") ? signal_number(n["signal"]) : SIGKILL;
      fs.restart = n.get("restart", true);
      bool known = false;
      for (const auto& p : s.processes) known = known || p.name == fs.process;
      if (!known) n["kill"].fail("no process named '" + fs.process + "' in this scenario");
      s.faults.push_back(fs);
    }
  }
  return s;
}

}  // namespace juggler::launch

// Scenario files (configs/scenarios/*.yaml): what to run, on which robot, for how long, with which faults.
#pragma once

#include <string>
#include <vector>

#include "config.hpp"
#include "supervisor.hpp"

namespace juggler::launch {

//! A scenario, with its process list expanded (variables substituted).
struct Scenario {
  std::string name;
  std::string file;
  std::string robot = "iiwa7";
  std::string profile = "manufacturer";
  std::string mode = "lockstep";         //!< "lockstep" | "realtime"
  std::string ball_source = "truth";     //!< "truth" | "perception"
  int balls = 1;
  double height_m = 0.5;                 //!< [m] apex above the release point
  double duration_s = 20;                //!< [s] simulated time
  int seed = 1;
  double noise = 0;                      //!< ball-state / depth noise scale (0 = off, 1 = default model)
  std::vector<ProcessSpec> processes;
  std::vector<FaultSpec> faults;
  std::string text;                      //!< the merged YAML, for the run's metadata
};

//! Loads a scenario; `include: other.yaml` merges a base file (the scenario's keys win).
//! Process arguments may use ${robot} ${profile} ${mode} ${balls} ${height_m} ${duration_s} ${seed}
//! ${ball_source} ${noise} ${out}. Throws ConfigError naming the key.
Scenario load_scenario(const std::string& path, const std::string& out_dir = "");

//! configs/scenarios/<name>.yaml for a bare name, else the path itself.
std::string scenario_file(const std::string& name_or_path);

}  // namespace juggler::launch

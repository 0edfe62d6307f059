// Scenario files (configs/scenarios/*.yaml): what to run, on which robot, for how long, with which faults.
#pragma once

#include <string>
#include <vector>

#include "daemon/common/config.hpp"
#include "tools/launch/supervisor.hpp"

namespace juggler::launch {

//! A scenario, with its process list expanded (variables substituted).
struct Scenario {
  std::string name;
  std::string file;
  std::string robot = "iiwa7";
  std::string profile = "manufacturer";
  std::string gripper = "wsg50";  //!< gripper profile (configs/robots/wsg50.yaml `profiles`): ${gripper}
  double ball_radius_m = 0.02;    //!< [m] every ball's radius: ${ball_radius_m}
  //! the planner's contact model: "windows" (finite finger speed) | "instant" (the seed's): ${contact}
  std::string contact = "windows";
  std::string mode = "lockstep";      //!< "lockstep" | "realtime"
  std::string ball_source = "truth";  //!< "truth" | "perception"
  int balls = 1;
  double height_m = 0.5;   //!< [m] apex above the release point
  double duration_s = 20;  //!< [s] simulated time
  int seed = 1;
  double noise = 0;  //!< ball-state / depth noise scale (0 = off, 1 = default model)
  //! The cell the robot side runs in (docs/hardware.md): "sim" (the simulator's ideal FRI client, configs/
  //! controller.yaml), "torque_only" or "torque" (drake-iiwa-driver emulated with that KUKA app, the
  //! controller on configs/cells/<cell>.yaml). Sets ${driver} ${app} ${controller_config}.
  std::string cell = "sim";
  std::vector<ProcessSpec> processes;
  std::vector<FaultSpec> faults;     //!< in the order of the scenario's `faults:` list
  std::string lcm_url;               //!< ${lcm_url}: $LCM_DEFAULT_URL, else LCM's default group
  std::string lab_url;               //!< ${lab_url}: $JUGGLER_LAB_LCM_URL, else the port beside lcm_url
  std::string camera_url;            //!< ${camera_url}: $JUGGLER_CAMERA_LCM_URL, else two ports above lcm_url
  double memory_max_growth_mb = -1;  //!< memory.max_growth_mb: RSS growth allowed after warm-up (< 0: none)
  double memory_warmup_s = 30;       //!< memory.warmup_s: [s] wall time before the growth baseline
  int max_drops = -1;                //!< ok needs at most this many drops (< 0: any), e.g. 0 for the soak
  std::string text;                  //!< the merged YAML, for the run's metadata
};

//! Loads a scenario; `include: other.yaml` merges a base file (the scenario's keys win).
//! Process arguments may use ${robot} ${profile} ${gripper} ${ball_radius_m} ${contact} ${mode} ${balls}
//! ${height_m} ${duration_s} ${seed}
//! ${ball_source} ${noise} ${out} ${config_dir} ${lcm_url} ${lab_url} ${camera_url} ${driver} ${app}
//! ${controller_config}. Faults (docs/tools.md "Faults"): kill, restart (signals on a wall or simulated-time
//! schedule), malformed (a deferred juggler-inject process), release_perturbed / packet_drops (juggler-sim
//! arguments), ball_noise (the depth noise scale, perception in the loop). Throws ConfigError naming the key.
Scenario load_scenario(const std::string& path, const std::string& out_dir = "");

//! $LCM_DEFAULT_URL when set, else LCM's default udpm group.
std::string default_lcm_url();

//! configs/scenarios/<name>.yaml for a bare name, else the path itself.
std::string scenario_file(const std::string& name_or_path);

}  // namespace juggler::launch

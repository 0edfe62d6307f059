// juggler-planner's command line: the options, and the configuration they resolve to. One parser for the
// process and for its replay (tools/logtools: juggler-replay-planner), so that a replay runs the planner
// exactly as the run did.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "daemon/common/robot_description.hpp"
#include "daemon/planner/planner_config.hpp"
#include "daemon/planner/planner_node.hpp"

namespace juggler::planner {

//! The options as given (empty / 0: the configuration's).
struct PlannerFlags {
  std::string config = default_planner_config(), robot, profile, gripper, source, url, contact, lockstep_url;
  double apex = 0, dwell = 0, duration = 0, ball_radius = 0;
  int balls = 0;
  bool launch = false, ack = false;
};

//! Everything a planner runs with.
struct PlannerSetup {
  RobotDescription robot;
  PlannerConfig cfg;
  ProcessConfig pc;
  NodeOptions opt;
};

//! Adds the planner's options to `app`, filling `flags`.
void add_planner_options(CLI::App& app, PlannerFlags* flags);

//! Loads the configuration and the robot the flags name; throws ConfigError / std::invalid_argument naming
//! what was wrong.
PlannerSetup resolve_planner_setup(const PlannerFlags& flags);

}  // namespace juggler::planner

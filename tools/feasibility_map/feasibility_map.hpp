// The map of what a cell needs: the highest juggling apex for 1 to 4 balls over a grid of gripper closing
// times (from fingers that close a catch in 3.5 ms to the WSG 50's data sheet) and arm acceleration limits
// (Drake's measured iiwa figures x1, x2, x4, the datasheet profile, the seed's), with the limit that binds.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "daemon/planner/feasibility.hpp"

namespace juggler::feasibility_map {

//! One arm column: a limit profile of the robot, its accelerations scaled.
struct ArmColumn {
  std::string label;    //!< e.g. "manufacturer x2"
  std::string profile;  //!< the robot file's profile it starts from
  double accel_scale = 1;
};

//! One gripper row: fingers that close the catch (open width to the ball) in closing_s.
struct GripperRow {
  std::string label;  //!< e.g. "10 ms"
  double closing_s = 0;
};

//! The map's grid.
struct Grid {
  std::vector<ArmColumn> arms;
  std::vector<GripperRow> grippers;
  int max_balls = 4;
};

//! The default grid: arms manufacturer x1 / x2 / x4, datasheet, seed; grippers closing in 3.5 (the ideal
//! profile's), 10, 25 (about the seed's), 40 ms and the WSG 50 data sheet's time for the configured catch.
Grid default_grid(const RobotDescription& wsg50_robot, const planner::PlannerConfig& cfg);

//! The finger motion that closes the catch travel (open width to ball diameter) in `closing_s` from rest:
//! the WSG 50's trapezoidal motion with its acceleration raised (or lowered) to that, speed uncapped.
FingerMotion motion_for_closing(const planner::PlannerConfig& cfg, double closing_s);

//! The robot of one cell: the column's profile, accelerations scaled, and the row's fingers.
RobotDescription cell_robot(const std::string& robot, const ArmColumn& arm, const GripperRow& gripper,
                            const planner::PlannerConfig& cfg);

//! One cell's envelope for 1..max_balls balls.
struct Cell {
  int arm = 0, gripper = 0;
  std::vector<planner::EnvelopeEntry> patterns;  //!< index balls - 1
};

//! Every cell of the grid, the planner configured as `cfg` (the windows contact model).
std::vector<Cell> compute_map(const std::string& robot, const Grid& grid, const planner::PlannerConfig& cfg,
                              const planner::EnvelopeOptions& options);

//! The heat map: one panel per ball count, arms across, grippers down, each cell coloured by its highest apex
//! (grey: none) and labelled with the apex and the binding limit (or what blocks it).
cv::Mat draw_map(const std::string& title, const Grid& grid, const std::vector<Cell>& cells);

//! "accel j2" from "acceleration joint 2" and the like: the binding limit in a few characters.
std::string short_limit(const std::string& why);

}  // namespace juggler::feasibility_map

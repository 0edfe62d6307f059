// The gripper as perception sees it: boxes whose points are removed, and whether it holds a ball.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "detector.hpp"
#include "robot_description.hpp"
#include "tracker.hpp"

namespace juggler::perception {

//! Boxes of the WSG body and both fingers (grown by `margin_m`) for a grasp frame pose and an opening [mm].
//! The grasp frame is the flange frame moved to the grasp point (the held ball's centre).
std::vector<ExclusionBox> gripper_boxes(const GripperDescription& g, const Eigen::Isometry3d& world_from_grasp,
                                        double opening_mm, double margin_m = 0.004);

//! Gripper state for the tracker: holding when the opening is within `tol_mm` of the ball's diameter.
GripperState gripper_state(const Eigen::Isometry3d& world_from_grasp, const Eigen::Vector3d& grasp_velocity_mps,
                           double opening_mm, double ball_radius_m, double tol_mm);

}  // namespace juggler::perception

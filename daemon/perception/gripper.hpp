// The gripper as perception sees it: boxes whose points are removed, and whether it holds a ball.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "daemon/perception/detector.hpp"
#include "daemon/perception/tracker.hpp"

namespace juggler::perception {

//! Boxes of the WSG body and both fingers (grown by `margin_m`) for a grasp frame pose and an opening [mm].
//! The grasp frame is the flange frame moved to the grasp point (the held ball's centre).
std::vector<ExclusionBox> gripper_boxes(const GripperDescription& g,
                                        const Eigen::Isometry3d& world_from_grasp, double opening_mm,
                                        double margin_m = 0.004);

//! Gripper state for the tracker: holding when the opening (finger gap) is within `tol_mm` of the ball's
//! diameter and the fingers squeeze with at least `min_force_n` (a gripper closed on nothing stops at its
//! target with no force, which may be a ball's width too). `force_n` as the driver reports it:
//! drake-schunk-driver gives the WSG's unsigned force negated unless the fingers open, so a held ball reads
//! negative; its size is the squeeze. `grasp_twist` is (linear [m/s], angular [rad/s]) of the grasp frame,
//! world.
GripperState gripper_state(const Eigen::Isometry3d& world_from_grasp,
                           const Eigen::Matrix<double, 6, 1>& grasp_twist, double opening_mm, double force_n,
                           double ball_radius_m, double tol_mm, double min_force_n);

}  // namespace juggler::perception

#include "daemon/perception/gripper.hpp"

#include <cmath>

namespace juggler::perception {

std::vector<ExclusionBox> gripper_boxes(const GripperDescription& g,
                                        const Eigen::Isometry3d& world_from_grasp, double opening_mm,
                                        double margin_m) {
  const Eigen::Vector3d grasp = g.grasp_point;  // flange frame
  std::vector<ExclusionBox> boxes;
  ExclusionBox body;
  body.world_from_box =
      world_from_grasp * Eigen::Translation3d(Eigen::Vector3d(0, 0, g.body_half_size.z()) - grasp);
  body.half_size_m = g.body_half_size + Eigen::Vector3d::Constant(margin_m);
  boxes.push_back(body);
  const double half_open = 0.5e-3 * opening_mm;
  for (int side : {-1, 1}) {
    ExclusionBox f;
    const Eigen::Vector3d c(side * (half_open + g.finger_half_size.x()), 0,
                            g.finger_base_z + g.finger_half_size.z());
    f.world_from_box = world_from_grasp * Eigen::Translation3d(c - grasp);
    f.half_size_m = g.finger_half_size + Eigen::Vector3d::Constant(margin_m);
    boxes.push_back(f);
  }
  return boxes;
}

GripperState gripper_state(const Eigen::Isometry3d& world_from_grasp,
                           const Eigen::Matrix<double, 6, 1>& grasp_twist, double opening_mm, double force_n,
                           double ball_radius_m, double tol_mm, double min_force_n) {
  GripperState s;
  s.valid = true;
  s.holding = std::abs(opening_mm - 2000.0 * ball_radius_m) < tol_mm && std::abs(force_n) >= min_force_n;
  s.grasp_point_m = world_from_grasp.translation();
  s.rotation = world_from_grasp.linear();
  s.velocity_mps = grasp_twist.head<3>();
  s.angular_velocity_rps = grasp_twist.tail<3>();
  return s;
}

}  // namespace juggler::perception

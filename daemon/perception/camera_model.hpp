// Pinhole camera models (intrinsics + extrinsics) of the depth cameras, derived from the same configuration
// as the simulated cameras (configs/perception.yaml, `cameras.list`). Pure Eigen, no LCM.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "daemon/common/config.hpp"

namespace juggler::perception {

//! One camera. Camera frame in OpenCV convention: x right, y down, z along the optical axis.
struct CameraModel {
  std::string name;
  int width = 0, height = 0;  //!< [px]
  double fx = 0, fy = 0;      //!< [px]
  double cx = 0, cy = 0;      //!< [px] principal point; pixel index i has centre coordinate i
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();

  //! The 3D point [m, world frame] seen at pixel (u, v) with depth z [m] along the optical axis.
  Eigen::Vector3d back_project(double u, double v, double z_m) const {
    return world_from_camera * Eigen::Vector3d((u - cx) / fx * z_m, (v - cy) / fy * z_m, z_m);
  }
  //! Pixel coordinates (u, v) and depth z [m] along the optical axis of world point `p`; z <= 0: behind.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d c = world_from_camera.inverse() * p;
    return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy, c.z()};
  }
  //! Camera centre in the world [m].
  Eigen::Vector3d origin() const { return world_from_camera.translation(); }
};

//! A camera at `pos` looking at `lookat` (image up towards world +z), vertical field of view `fovy_deg`;
//! fx = fy = (height/2) / tan(fovy/2), cx = (width-1)/2, cy = (height-1)/2, as MuJoCo renders it.
CameraModel camera_from_lookat(const std::string& name, const Eigen::Vector3d& pos,
                               const Eigen::Vector3d& lookat, double fovy_deg, int width, int height);

//! Reads `cameras.list` (name, pos, lookat, fovy_deg, width, height); throws ConfigError naming the key.
std::vector<CameraModel> load_camera_models(const ConfigNode& cameras);

}  // namespace juggler::perception

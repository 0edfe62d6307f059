// Configuration of the simulated depth cameras (configs/perception.yaml, section `cameras`).
// Perception reads the same section for the intrinsics and extrinsics (docs/perception.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "daemon/common/config.hpp"

namespace juggler::sim {

//! One camera: placed at `pos`, optical axis towards `lookat`, image "up" as close to world +z as possible.
struct CameraConfig {
  std::string name;                 //!< channel CAMERA_<name>, MJCF camera name
  Eigen::Vector3d pos{0, 0, 0};     //!< [m] world frame
  Eigen::Vector3d lookat{1, 0, 0};  //!< [m] world frame
  double fovy_deg = 58.0;           //!< [deg] vertical field of view
  int width = 320;                  //!< [px]
  int height = 240;                 //!< [px]
};

//! Storage format of the published depth image.
enum class DepthFormat { kUint16Mm, kFloat32M };

//! Stereo-like depth noise: sigma [m] = sigma_coeff_per_m * z^2, dropped pixels at grazing angles and edges.
struct DepthNoiseConfig {
  bool enabled = false;              //!< off: ground-truth depth
  double sigma_coeff_per_m = 0.002;  //!< [1/m] sigma_z = coeff * z^2 (0.002: 4.5 mm at 1.5 m)
  double grazing_cos_min = 0.2;  //!< pixels whose surface normal is steeper than acos(this) to the ray drop
  double edge_jump_m = 0.03;     //!< [m] depth step to a 4-neighbour that marks an edge pixel
  double edge_drop_prob = 0.5;   //!< probability that an edge pixel is missing
  double dropout_prob = 0.003;   //!< probability that any pixel is missing
  std::uint64_t seed = 1;        //!< random seed (reproducible runs)
};

//! The whole rig.
struct CameraRigConfig {
  bool enabled = false;   //!< the simulator renders and publishes only when true
  double rate_hz = 60.0;  //!< [Hz] frame rate of every camera (simulation clock)
  DepthFormat depth_format = DepthFormat::kUint16Mm;
  bool rgb = false;          //!< also render and publish an RGB image
  double max_depth_m = 6.0;  //!< [m] farther depth is reported missing (0)
  DepthNoiseConfig noise;
  std::vector<std::string> ball_geom_prefixes{"ball"};  //!< geoms whose name starts so are label 'ball'
  std::vector<std::string> robot_body_prefixes{"iiwa", "link", "wsg", "gripper",
                                               "finger"};  //!< label 'robot'
  std::vector<CameraConfig> cameras;
};

//! Label image values (int16): the class of the surface seen in each pixel.
constexpr std::int16_t kLabelBackground = 0;  //!< world, floor, nothing
constexpr std::int16_t kLabelRobot = 1;       //!< arm and gripper
constexpr std::int16_t kLabelBall = 2;        //!< any ball

//! Three RealSense-like cameras (58 deg vertical FOV, 320x240) around the workspace centre.
std::vector<CameraConfig> default_cameras();

//! Reads the `cameras` section (see configs/perception.yaml); throws ConfigError naming the key.
CameraRigConfig load_camera_rig_config(const ConfigNode& node);

//! Reads `cameras` from a YAML file (the whole file's top-level map).
CameraRigConfig load_camera_rig_config_file(const std::string& path);

//! MJCF xyaxes ("x1 x2 x3 y1 y2 y3") of a camera at pos looking at lookat with image up near world +z.
std::string camera_xyaxes(const Eigen::Vector3d& pos, const Eigen::Vector3d& lookat);

//! The `<camera .../>` element of one camera (for a worldbody).
std::string camera_mjcf(const CameraConfig& cam);

}  // namespace juggler::sim

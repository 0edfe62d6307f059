// The cameras as perception sees them: for each camera its colour, depth and label images side by side, the
// ball pixels perception's segmentation finds tinted on them, the spheres perception's detector fits to the
// frame set drawn where they project, and the id of the track (BALL_STATE) each sphere belongs to. Uses
// daemon/perception's own pipeline on the frames of the CAMERA_<name> channels. No GL.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/perception/perception.hpp"
#include "tools/view/view_state.hpp"

namespace juggler::view {

class CameraPanel {
 public:
  //! Cameras and perception settings from a perception configuration (configs/perception.yaml).
  explicit CameraPanel(perception::PerceptionConfig config);
  //! ... read from `config_path`; throws ConfigError naming the key.
  static CameraPanel from_file(const std::string& config_path);

  const std::vector<perception::CameraModel>& cameras() const { return pipe_.config().cameras; }
  //! The gripper whose points are left out of the fits while the arm and finger gap are known, as
  //! juggler-perception leaves them out (none: every ball pixel is fitted).
  void set_robot(const RobotDescription& robot);

  //! One row per camera (colour, depth, label; each tile_w x tile_h), from the newest frames of `s`. The
  //! spheres are fitted again when the frames are newer than the last fit.
  cv::Mat compose(const ViewState& s, int tile_w = 320, int tile_h = 240);

  //! The spheres of the newest frame set (world, [m]).
  const std::vector<perception::BallDetection>& detections() const { return detections_; }

 private:
  void fit(const ViewState& s);
  perception::Pipeline pipe_;
  std::unique_ptr<RobotDescription> robot_;
  std::unique_ptr<RobotKinematics> kin_;
  std::int64_t fitted_utime_ = -1;
  std::vector<perception::BallDetection> detections_;
};

//! The track of `estimates` nearest to `p` within `max_m`, -1 when none.
int nearest_track(const BallSet& estimates, const Eigen::Vector3d& p, double max_m = 0.05);

}  // namespace juggler::view

// Ball detections from a set of depth frames: masked depth -> world points per camera -> known-radius sphere
// fits per image blob (sequential RANSAC splits touching balls) -> fusion of the cameras' fits.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "daemon/perception/camera_model.hpp"
#include "daemon/perception/sphere_fit.hpp"

namespace juggler::perception {

//! One camera's decoded frame: depth [m] (CV_32FC1, 0 = missing) and the ball mask (CV_8UC1, 255 = ball).
struct CameraFrame {
  int camera = -1;         //!< index into the camera models
  std::int64_t utime = 0;  //!< [us] capture time
  cv::Mat depth_m;
  cv::Mat mask;
};

//! An oriented box [m] in the world: points inside are removed (arm and gripper).
struct ExclusionBox {
  Eigen::Isometry3d world_from_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();
  bool contains(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = world_from_box.inverse() * p;
    return (q.array().abs() <= half_size_m.array()).all();
  }
};

//! A ball seen in the frame set.
struct BallDetection {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();          //!< [m] world
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  //!< [m^2]
  int num_points = 0;                                        //!< inliers of the fused fit
  int num_cameras = 0;                                       //!< cameras that contributed
  double rms_m = 0;                                          //!< [m] fit residual
};

//! Detector parameters.
struct DetectorParams {
  SphereFitParams fit;
  int min_blob_pixels = 4;          //!< smaller blobs are ignored
  double merge_distance_m = 0.025;  //!< cameras' fits closer than this are one ball
  double max_depth_m = 5.0;         //!< [m] farther pixels are ignored
  int max_balls_per_blob = 3;       //!< sequential RANSAC rounds per blob
  //! [1/m] the cameras' depth noise, sigma = this * z^2 per pixel (0: none). A detection's covariance is at
  //! least what that noise gives (few pixels of a far or half-hidden ball: their residuals understate it).
  double depth_sigma_coeff_per_m = 0;
};

//! Timing of one detect() call.
struct DetectorTiming {
  int points = 0;   //!< back-projected ball points, all cameras
  int removed = 0;  //!< of them inside an exclusion box
};

//! Back-projects the masked pixels of one frame into world points [m].
Points frame_points(const CameraFrame& f, const CameraModel& cam, double max_depth_m);

//! Detections from frames of different cameras taken at the same instant.
std::vector<BallDetection> detect_balls(const std::vector<CameraFrame>& frames,
                                        const std::vector<CameraModel>& cams, const DetectorParams& params,
                                        const std::vector<ExclusionBox>& exclusions, std::mt19937& rng,
                                        DetectorTiming* timing = nullptr);

}  // namespace juggler::perception

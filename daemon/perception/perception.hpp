// The perception pipeline: frame set -> ball masks -> fused sphere detections -> tracks. No LCM.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "daemon/common/config.hpp"
#include "daemon/perception/camera_model.hpp"
#include "daemon/perception/detector.hpp"
#include "daemon/perception/frame_set.hpp"
#include "daemon/perception/segmentation.hpp"
#include "daemon/perception/tracker.hpp"

namespace juggler::perception {

//! How ball pixels are found.
enum class Segmentation { kLabel, kColor };

//! Everything perception is configured with (configs/perception.yaml).
struct PerceptionConfig {
  std::vector<CameraModel> cameras;  //!< from `cameras.list`
  double frame_rate_hz = 0;          //!< `cameras.rate_hz`: the rig's frame rate (0: not given)
  Segmentation segmentation = Segmentation::kLabel;
  int ball_label = 2;                      //!< label image value of balls (the simulator's kLabelBall)
  HsvThresholds hsv;                       //!< colour segmentation
  int open_px = 0;                         //!< mask opening (colour mode: speckle)
  int erode_px = 0;                        //!< mask erosion (mixed pixels at edges of real cameras)
  double ball_radius_m = 0.02;             //!< [m] known radius
  double camera_timeout_s = 0.1;           //!< [s] a camera silent this long is left out
  double gripper_ball_width_tol_mm = 8.0;  //!< closed width within this of the diameter: holding a ball
  double gripper_min_force_n = 2.0;        //!< [N] and squeezing with at least this grip force
  bool remove_gripper_points = true;       //!< drop points inside the gripper's boxes
  DetectorParams detector;
  TrackerParams tracker;
  std::uint32_t seed = 1;  //!< RANSAC's random seed
};

//! Loads the `cameras` and `perception` sections of a file's top-level map; throws ConfigError naming the
//! key.
PerceptionConfig load_perception_config(const ConfigNode& root);

//! Result of one frame set.
struct PipelineResult {
  std::int64_t utime = 0;
  std::vector<BallDetection> detections;
  int num_frames = 0;     //!< frames used
  double latency_ms = 0;  //!< [ms] processing time of the set (segmentation to tracking)
  DetectorTiming timing;
};

//! The pipeline. Not real-time: allocates per frame set.
class Pipeline {
 public:
  explicit Pipeline(PerceptionConfig config);

  //! Ball mask of one frame per the configured segmentation (empty if the needed image is missing).
  cv::Mat mask(const DecodedFrame& f) const;
  //! Processes one frame set: detection with `exclusions` removed, then tracking with `gripper`.
  PipelineResult process(const FrameSet& set, const std::vector<ExclusionBox>& exclusions = {},
                         const GripperState& gripper = {});

  const BallTracker& tracker() const { return tracker_; }
  const PerceptionConfig& config() const { return cfg_; }

 private:
  PerceptionConfig cfg_;
  BallTracker tracker_;
  std::mt19937 rng_;
};

}  // namespace juggler::perception

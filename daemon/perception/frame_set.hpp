// Groups the cameras' frames into sets of one instant, and keeps each camera's health: a camera that
// stops or sends bad images is left out and the others carry on.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace juggler::perception {

//! One camera's decoded images at one instant (any of them may be empty).
struct DecodedFrame {
  int camera = -1;         //!< index into the camera models
  std::int64_t utime = 0;  //!< [us] capture time
  cv::Mat depth_m;         //!< CV_32FC1 [m], 0 = missing
  cv::Mat label;           //!< CV_16SC1 class labels, or empty
  cv::Mat rgb;             //!< CV_8UC3 (R first), or empty
};

//! Frames of several cameras at the same utime.
struct FrameSet {
  std::int64_t utime = 0;
  std::vector<DecodedFrame> frames;
};

//! Lockstep: the simulator renders a rig at `rate_hz` after each physics period whose end has reached the
//! next slot round(k * 1e6 / rate_hz) us, slot 0 after the first period (sim/cameras). True when the status
//! at `utime`, the one before it at `previous_utime`, follows a new set: a slot in (previous_utime, utime],
//! or the first period's end. False when there is no previous status (-1).
bool frame_set_due(std::int64_t previous_utime, std::int64_t utime, double rate_hz);

//! Health of one camera.
struct CameraHealth {
  std::int64_t last_utime = -1;  //!< [us] newest frame, -1: none yet
  std::int64_t frames = 0;       //!< frames accepted
  std::int64_t rejected = 0;     //!< bad images
  std::int64_t late = 0;         //!< frames older than the newest set
  std::string last_error;
};

//! Assembles frame sets. A set is complete when every live camera has delivered; a newer frame flushes an
//! incomplete set. A camera is live if its last frame is within `timeout_us` of the set's utime.
class FrameSetAssembler {
 public:
  FrameSetAssembler(int num_cameras, std::int64_t timeout_us);

  //! Adds a decoded frame; returns the set it completes or flushes, if any.
  std::optional<FrameSet> add(DecodedFrame frame);
  //! Hands out the pending (incomplete) set, if any: for a caller that waited long enough for the rest.
  std::optional<FrameSet> flush();
  //! Records a rejected (undecodable) frame of `camera` with the reason.
  void reject(int camera, const std::string& reason);
  //! True if camera i delivered within the timeout of `utime` [us].
  bool camera_ok(int i, std::int64_t utime) const;
  const std::vector<CameraHealth>& health() const { return health_; }
  std::int64_t rejected_total() const;

 private:
  bool complete() const;
  std::int64_t timeout_us_;
  std::vector<CameraHealth> health_;
  FrameSet pending_;
  bool has_pending_ = false;
  std::int64_t last_flushed_utime_ = -1;
};

}  // namespace juggler::perception

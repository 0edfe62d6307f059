// Offscreen (OSMesa) rendering of the MuJoCo model's depth cameras: depth, class labels and optional RGB,
// with a stereo-like depth noise model. Knows nothing of LCM (image_translate.hpp packs the images).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "sim/cameras/camera_config.hpp"

namespace juggler::sim {

//! Pinhole intrinsics in OpenCV convention: pixel (u right, v down) of integer index i has centre u = i.
struct Intrinsics {
  int width = 0, height = 0;  //!< [px]
  double fx = 0, fy = 0;      //!< [px] focal lengths
  double cx = 0, cy = 0;      //!< [px] principal point
};

//! fx = fy = (height / 2) / tan(fovy / 2); cx = (width - 1) / 2; cy = (height - 1) / 2 (MuJoCo's projection).
Intrinsics intrinsics_from_fovy(double fovy_deg, int width, int height);

//! The images of one camera at one instant.
struct CameraImages {
  std::string name;           //!< camera name
  std::int64_t utime = 0;     //!< [us] simulation clock of the render
  int width = 0, height = 0;  //!< [px]
  DepthFormat depth_format = DepthFormat::kUint16Mm;
  std::vector<std::uint16_t> depth_mm;  //!< (height x width) row-major, top row first; 0 = missing
  std::vector<float> depth_m;           //!< (height x width) when float32_m; 0 = missing
  std::vector<std::int16_t> label;      //!< (height x width) kLabel* classes
  std::vector<std::uint8_t> rgb;        //!< (height x width x 3) when rgb is on, else empty
};

//! Render timing of the last call, for the benchmark.
struct RenderTiming {
  double render_ms = 0;  //!< [ms] GL draw + read back, all cameras
  double post_ms = 0;    //!< [ms] linearisation, labels, noise, packing
};

//! Renders every configured camera of a model. One OSMesa context per rig; not thread-safe.
class CameraRig {
 public:
  //! Finds each configured camera by name in `m`; throws std::runtime_error naming a missing camera or an
  //! offscreen buffer (<visual><global offwidth offheight>) smaller than a camera's resolution.
  CameraRig(const mjModel* m, CameraRigConfig config);
  ~CameraRig();
  CameraRig(const CameraRig&) = delete;
  CameraRig& operator=(const CameraRig&) = delete;

  //! True when a frame is due at `utime` [us] at the configured rate (and marks it taken).
  bool due(std::int64_t utime);
  //! Renders every camera from the state in `d` (after mj_forward/mj_step); `out` is resized and reused.
  void render(mjData* d, std::int64_t utime, std::vector<CameraImages>& out);

  const CameraRigConfig& config() const { return config_; }
  int num_cameras() const { return static_cast<int>(cam_ids_.size()); }
  Intrinsics intrinsics(int i) const;  //!< of camera i (from the model's fovy and the configured size)
  //! World pose of camera i in OpenCV convention (x right, y down, z along the optical axis), from `d`.
  Eigen::Isometry3d world_from_camera(const mjData* d, int i) const;
  const RenderTiming& timing() const { return timing_; }
  int geom_label(int geom_id) const { return geom_label_[geom_id]; }  //!< kLabel* class of a geom

 private:
  void render_camera(mjData* d, int i, CameraImages& img);
  void apply_noise(const Intrinsics& k, std::vector<float>& depth_m);

  const mjModel* m_;
  CameraRigConfig config_;
  std::vector<int> cam_ids_;
  std::vector<std::int16_t> geom_label_;
  struct Gl;
  std::unique_ptr<Gl> gl_;
  std::vector<unsigned char> rgb_buf_;
  std::vector<float> depth_buf_, depth_lin_;
  std::mt19937_64 rng_;
  std::int64_t next_frame_utime_ = 0;
  std::int64_t frame_count_ = 0;
  RenderTiming timing_;
};

}  // namespace juggler::sim

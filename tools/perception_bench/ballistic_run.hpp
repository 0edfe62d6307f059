// A reproducible multi-ball run for the benchmark and the tests: balls on ballistic paths rendered in-process
// by the simulator's camera rig, sent through the LCM image-array encoding and decoding, tracked by the
// pipeline and compared with the analytic ground truth.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "daemon/perception/perception.hpp"
#include "sim/cameras/camera_config.hpp"

namespace juggler::perception {

//! One ball's flight: launched at t0_s from p0 with v0, ballistic until t1_s.
struct Flight {
  double t0_s = 0, t1_s = 1;
  Eigen::Vector3d p0{0, 0, 1}, v0{0, 0, 0};
  Eigen::Vector3d at(double t_s) const;      //!< [m] position
  Eigen::Vector3d vel_at(double t_s) const;  //!< [m/s] velocity
};

//! `volleys` volleys of `num_balls` balls thrown across each other through the cameras' view (seeded).
std::vector<std::vector<Flight>> crossing_volleys(int volleys, int num_balls, unsigned seed);

//! Figures of a run.
struct RunResult {
  int frame_sets = 0;
  int samples = 0;              //!< (ball, frame set) pairs scored
  int missed = 0;               //!< of them with no confirmed track near the ball
  double position_rms_m = 0;    //!< tracks vs truth
  double detection_rms_m = 0;   //!< raw fused sphere fits vs truth
  double velocity_rms_mps = 0;  //!< tracks vs truth, after 10 frame sets of a track
  double position_max_m = 0;
  int identity_swaps = 0;  //!< a ball's track id changed within a flight
  double latency_p50_ms = 0, latency_p99_ms = 0,
         latency_max_ms = 0;  //!< decode + pipeline per frame set (wall)
  double cpu_p50_ms = 0,
         cpu_p99_ms = 0;  //!< the same as thread CPU time (what a loaded machine's preemption hides)
  double render_ms_per_camera = 0;  //!< [ms] GL draw + read back
  double post_ms_per_camera = 0;    //!< [ms] labels, linearisation, noise
};

//! Run options.
struct RunOptions {
  bool noise = false;  //!< depth noise of the camera config
  int volleys = 3;
  int num_balls = 3;
  unsigned seed = 1;
  double rate_hz = 60;
  double warmup_s = 0.1;  //!< [s] of a flight not scored (track confirmation)
};

//! Renders, encodes, decodes and tracks a run; cameras and perception from the given configs.
RunResult run_ballistic(const sim::CameraRigConfig& rig_config, const PerceptionConfig& perception_config,
                        const RunOptions& options);

//! Render cost of the rig [ms per camera]: mean over `frames` renders of three balls in view.
struct RenderCost {
  double render_ms = 0;  //!< GL draw + read back (segmentation pass, + colour pass when rgb)
  double post_ms = 0;    //!< labels, linear depth, noise, packing
};
RenderCost measure_render_cost(const sim::CameraRigConfig& rig_config, bool rgb, bool noise, int frames);

}  // namespace juggler::perception

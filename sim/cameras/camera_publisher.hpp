// Publishes the rig's images as CAMERA_<name> image arrays from inside juggler-sim (the CAMERA HOOK).
// Synchronous (lockstep: frames go out before the next status, reproducibly) or on a render thread
// (real time: the 1 kHz loop only copies the state).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "sim/cameras/camera_rig.hpp"
#include "sim/model/sim_model.hpp"

namespace juggler::sim {

//! The model's camera list (CameraSpec, for make_mjcf) of a rig configuration.
std::vector<CameraSpec> camera_specs(const CameraRigConfig& rig);

//! Counters of a publisher.
struct CameraPublisherStats {
  std::int64_t frames = 0;   //!< frame sets rendered and published
  std::int64_t skipped = 0;  //!< async: due frames dropped because the renderer was busy
  double render_ms_sum = 0;  //!< [ms] render + read back, all cameras, summed over frames
};

//! Renders and publishes at the rig's rate (simulation clock).
class CameraPublisher {
 public:
  //! `async` renders on a thread of its own (with its own GL context and copy of the state).
  CameraPublisher(const mjModel* m, CameraRigConfig config, lcm::LCM& lcm, bool async);
  ~CameraPublisher();
  CameraPublisher(const CameraPublisher&) = delete;
  CameraPublisher& operator=(const CameraPublisher&) = delete;

  //! Call after each physics period with the engine's data and sim time [us]; renders when a frame is due.
  void step(const mjData* d, std::int64_t utime);
  CameraPublisherStats stats() const;

 private:
  void render_and_publish(std::int64_t utime);
  void worker();
  void copy_state(const mjData* d);

  const mjModel* m_;
  CameraRigConfig config_;
  lcm::LCM& lcm_;
  bool async_;
  mjData* d_ = nullptr;  // private copy (positions only), kinematics recomputed before rendering
  std::unique_ptr<CameraRig> rig_;
  std::vector<CameraImages> imgs_;
  std::int32_t seq_ = 0;
  std::int64_t next_frame_utime_ = 0, frame_count_ = 0;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool pending_ = false, stop_ = false, busy_ = false;
  std::int64_t pending_utime_ = 0;
  std::vector<mjtNum> qpos_, mocap_pos_, mocap_quat_;
  CameraPublisherStats stats_;
  std::thread thread_;
};

}  // namespace juggler::sim

#include "sim/cameras/camera_publisher.hpp"

#include <algorithm>
#include <cmath>

#include "sim/cameras/image_translate.hpp"

namespace juggler::sim {

std::vector<CameraSpec> camera_specs(const CameraRigConfig& rig) {
  std::vector<CameraSpec> out;
  for (const auto& c : rig.cameras) {
    CameraSpec s;
    s.name = c.name;
    s.pos = c.pos;
    s.lookat = c.lookat;
    s.fovy_deg = c.fovy_deg;
    s.width = c.width;
    s.height = c.height;
    s.rate_hz = rig.rate_hz;
    out.push_back(s);
  }
  return out;
}

CameraPublisher::CameraPublisher(const mjModel* m, CameraRigConfig config, lcm::LCM& lcm, bool async)
    : m_(m), config_(std::move(config)), lcm_(lcm), async_(async) {
  d_ = mj_makeData(m_);
  qpos_.resize(m_->nq);
  mocap_pos_.resize(3 * m_->nmocap);
  mocap_quat_.resize(4 * m_->nmocap);
  if (!async_) {
    rig_ = std::make_unique<CameraRig>(m_, config_);
    return;
  }
  // The GL context must be created on the thread that renders; report construction errors here.
  std::exception_ptr err;
  std::mutex init_mu;
  std::condition_variable init_cv;
  bool ready = false;
  thread_ = std::thread([&] {
    try {
      rig_ = std::make_unique<CameraRig>(m_, config_);
    } catch (...) {
      err = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> l(init_mu);
      ready = true;
    }
    init_cv.notify_one();
    if (!err) worker();
  });
  std::unique_lock<std::mutex> l(init_mu);
  init_cv.wait(l, [&] { return ready; });
  if (err) {
    thread_.join();
    mj_deleteData(d_);
    std::rethrow_exception(err);
  }
}

CameraPublisher::~CameraPublisher() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> l(mu_);
      stop_ = true;
    }
    cv_.notify_one();
    thread_.join();
  } else {
    rig_.reset();
  }
  mj_deleteData(d_);
}

void CameraPublisher::copy_state(const mjData* d) {
  std::copy_n(d->qpos, m_->nq, qpos_.data());
  std::copy_n(d->mocap_pos, 3 * m_->nmocap, mocap_pos_.data());
  std::copy_n(d->mocap_quat, 4 * m_->nmocap, mocap_quat_.data());
}

void CameraPublisher::step(const mjData* d, std::int64_t utime) {
  if (utime < next_frame_utime_) return;
  const double period_us = 1e6 / config_.rate_hz;
  while (next_frame_utime_ <= utime) next_frame_utime_ = std::llround(++frame_count_ * period_us);
  if (!async_) {
    copy_state(d);
    render_and_publish(utime);
    return;
  }
  {
    std::lock_guard<std::mutex> l(mu_);
    if (busy_ || pending_) {
      ++stats_.skipped;
      return;
    }
    copy_state(d);
    pending_ = true;
    pending_utime_ = utime;
  }
  cv_.notify_one();
}

void CameraPublisher::render_and_publish(std::int64_t utime) {
  // After mj_step the engine's kinematics lag qpos by one timestep: recompute them for the image.
  std::copy(qpos_.begin(), qpos_.end(), d_->qpos);
  std::copy(mocap_pos_.begin(), mocap_pos_.end(), d_->mocap_pos);
  std::copy(mocap_quat_.begin(), mocap_quat_.end(), d_->mocap_quat);
  mj_kinematics(m_, d_);
  mj_comPos(m_, d_);
  mj_camlight(m_, d_);
  rig_->due(utime);  // keep the rig's own clock in step
  rig_->render(d_, utime, imgs_);
  for (const auto& img : imgs_) {
    const auto msg = to_image_array(img, seq_);
    lcm_.publish(camera_channel(img.name), &msg);
  }
  ++seq_;
  std::lock_guard<std::mutex> l(mu_);
  ++stats_.frames;
  stats_.render_ms_sum += rig_->timing().render_ms + rig_->timing().post_ms;
}

void CameraPublisher::worker() {
  for (;;) {
    std::int64_t utime;
    {
      std::unique_lock<std::mutex> l(mu_);
      cv_.wait(l, [&] { return pending_ || stop_; });
      if (stop_) break;
      utime = pending_utime_;
      pending_ = false;
      busy_ = true;
      // The state copy is read below without the lock: step() does not write it while busy_.
    }
    render_and_publish(utime);
    std::lock_guard<std::mutex> l(mu_);
    busy_ = false;
  }
  rig_.reset();  // free GL on the thread that made it
}

CameraPublisherStats CameraPublisher::stats() const {
  std::lock_guard<std::mutex> l(mu_);
  return stats_;
}

}  // namespace juggler::sim

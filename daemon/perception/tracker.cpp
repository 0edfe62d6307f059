#include "daemon/perception/tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <tuple>

namespace juggler::perception {

double Track::quality(int window) const {
  window = std::clamp(window, 1, 64);
  const std::uint64_t mask = window == 64 ? ~0ull : ((1ull << window) - 1);
  return static_cast<double>(__builtin_popcountll(history & mask)) / window;
}

void BallTracker::predict(Track& t, std::int64_t utime) const {
  const double dt = (utime - t.utime) * 1e-6;
  t.utime = utime;
  if (dt <= 0 || t.held) return;
  const Eigen::Vector3d g(0, 0, -prm_.gravity_mps2);
  Matrix6d F = Matrix6d::Identity();
  F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  t.x.head<3>() += t.x.tail<3>() * dt + 0.5 * g * dt * dt;
  t.x.tail<3>() += g * dt;
  const double q = prm_.accel_noise_mps2 * prm_.accel_noise_mps2;
  Matrix6d Q = Matrix6d::Zero();
  Q.topLeftCorner<3, 3>() = q * dt * dt * dt * dt / 4 * Eigen::Matrix3d::Identity();
  Q.topRightCorner<3, 3>() = q * dt * dt * dt / 2 * Eigen::Matrix3d::Identity();
  Q.bottomLeftCorner<3, 3>() = Q.topRightCorner<3, 3>();
  Q.bottomRightCorner<3, 3>() = q * dt * dt * Eigen::Matrix3d::Identity();
  t.P = F * t.P * F.transpose() + Q;
  const double z_min = prm_.floor_z_m + prm_.ball_radius_m;
  if (t.x[2] < z_min) {  // on the floor: it rests there, it does not fall through
    t.x[2] = z_min;
    t.x.tail<3>().setZero();
  }
}

bool TrackerParams::publishable(const Track& t, std::int64_t utime) const {
  return t.confirmed && (t.held || (utime - t.last_meas_utime) * 1e-6 <= publish_max_coast_s);
}

namespace {

Eigen::Matrix3d measurement_cov(const BallDetection& d, double min_sigma) {
  return d.covariance + min_sigma * min_sigma * Eigen::Matrix3d::Identity();
}

}  // namespace

void BallTracker::correct(Track& t, const BallDetection& d) const {
  const Eigen::Matrix3d R = measurement_cov(d, prm_.min_meas_sigma_m);
  const Eigen::Matrix3d S = t.P.topLeftCorner<3, 3>() + R;
  const Eigen::Matrix<double, 6, 3> K = t.P.leftCols<3>() * S.inverse();
  t.x += K * (d.center - t.x.head<3>());
  Matrix6d IKH = Matrix6d::Identity();
  IKH.leftCols<3>() -= K;
  t.P = IKH * t.P * IKH.transpose() + K * R * K.transpose();  // Joseph form
  t.P = 0.5 * (t.P + t.P.transpose());
}

void BallTracker::hold(std::int64_t utime, const GripperState& grip, bool create) {
  if (!grip.valid || !grip.holding) {
    release_all();
    return;
  }
  auto held = std::find_if(tracks_.begin(), tracks_.end(), [](const Track& t) { return t.held; });
  if (held == tracks_.end()) {
    double best = prm_.held_radius_m;
    for (auto it = tracks_.begin(); it != tracks_.end(); ++it) {
      const double d = (it->x.head<3>() - grip.grasp_point_m).norm();
      if (d < best) {
        best = d;
        held = it;
      }
    }
  }
  if (held == tracks_.end()) {
    if (!create) return;
    // A ball the gripper holds but nobody has seen (hidden by the fingers) is still known to be there.
    Track t;
    t.id = next_id_++;
    t.confirmed = true;
    tracks_.push_back(t);
    held = tracks_.end() - 1;
  }
  if (!held->held) {  // just grasped: where in the hand is learnt from the detections while held
    held->held_offset.setZero();
    held->held_seen = 0;
  }
  held->held = true;
  held->utime = held->last_meas_utime = utime;
  // The ball moves rigidly with the grasp frame: at its offset, with the frame's velocity at that point.
  const Eigen::Vector3d r = grip.rotation * held->held_offset;
  held->x.head<3>() = grip.grasp_point_m + r;
  held->x.tail<3>() = grip.velocity_mps + grip.angular_velocity_rps.cross(r);
  held->P = Matrix6d::Identity() * 1e-6;
  held->P.bottomRightCorner<3, 3>() *= 1e4;  // (0.1 m/s)^2 on the gripper's velocity
  held->history |= 1;
  const int held_id = held->id;
  if (create)  // duplicates of the held ball (started from detections at the grasp point) go
    tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                                 [&](const Track& t) {
                                   return t.id != held_id && !t.confirmed &&
                                          (t.x.head<3>() - grip.grasp_point_m).norm() < prm_.held_radius_m;
                                 }),
                  tracks_.end());
}

void BallTracker::release_all() {
  for (auto& t : tracks_) {
    if (!t.held) continue;
    // Released: the flight starts from the last grasp state, the position roughly known (where the ball was
    // seen in the hand), the velocity only roughly (the hand's, when the grip was seen to open),
    // uncorrelated.
    t.held = false;
    t.P.topLeftCorner<3, 3>() =
        prm_.release_position_sigma_m * prm_.release_position_sigma_m * Eigen::Matrix3d::Identity();
    t.P.topRightCorner<3, 3>().setZero();
    t.P.bottomLeftCorner<3, 3>().setZero();
    t.P.bottomRightCorner<3, 3>() =
        prm_.release_velocity_sigma_mps * prm_.release_velocity_sigma_mps * Eigen::Matrix3d::Identity();
  }
}

int BallTracker::num_confirmed() const {
  return static_cast<int>(
      std::count_if(tracks_.begin(), tracks_.end(), [](const Track& t) { return t.confirmed; }));
}

void BallTracker::update(std::int64_t utime, const std::vector<BallDetection>& dets,
                         const GripperState& grip) {
  if (!grip.valid || !grip.holding) release_all();
  for (auto& t : tracks_) {
    predict(t, utime);
    t.history <<= 1;
  }
  hold(utime, grip, false);
  // Greedy association on the Mahalanobis distance, inside both gates.
  std::vector<std::tuple<double, int, int>> pairs;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
    for (int j = 0; j < static_cast<int>(dets.size()); ++j) {
      const Eigen::Vector3d e = dets[j].center - tracks_[i].x.head<3>();
      if (e.norm() > (tracks_[i].held ? prm_.held_radius_m : prm_.gate_distance_m)) continue;
      const Eigen::Matrix3d S =
          tracks_[i].P.topLeftCorner<3, 3>() + measurement_cov(dets[j], prm_.min_meas_sigma_m);
      const double m2 = e.dot(S.ldlt().solve(e));
      if (!tracks_[i].held && m2 > prm_.gate_chi2) continue;
      pairs.emplace_back(m2, i, j);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> track_used(tracks_.size(), 0), det_used(dets.size(), 0), confirmed(tracks_.size(), 0);
  for (std::size_t i = 0; i < tracks_.size(); ++i) confirmed[i] = tracks_[i].confirmed;
  auto seen = [&](Track& t) {
    t.last_meas_utime = utime;
    t.history |= 1;
    if (++t.hits >= prm_.confirm_hits) t.confirmed = true;
  };
  // Confirmed tracks choose first, then (below) the tentative ones.
  auto associate = [&](bool of_confirmed) {
    for (const auto& [cost, i, j] : pairs) {
      if (static_cast<bool>(confirmed[i]) != of_confirmed || track_used[i] || det_used[j]) continue;
      track_used[i] = det_used[j] = 1;
      Track& t = tracks_[i];
      if (t.held) {  // the ball sits still in the hand: average where it sits (in the grasp frame)
        const Eigen::Vector3d off = grip.rotation.transpose() * (dets[j].center - grip.grasp_point_m);
        t.held_seen = std::min(t.held_seen + 1, 30);
        t.held_offset += (off - t.held_offset) / t.held_seen;
      } else {
        correct(t, dets[j]);
      }
      seen(t);
    }
  };
  associate(true);
  // A confirmed ball seen a moment ago (reacquire_max_gap_s) that left its gate now (it bounced off a finger
  // or the arm, perhaps hidden at the bounce) but is seen where a velocity change of at most reacquire_dv_mps
  // since then could have taken it, where no confirmed track claims the detection, is the same ball: restart
  // its filter there, keep its id (before a tentative track, started on a stray detection, can take it).
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    Track& t = tracks_[i];
    const double gap_s = (utime - t.last_meas_utime) * 1e-6;
    if (track_used[i] || !confirmed[i] || t.held || gap_s > prm_.reacquire_max_gap_s) continue;
    int best = -1;
    double best_d = prm_.reacquire_dv_mps * gap_s;
    for (int j = 0; j < static_cast<int>(dets.size()); ++j) {
      const double d = (dets[j].center - t.x.head<3>()).norm();
      if (!det_used[j] && d < best_d) {
        best_d = d;
        best = j;
      }
    }
    if (best < 0) continue;
    track_used[i] = det_used[best] = 1;
    const Eigen::Vector3d v = t.x.tail<3>();
    start(t, utime, dets[best]);
    t.x.tail<3>() = v;  // the prediction's velocity, with the uncertainty of a new track
    ++t.reacquired;
    seen(t);
  }
  associate(false);
  // Drop stale tracks, then start new ones.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 if (t.held) return false;
                                 const double age_s = (utime - t.last_meas_utime) * 1e-6;
                                 return age_s > (t.confirmed ? prm_.max_coast_s : 0.05);
                               }),
                tracks_.end());
  // A detection nearer a confirmed ball detected in this set than two balls' centres can be (2 r, less a
  // margin for the fits) is that ball seen twice (a stray partial fit of one camera), not another one.
  auto duplicate = [&](const BallDetection& d) {
    for (const auto& t : tracks_)
      if (t.confirmed && t.last_meas_utime == utime &&
          (t.x.head<3>() - d.center).norm() < 1.8 * prm_.ball_radius_m)
        return true;
    return false;
  };
  for (int j = 0; j < static_cast<int>(dets.size()); ++j) {
    if (det_used[j] || duplicate(dets[j])) continue;
    Track t;
    t.id = next_id_++;
    start(t, utime, dets[j]);
    t.hits = 1;
    t.history = 1;
    t.confirmed = prm_.confirm_hits <= 1;
    tracks_.push_back(t);
  }
  hold(utime, grip, true);
}

void BallTracker::start(Track& t, std::int64_t utime, const BallDetection& d) const {
  t.utime = t.last_meas_utime = utime;
  t.x.head<3>() = d.center;
  t.x.tail<3>().setZero();
  t.P.setZero();
  t.P.topLeftCorner<3, 3>() = measurement_cov(d, prm_.min_meas_sigma_m);
  t.P.bottomRightCorner<3, 3>() =
      prm_.init_velocity_sigma_mps * prm_.init_velocity_sigma_mps * Eigen::Matrix3d::Identity();
}

}  // namespace juggler::perception

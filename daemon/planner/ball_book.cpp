#include "daemon/planner/ball_book.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace juggler::planner {

namespace {
constexpr double kPriorChi2 = 22.5;  //!< 6 dof, 99.9 %: beyond, a worse release: the prior is widened
}

Matrix6d spread(const Eigen::Vector4d& sigma) {
  Matrix6d P = Matrix6d::Zero();
  for (int k = 0; k < 3; ++k) {
    P(k, k) = std::pow(sigma(k < 2 ? 0 : 2), 2);
    P(k + 3, k + 3) = std::pow(sigma(k < 2 ? 1 : 3), 2);
  }
  return P;
}

std::string BallBook::take(const std::vector<BallObservation>& obs, double now_s, bool has_clock,
                           const HandAt& hand) {
  std::string rejection;
  for (const auto& b : obs) {
    const double t_s = b.utime * 1e-6;
    if (b.held || b.p.z() >= fallen_line_z_)
      fallen_.erase(b.id);  // back in the hand, or up again: may fall anew
    if (!b.in_flight) {
      balls_.erase(b.id);
      cov_.erase(b.id);
      if (b.held) held_[b.id] = BallFlight{b.p, Eigen::Vector3d::Zero(), t_s};
      // where it sits in the hand: its next flight starts that far off the planned one (SeatTracker)
      if (b.held && cfg_.perception) {
        Eigen::Vector3d grasp, axis;
        hand(t_s, &grasp, &axis);
        seats_.observe(b.id, t_s, seat_in_hand(b.p, grasp, axis));
      }
      continue;
    }
    held_.erase(b.id);
    const auto why =
        check_ball_state(b.p, b.v, t_s, now_s, cfg_.max_future_s, cfg_.max_age_s, cfg_.max_ball_speed_mps,
                         Eigen::Vector3d::Zero(), cfg_.workspace_radius_m);
    if (!why.empty() && has_clock) {
      ++rejected_;
      rejection = "ball " + std::to_string(b.id) + " rejected: " + why;
      continue;
    }
    const BallFlight measured{b.p, b.v, t_s};
    measured_[b.id] = measured;
    balls_[b.id] = measured;
    cov_[b.id] = b.P;
    // after our own throw (or a launch): combined with the flight we threw it on (a release repeats to a few
    // mm at the catch; a track that has just left the fingers is 20-70 mm off there)
    place_by_seat(b.id, measured.t0_s);
    const BallPrior* pr = prior_for(b.id, measured.t0_s);
    fused_d2_[b.id] = -1;
    if (!pr || b.P.isZero(0)) continue;
    const auto fz = fuse_with_prior(measured, b.P, pr->flight, pr->P, kPriorChi2);
    balls_[b.id] = fz.flight;
    cov_[b.id] = fz.P;
    fused_d2_[b.id] = fz.used_prior ? fz.mahalanobis2 : -2;
    if (!fz.used_prior && pr->flight.t0_s != prior_rejected_for_) {
      prior_rejected_for_ = pr->flight.t0_s;
      const Eigen::Vector3d dp = measured.p0 - pr->flight.position(measured.t0_s);
      const Eigen::Vector3d dv = measured.v0 - pr->flight.velocity(measured.t0_s);
      spdlog::warn(
          "ball {}: measured flight {:.0f} sigmas off the thrown one ({:.0f} {:.0f} {:.0f} mm, {:.0f} {:.0f} "
          "{:.0f} mm/s, {:.3f} s after the throw): taken alone",
          b.id, std::sqrt(fz.mahalanobis2), 1e3 * dp.x(), 1e3 * dp.y(), 1e3 * dp.z(), 1e3 * dv.x(),
          1e3 * dv.y(), 1e3 * dv.z(), measured.t0_s - pr->t_from_s);
    }
  }
  return rejection;
}

void BallBook::forget_balls() {
  balls_.clear();
  held_.clear();
}

// A throw's flight starts where the ball sat in the hand: moved by that seat less the usual one
// (SeatTracker).
void BallBook::place_by_seat(int id, double t_s) {
  for (auto& p : priors_) {
    if (p.id != id || p.seated || t_s < p.t_from_s || t_s >= p.t_until_s) continue;
    p.seated = true;
    if (!seats_.release(id, p.t_from_s, &p.seat)) continue;
    p.flight.p0 += p.seat;
    spdlog::info(
        "ball {}: seat in the hand {:.1f} {:.1f} {:.1f} mm off the usual: its thrown flight moved by as much",
        id, 1e3 * p.seat.x(), 1e3 * p.seat.y(), 1e3 * p.seat.z());
  }
}

const BallPrior* BallBook::prior_for(int id, double t_s) const {
  const BallPrior* best = nullptr;
  for (const auto& p : priors_)
    if ((p.id == id || p.id < 0) && p.t_from_s <= t_s && t_s < p.t_until_s &&
        (!best || p.t_from_s > best->t_from_s))
      best = &p;
  return best;
}

void BallBook::add_throw_prior(int id, double t_release_s, const BallFlight& at_catch, double t_catch_s) {
  if (!cfg_.perception || cfg_.release_prior_sigma.minCoeff() <= 0) return;
  priors_.erase(std::remove_if(priors_.begin(), priors_.end(),
                               [&](const BallPrior& p) { return std::abs(p.t_from_s - t_release_s) < 0.1; }),
                priors_.end());
  priors_.push_back({at_catch, spread(cfg_.release_prior_sigma), t_release_s, t_catch_s + 0.05, id});
  while (priors_.size() > 4) priors_.erase(priors_.begin());
}

void BallBook::add_launch_prior(const BallFlight& from_launcher, double t_until_s) {
  if (!cfg_.perception || cfg_.launch_prior_sigma.minCoeff() <= 0) return;
  priors_.push_back({from_launcher, spread(cfg_.launch_prior_sigma), from_launcher.t0_s, t_until_s, -1});
}

bool BallBook::next_ball(double zc, double now_s, int* id, double* t_catch_s) const {
  double best = INFINITY;
  for (const auto& [bid, f] : balls_) {
    const double dt = time_to_descend_to(f, zc);
    if (dt < 0) continue;
    const double t = f.t0_s + dt;
    if (t > now_s + 0.02 && t < best) {
      best = t;
      *id = bid;
    }
  }
  *t_catch_s = best;
  return std::isfinite(best);
}

int BallBook::ball_in_hand(const Eigen::Vector3d& grasp, double now_s, double in_hand_m,
                           double held_recent_s) const {
  for (const auto& [id, f] : balls_)
    if ((f.position(now_s) - grasp).norm() < in_hand_m) return id;
  // a ball the state says is held (ground truth's phase, or perception's flag: out of the flights), seen
  // recently
  for (const auto& [id, f] : held_)
    if (now_s - f.t0_s < held_recent_s && (f.p0 - grasp).norm() < in_hand_m) return id;
  return -1;
}

std::vector<int> BallBook::take_fallen(double z_below_m, double z_band_floor_m) {
  fallen_line_z_ = z_below_m;
  std::vector<int> fallen;
  for (const auto& [id, f] : balls_)
    if (f.p0.z() < z_below_m && f.p0.z() > z_band_floor_m && f.v0.z() < 0 && !fallen_.count(id))
      fallen.push_back(id);
  for (const int id : fallen) {
    balls_.erase(id);
    cov_.erase(id);
    fallen_.insert(id);
  }
  return fallen;
}

bool BallBook::settled(int id, double t_catch_s, double now_s, double lead_s) const {
  const auto it = cov_.find(id);
  if (it == cov_.end()) return true;
  return settled_for_catch(it->second, balls_.at(id).t0_s, t_catch_s, now_s, cfg_.settle_sigma_m, lead_s);
}

double BallBook::catch_sigma(int id, double t_catch_s) const {
  const auto it = cov_.find(id);
  return it == cov_.end() ? 0.0 : predicted_position_sigma(it->second, t_catch_s - balls_.at(id).t0_s);
}

const BallFlight* BallBook::measured(int id) const {
  const auto it = measured_.find(id);
  return it == measured_.end() ? nullptr : &it->second;
}

double BallBook::fused_d2(int id) const {
  const auto it = fused_d2_.find(id);
  return it == fused_d2_.end() ? -1 : it->second;
}

}  // namespace juggler::planner

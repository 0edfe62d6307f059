#include "daemon/planner/ball_gate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace juggler::planner {

namespace {
constexpr double kFarFactor = 16;  //!< beyond 16 chi2_max (4x the distance) the prior is another flight
}  // namespace

double predicted_position_sigma(const Matrix6d& P, double dt_s) {
  const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() +
                            dt_s * (P.topRightCorner<3, 3>() + P.bottomLeftCorner<3, 3>()) +
                            dt_s * dt_s * P.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d Ss = 0.5 * (S + S.transpose());
  if (!Ss.allFinite()) return INFINITY;
  const double worst =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ss, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  return std::sqrt(std::max(0.0, worst));
}

bool settled_for_catch(const Matrix6d& P, double t_meas_s, double t_catch_s, double now_s, double sigma_max_m,
                       double lead_s) {
  if (t_catch_s - now_s <= lead_s) return true;
  return predicted_position_sigma(P, t_catch_s - t_meas_s) <= sigma_max_m;
}

FusedBall fuse_with_prior(const BallFlight& measured, const Matrix6d& P_meas, const BallFlight& prior,
                          const Matrix6d& P_prior, double chi2_max) {
  FusedBall out;
  out.flight = measured;
  out.P = P_meas;
  if (!P_meas.allFinite() || !P_prior.allFinite() || P_meas.isZero(0)) return out;
  const double dt = measured.t0_s - prior.t0_s;
  Matrix6d F = Matrix6d::Identity();
  F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  Matrix6d Pn = F * P_prior * F.transpose();
  Eigen::Matrix<double, 6, 1> xn, xm;
  xn << prior.position(measured.t0_s), prior.velocity(measured.t0_s);
  xm << measured.p0, measured.v0;
  const Eigen::Matrix<double, 6, 1> e = xm - xn;
  Eigen::LDLT<Matrix6d> S(Pn + P_meas);
  if (S.info() != Eigen::Success) return out;
  out.mahalanobis2 = e.dot(S.solve(e));
  if (!std::isfinite(out.mahalanobis2) || out.mahalanobis2 > kFarFactor * chi2_max) return out;
  if (out.mahalanobis2 > chi2_max) {
    // farther than the prior allows: the release was worse than usual; widen the prior until the two agree at
    // chi2_max (a gradual hand-over to the measurement, not a jump), and drop it when far off
    Pn *= out.mahalanobis2 / chi2_max;
    S.compute(Pn + P_meas);
    if (S.info() != Eigen::Success) return out;
  }
  const Matrix6d K = S.solve(Pn).transpose();  // Pn (Pn + Pm)^-1 (both symmetric)
  const Eigen::Matrix<double, 6, 1> x = xn + K * e;
  out.flight = BallFlight{x.head<3>(), x.tail<3>(), measured.t0_s};
  out.P = (Matrix6d::Identity() - K) * Pn;
  out.P = 0.5 * (out.P + out.P.transpose());
  out.used_prior = true;
  return out;
}

Eigen::Vector3d seat_in_hand(const Eigen::Vector3d& ball, const Eigen::Vector3d& grasp,
                             const Eigen::Vector3d& closing_axis) {
  const Eigen::Vector3d d = ball - grasp;
  return d - closing_axis * closing_axis.dot(d);
}

void SeatTracker::observe(int id, double t_s, const Eigen::Vector3d& seat_m) {
  if (!seat_m.allFinite()) return;
  newest_[id] = Seen{t_s, seat_m};
}

bool SeatTracker::release(int id, double t_release_s, Eigen::Vector3d* deviation_m) {
  deviation_m->setZero();
  const auto it = newest_.find(id);
  if (it == newest_.end() || it->second.t_s < t_release_s - window_s_ || it->second.t_s > t_release_s + 0.02)
    return false;
  const Eigen::Vector3d seat = it->second.seat;
  newest_.erase(it);
  if (releases_ == 0) mean_ = seat;
  *deviation_m = seat - mean_;
  mean_ += gain_ * (seat - mean_);
  ++releases_;
  return true;
}

}  // namespace juggler::planner

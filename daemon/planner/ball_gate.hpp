// When a measured ball state is good enough to plan a catch from (perception in the loop): the state's
// covariance, carried along the ballistic flight to the catch, against the catch's few-mm box.
#pragma once

#include <Eigen/Core>

#include "ballistics.hpp"

namespace juggler::planner {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

//! 1-sigma [m] along the worst axis of the ball's position predicted dt_s after the state, from the state's
//! covariance P (position [m], velocity [m/s], world). Ballistic with known gravity: p(dt) = p + v dt, so the
//! position covariance is Ppp + dt (Ppv + Pvp) + dt^2 Pvv (no process noise: the estimate's own spread).
double predicted_position_sigma(const Matrix6d& P, double dt_s);

//! True when a catch at t_catch_s may be planned from a state measured at t_meas_s with covariance P:
//! its predicted catch point is within sigma_max_m (1-sigma, worst axis), or the catch is no more than
//! lead_s after now_s (no time to wait for a better estimate: plan with what there is). A state without
//! covariance (ground truth: P = 0) is always settled.
bool settled_for_catch(const Matrix6d& P, double t_meas_s, double t_catch_s, double now_s, double sigma_max_m,
                       double lead_s);

//! A measured ball state fused with what the plan in force expects of that ball.
struct FusedBall {
  BallFlight flight;               //!< at the measurement's time
  Matrix6d P = Matrix6d::Zero();   //!< its covariance
  double mahalanobis2 = 0;         //!< measurement vs prior, squared (6 dof)
  bool used_prior = false;         //!< false: the measurement alone (exact, or too far from the prior)
};

//! The expected flight `prior` (covariance P_prior at prior.t0_s: how repeatable a release is) and a measured
//! state (covariance P_meas at measured.t0_s) of the same ball, combined at the measurement's time (the prior
//! carried ballistically: a Kalman update of the prior by the measurement). Farther apart than chi2_max
//! (squared Mahalanobis distance, 6 dof) the prior is widened until they agree at chi2_max (a worse release
//! than usual hands over to the measurement gradually); beyond 16 chi2_max (the prior is another flight) and
//! for a measurement without covariance (ground truth) the measurement is taken alone.
FusedBall fuse_with_prior(const BallFlight& measured, const Matrix6d& P_meas, const BallFlight& prior,
                          const Matrix6d& P_prior, double chi2_max);

}  // namespace juggler::planner

// When a measured ball state is good enough to plan a catch from (perception in the loop): the state's
// covariance, carried along the ballistic flight to the catch, against the catch's few-mm box.
#pragma once

#include <Eigen/Core>
#include <map>

#include "daemon/planner/ballistics.hpp"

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
  BallFlight flight;              //!< at the measurement's time
  Matrix6d P = Matrix6d::Zero();  //!< its covariance
  double mahalanobis2 = 0;        //!< measurement vs prior, squared (6 dof)
  bool used_prior = false;        //!< false: the measurement alone (exact, or too far from the prior)
};

//! The expected flight `prior` (covariance P_prior at prior.t0_s: how repeatable a release is) and a measured
//! state (covariance P_meas at measured.t0_s) of the same ball, combined at the measurement's time (the prior
//! carried ballistically: a Kalman update of the prior by the measurement). Farther apart than chi2_max
//! (squared Mahalanobis distance, 6 dof) the prior is widened until they agree at chi2_max (a worse release
//! than usual hands over to the measurement gradually); beyond 16 chi2_max (the prior is another flight) and
//! for a measurement without covariance (ground truth) the measurement is taken alone.
FusedBall fuse_with_prior(const BallFlight& measured, const Matrix6d& P_meas, const BallFlight& prior,
                          const Matrix6d& P_prior, double chi2_max);

//! Where a caught ball sits in the hand, learnt from perception's held ball, for the flight it is thrown on.
//! A ball caught off the pads' centre sits off the grasp point and leaves the hand from there: its flight is
//! that much off the planned one (perception in the loop, 53 throws: where the ball reached the catch height
//! across the pads against where it left the fingers, correlation 0.90; perception's held ball before the
//! release against the truth there, correlation 0.98, 1.1 mm sd). The mean seat is part of the release error
//! that the aim correction learns (so is perception's few-mm bias on a held ball), so a throw's expected
//! flight moves by this release's seat less the mean of the earlier releases' seats. The seat of a held ball
//! seen at `ball` [m] in a hand whose grasp point is `grasp` and whose fingers close along `closing_axis`
//! (unit, world): its offset from the grasp point less the part along the closing axis (the closing fingers
//! centre the ball there; perception's held ball is a few mm off along it, where the fingers hide it). Along
//! the pads and the gripper axis the ball stays where it was caught.
Eigen::Vector3d seat_in_hand(const Eigen::Vector3d& ball, const Eigen::Vector3d& grasp,
                             const Eigen::Vector3d& closing_axis);

class SeatTracker {
 public:
  //! mean_gain: share of each release's seat taken into the mean; window_s: a seat seen longer before the
  //! release than this is not the release's.
  explicit SeatTracker(double mean_gain = 0.2, double window_s = 0.1)
      : gain_(mean_gain), window_s_(window_s) {}
  //! Ball `id` seen held at t_s, seat_m [m] from the grasp point (world axes).
  void observe(int id, double t_s, const Eigen::Vector3d& seat_m);
  //! Ball `id` left the hand at t_release_s: its newest seat seen within window_s before (and not after
  //! t_release_s + 0.02 s), less the mean seat of the releases before; the mean then takes it in. False (and
  //! zero) when no seat was seen; zero for the first release (no mean yet).
  bool release(int id, double t_release_s, Eigen::Vector3d* deviation_m);
  bool has_mean() const { return releases_ > 0; }
  const Eigen::Vector3d& mean() const { return mean_; }

 private:
  struct Seen {
    double t_s = 0;
    Eigen::Vector3d seat = Eigen::Vector3d::Zero();
  };
  double gain_, window_s_;
  std::map<int, Seen> newest_;
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero();
  int releases_ = 0;
};

}  // namespace juggler::planner

// The settle gate: a catch is planned from a measured ball state once its predicted catch point is good
// to a few mm, or when there is no time left to wait.
#include <gtest/gtest.h>

#include <cmath>

#include "daemon/planner/ball_gate.hpp"

using namespace juggler::planner;

namespace {

//! Per-axis position sigma sp [m] and velocity sigma sv [m/s], correlation rho between p and v on each axis.
Matrix6d state_cov(const Eigen::Vector3d& sp, const Eigen::Vector3d& sv, double rho = 0) {
  Matrix6d P = Matrix6d::Zero();
  for (int k = 0; k < 3; ++k) {
    P(k, k) = sp(k) * sp(k);
    P(k + 3, k + 3) = sv(k) * sv(k);
    P(k, k + 3) = P(k + 3, k) = rho * sp(k) * sv(k);
  }
  return P;
}

}  // namespace

TEST(BallGate, PredictedSigmaGrowsWithTheVelocitySpreadAlongTheWorstAxis) {
  EXPECT_EQ(predicted_position_sigma(Matrix6d::Zero(), 0.3), 0.0);
  // 1 mm position, 20 mm/s velocity in y (the worst axis), uncorrelated: sqrt(1 + (20 * 0.25)^2) mm
  const Matrix6d P = state_cov({0.001, 0.001, 0.001}, {0.005, 0.020, 0.010});
  EXPECT_NEAR(predicted_position_sigma(P, 0.0), 0.001, 1e-12);
  EXPECT_NEAR(predicted_position_sigma(P, 0.25), std::hypot(0.001, 0.020 * 0.25), 1e-12);
  // a filter's position and velocity errors are positively correlated: they add
  const Matrix6d Pc = state_cov({0.001, 0.001, 0.001}, {0.0, 0.020, 0.0}, 0.8);
  EXPECT_NEAR(predicted_position_sigma(Pc, 0.25),
              std::sqrt(1e-6 + 2 * 0.25 * 0.8 * 0.001 * 0.020 + std::pow(0.005, 2)), 1e-12);
  // a rotated covariance (the worst direction off the axes) is found
  Matrix6d Pr = Matrix6d::Zero();
  Pr.topLeftCorner<3, 3>() << 2e-6, 1e-6, 0, 1e-6, 2e-6, 0, 0, 0, 1e-7;
  EXPECT_NEAR(predicted_position_sigma(Pr, 0.0), std::sqrt(3e-6), 1e-12);
  Matrix6d bad = P;
  bad(4, 4) = NAN;
  EXPECT_FALSE(std::isfinite(predicted_position_sigma(bad, 0.1)));
}

TEST(BallGate, WaitsForASettledTrackUnlessTheCatchIsNear) {
  const double sigma_max = 0.003, lead = 0.22;
  // ground truth (no covariance) is always settled
  EXPECT_TRUE(settled_for_catch(Matrix6d::Zero(), 1.0, 1.35, 1.0, sigma_max, lead));
  // just after a release: 2 mm, 0.2 m/s -> 70 mm at a catch 0.35 s ahead: wait
  const Matrix6d fresh = state_cov({0.002, 0.002, 0.002}, {0.2, 0.2, 0.2});
  EXPECT_FALSE(settled_for_catch(fresh, 1.0, 1.35, 1.0, sigma_max, lead));
  // the same estimate with the catch within the lead: plan with it (the arm needs the time)
  EXPECT_TRUE(settled_for_catch(fresh, 1.0, 1.2, 1.0, sigma_max, lead));
  // ten frames later (measured at 1.13): 1.3 mm, 8 mm/s -> 2.3 mm at the catch 0.22 s after the state
  const Matrix6d settled = state_cov({0.0013, 0.0013, 0.0013}, {0.008, 0.008, 0.008});
  EXPECT_TRUE(settled_for_catch(settled, 1.13, 1.35, 1.12, sigma_max, 0.1));
  // an old state (measured long before now) is carried over the whole time to the catch
  EXPECT_FALSE(settled_for_catch(settled, 0.9, 1.35, 1.12, sigma_max, 0.1));
  // non-finite covariance: never settled before the lead, settled (nothing better to wait for) within it
  Matrix6d bad = settled;
  bad(3, 3) = NAN;
  EXPECT_FALSE(settled_for_catch(bad, 1.13, 1.35, 1.12, sigma_max, 0.1));
  EXPECT_TRUE(settled_for_catch(bad, 1.13, 1.35, 1.30, sigma_max, 0.1));
}

namespace {

Eigen::Matrix<double, 6, 1> state_of(const BallFlight& f, double t) {
  Eigen::Matrix<double, 6, 1> x;
  x << f.position(t), f.velocity(t);
  return x;
}

}  // namespace

TEST(BallGate, MeasurementWithoutCovarianceIsTakenAlone) {
  const BallFlight prior{{0.85, 0.04, 0.49}, {0.0, 0.1, -1.7}, 2.0};
  const BallFlight truth{{0.86, 0.05, 0.80}, {0.02, 0.1, 1.0}, 1.8};
  const auto f = fuse_with_prior(truth, Matrix6d::Zero(), prior,
                                 state_cov({0.003, 0.003, 0.003}, {0.03, 0.03, 0.03}), 22.5);
  EXPECT_FALSE(f.used_prior);
  EXPECT_EQ(f.flight.p0, truth.p0);
  EXPECT_EQ(f.flight.v0, truth.v0);
}

TEST(BallGate, PriorStatedAtTheCatchIsCarriedBackAndWeighed) {
  // the planned flight, its spread stated at its catch (t = 2.0); the ball really flies 2 mm beside it
  const BallFlight planned{{0.85, 0.04, 0.49}, {0.0, 0.1, -1.7}, 2.0};
  const BallFlight real{planned.p0 + Eigen::Vector3d(0.002, 0, 0), planned.v0, 2.0};
  const Matrix6d Pn = state_cov({0.003, 0.003, 0.003}, {0.03, 0.03, 0.03});
  // a measurement 0.3 s before the catch, exact but with a large stated spread (a track just off the fingers)
  const double tm = 1.7;
  const BallFlight meas{real.position(tm), real.velocity(tm), tm};
  const Matrix6d Pm = state_cov({0.003, 0.003, 0.003}, {0.2, 0.2, 0.2});
  const auto f = fuse_with_prior(meas, Pm, planned, Pn, 22.5);
  ASSERT_TRUE(f.used_prior);
  EXPECT_DOUBLE_EQ(f.flight.t0_s, tm);
  // the fused catch lies between the two, nearer the prior (the measurement's velocity is worth little)
  const double x_catch = f.flight.position(2.0).x() - planned.p0.x();
  EXPECT_GT(x_catch, 0.0);
  EXPECT_LT(x_catch, 0.001);
  // and is more certain at the catch than either alone
  EXPECT_LT(predicted_position_sigma(f.P, 2.0 - tm), 0.003);
  EXPECT_LT(predicted_position_sigma(f.P, 2.0 - tm), predicted_position_sigma(Pm, 2.0 - tm));
  EXPECT_LT(f.mahalanobis2, 1.0);
  // an equally certain, consistent pair: the mean is halfway and the covariance halves (a Kalman update)
  const auto h = fuse_with_prior(BallFlight{real.p0, real.v0, 2.0}, Pn, planned, Pn, 22.5);
  ASSERT_TRUE(h.used_prior);
  EXPECT_NEAR((state_of(h.flight, 2.0) - 0.5 * (state_of(real, 2.0) + state_of(planned, 2.0))).norm(), 0,
              1e-12);
  EXPECT_NEAR((h.P - 0.5 * Pn).norm(), 0, 1e-15);
}

TEST(BallGate, ReleaseWorseThanUsualHandsOverToTheMeasurement) {
  const BallFlight planned{{0.85, 0.04, 0.49}, {0.0, 0.1, -1.7}, 2.0};
  const Matrix6d Pn = state_cov({0.003, 0.003, 0.003}, {0.03, 0.03, 0.03});
  const Matrix6d Pm = state_cov({0.0015, 0.0015, 0.0015}, {0.02, 0.02, 0.02});
  const double tm = 1.8;
  auto fused_offset = [&](double off_m) {
    const BallFlight real{planned.p0 + Eigen::Vector3d(off_m, 0, 0), planned.v0, 2.0};
    const auto f =
        fuse_with_prior(BallFlight{real.position(tm), real.velocity(tm), tm}, Pm, planned, Pn, 22.5);
    return std::make_pair(f, f.flight.position(2.0).x() - planned.p0.x());
  };
  // 4 mm off: within the prior, weighed in (the measurement, 0.2 s ahead, is worth about as much as the
  // prior)
  const auto [near, x_near] = fused_offset(0.004);
  EXPECT_TRUE(near.used_prior);
  EXPECT_LE(near.mahalanobis2, 22.5);
  EXPECT_GT(x_near, 0.001);
  EXPECT_LT(x_near, 0.003);
  // 50 mm off: beyond chi2_max, the prior is widened: the result follows the measurement more than the prior
  const auto [mid, x_mid] = fused_offset(0.05);
  EXPECT_TRUE(mid.used_prior);
  EXPECT_GT(mid.mahalanobis2, 22.5);
  EXPECT_GT(x_mid, 0.025);
  EXPECT_LT(x_mid, 0.05);
  // the hand-over is gradual: the estimate grows with the real offset
  EXPECT_GT(fused_offset(0.015).second, x_near);
  EXPECT_GT(fused_offset(0.03).second, fused_offset(0.015).second);
  EXPECT_GT(x_mid, fused_offset(0.03).second);
  // 0.2 m off: another flight (beyond 16 chi2_max), the measurement alone
  const auto [far, x_far] = fused_offset(0.2);
  EXPECT_FALSE(far.used_prior);
  EXPECT_NEAR(x_far, 0.2, 1e-9);
}

// A held ball's seat: along the closing axis the fingers centre it (what perception sees off there is
// dropped), along the pads and the gripper axis it is kept.
TEST(BallGate, SeatInHandDropsTheClosingAxis) {
  const Eigen::Vector3d grasp(0.85, 0.0, 0.49);
  const Eigen::Vector3d closing = Eigen::Vector3d(1, 1, 0).normalized();
  const Eigen::Vector3d along_pads = Eigen::Vector3d(-1, 1, 0).normalized();
  const Eigen::Vector3d ball = grasp + 0.003 * closing + 0.007 * along_pads + Eigen::Vector3d(0, 0, -0.002);
  const Eigen::Vector3d seat = seat_in_hand(ball, grasp, closing);
  EXPECT_NEAR(seat.dot(closing), 0.0, 1e-12);
  EXPECT_NEAR(seat.dot(along_pads), 0.007, 1e-12);
  EXPECT_NEAR(seat.z(), -0.002, 1e-12);
}

// The seat at a release, less the mean of the earlier releases': zero at the first release; a ball seen only
// long before the release (or after it) gives nothing; the mean follows the seats.
TEST(BallGate, SeatTrackerGivesTheReleaseSeatLessTheUsualOne) {
  SeatTracker st(0.5, 0.1);
  Eigen::Vector3d dev;
  EXPECT_FALSE(st.release(3, 1.0, &dev));  // never seen held
  EXPECT_TRUE(dev.isZero());
  st.observe(3, 0.90, Eigen::Vector3d(0, 0.001, 0));
  st.observe(3, 0.98, Eigen::Vector3d(0, 0.004, 0));  // the newest before the release counts
  ASSERT_TRUE(st.release(3, 1.0, &dev));
  EXPECT_TRUE(dev.isZero());  // the first release: no mean yet (the aim correction has it)
  EXPECT_NEAR(st.mean().y(), 0.004, 1e-12);
  st.observe(3, 1.79, Eigen::Vector3d(0, 0.010, 0));
  ASSERT_TRUE(st.release(3, 1.8, &dev));
  EXPECT_NEAR(dev.y(), 0.006, 1e-12);        // 10 mm against the usual 4 mm
  EXPECT_NEAR(st.mean().y(), 0.007, 1e-12);  // the mean takes half of it in
  EXPECT_FALSE(st.release(3, 1.8, &dev));    // that seat was used: the next release needs a new one
  st.observe(3, 2.0, Eigen::Vector3d(0, 0.02, 0));
  EXPECT_FALSE(st.release(3, 2.5, &dev));  // seen 0.5 s before the release: not this release's seat
  st.observe(3, 3.1, Eigen::Vector3d(0, 0.02, 0));
  EXPECT_FALSE(st.release(3, 3.0, &dev));  // seen after it (caught again)
  EXPECT_NEAR(st.mean().y(), 0.007, 1e-12);
}

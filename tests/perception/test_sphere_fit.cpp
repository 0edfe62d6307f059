// Known-radius sphere fit on synthetic partial clouds, with noise and outliers.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "daemon/perception/sphere_fit.hpp"

using namespace juggler::perception;

namespace {

// Points of the cap of a sphere (centre c, radius r) seen from `eye`, within `half_angle` of the direction to
// the eye, optionally cut by a plane (the gripper hides part of the ball).
Points cap(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& eye, double half_angle, int n,
           double sigma, std::mt19937& rng, bool cut = false) {
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d axis = (eye - c).normalized();
  Points pts;
  while (static_cast<int>(pts.size()) < n) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d.normalize();
    if (std::acos(d.dot(axis)) > half_angle) continue;
    if (cut && d.z() < 0) continue;
    pts.push_back(c + r * d + sigma * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return pts;
}

}  // namespace

TEST(SphereFit, ThreePointCentres) {
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  const double r = 0.02;
  const Eigen::Vector3d a = c + r * Eigen::Vector3d(1, 0, 0), b = c + r * Eigen::Vector3d(0, 1, 0),
                        d = c + r * Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d c1, c2;
  ASSERT_TRUE(sphere_centers_through(a, b, d, r, c1, c2));
  EXPECT_LT(std::min((c1 - c).norm(), (c2 - c).norm()), 1e-12);
  EXPECT_FALSE(sphere_centers_through(a, b, d, 0.005, c1, c2));  // radius smaller than the circumcircle
}

TEST(SphereFit, PartialCapsWithoutNoiseAreExact) {
  std::mt19937 rng(3);
  const Eigen::Vector3d c(0.4, 0.1, 1.2), eye(2.0, 0.0, 1.3);
  SphereFitParams prm;
  for (double half_angle : {0.3, 0.7, 1.5}) {
    const Points pts = cap(c, 0.02, eye, half_angle, 40, 0.0, rng);
    const SphereFit f = fit_sphere_ransac(pts, eye, prm, rng);
    ASSERT_TRUE(f.ok);
    EXPECT_LT((f.center - c).norm(), 1e-6) << "half angle " << half_angle;
    EXPECT_EQ(f.num_inliers, 40);
  }
}

TEST(SphereFit, NoisyHalfHiddenCapWithOutliers) {
  std::mt19937 rng(7);
  const Eigen::Vector3d c(0.4, 0.1, 1.2), eye(2.0, 0.0, 1.3);
  SphereFitParams prm;
  prm.inlier_threshold_m = 0.006;
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Points pts = cap(c, 0.02, eye, 1.4, 60, 0.0015, rng, /*cut=*/true);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    std::vector<int> truth(pts.size());
    for (std::size_t k = 0; k < truth.size(); ++k) truth[k] = static_cast<int>(k);
    const SphereFit oracle = refine_sphere(pts, truth, c, prm);  // knows which points are the ball's
    for (int k = 0; k < 15; ++k) pts.push_back(c + Eigen::Vector3d(u(rng), u(rng), u(rng)));  // 20% outliers
    const SphereFit f = fit_sphere_ransac(pts, eye, prm, rng);
    ASSERT_TRUE(f.ok);
    const double e = (f.center - c).norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, (oracle.center - c).norm() + 0.0007) << "trial " << trial;  // outliers cost little
    EXPECT_GE(f.num_inliers, 55);
  }
  EXPECT_LT(worst, 0.003);  // 1.5 mm noise per point, half of the cap hidden
}

TEST(SphereFit, CovarianceReflectsNoiseAndTooFewPointsFail) {
  std::mt19937 rng(11);
  const Eigen::Vector3d c(0, 0, 1), eye(2, 0, 1);
  SphereFitParams prm;
  const Points clean = cap(c, 0.02, eye, 1.2, 50, 0.0, rng);
  const Points noisy = cap(c, 0.02, eye, 1.2, 50, 0.002, rng);
  prm.inlier_threshold_m = 0.01;
  const SphereFit a = fit_sphere_ransac(clean, eye, prm, rng), b = fit_sphere_ransac(noisy, eye, prm, rng);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_GT(b.covariance.trace(), 4 * a.covariance.trace());
  EXPECT_FALSE(fit_sphere_ransac(Points(clean.begin(), clean.begin() + 3), eye, prm, rng).ok);
}

// Two cameras' caps of one ball, one near with little noise and one far with four times its sigma: weighted
// by the points' variances the fit is nearer the centre than the plain one (over 200 seeded trials), and its
// covariance matches the spread of the weighted centres (within a factor 2 on the trace).
TEST(SphereFit, WeightedByPointNoiseBeatsThePlainFitAndStatesItsSpread) {
  std::mt19937 rng(11);
  const Eigen::Vector3d c(0.85, 0.03, 0.55), near_eye(2.0, 0.0, 1.3), far_eye(-0.4, 1.39, 1.1);
  const double s_near = 0.001, s_far = 0.004;
  SphereFitParams prm;
  double e2_plain = 0, e2_weighted = 0, trace_cov = 0;
  const int trials = 200;
  for (int k = 0; k < trials; ++k) {
    Points pts = cap(c, 0.02, near_eye, 1.0, 30, s_near, rng);
    const Points far = cap(c, 0.02, far_eye, 1.0, 30, s_far, rng);
    pts.insert(pts.end(), far.begin(), far.end());
    std::vector<double> var(30, s_near * s_near);
    var.resize(60, s_far * s_far);
    const SphereFit plain = refine_sphere(pts, {}, c + Eigen::Vector3d(0.003, 0, 0), prm);
    const SphereFit weighted = refine_sphere(pts, {}, c + Eigen::Vector3d(0.003, 0, 0), prm, &var);
    ASSERT_TRUE(plain.ok && weighted.ok);
    e2_plain += (plain.center - c).squaredNorm();
    e2_weighted += (weighted.center - c).squaredNorm();
    trace_cov += weighted.covariance.trace();
  }
  EXPECT_LT(e2_weighted, 0.6 * e2_plain)
      << "rms plain " << std::sqrt(e2_plain / trials) << " weighted " << std::sqrt(e2_weighted / trials);
  const double ratio = (trace_cov / trials) / (e2_weighted / trials);
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
  // wrong-sized variances are ignored (the plain fit)
  const Points pts = cap(c, 0.02, near_eye, 1.0, 30, s_near, rng);
  const std::vector<double> short_var(5, 1e-6);
  EXPECT_EQ(refine_sphere(pts, {}, c, prm, &short_var).center, refine_sphere(pts, {}, c, prm).center);
}

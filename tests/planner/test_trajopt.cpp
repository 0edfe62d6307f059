#include <gtest/gtest.h>

#include <random>

#include "daemon/planner/trajopt.hpp"

using namespace juggler;
using namespace juggler::planner;

namespace {
JointLimits limits(double v, double a) {
  JointLimits L;
  L.q_lower = JointVector::Constant(-2.5);
  L.q_upper = JointVector::Constant(2.5);
  L.qd_max = JointVector::Constant(v);
  L.qdd_max = JointVector::Constant(a);
  return L;
}
Boundary random_boundary(std::mt19937& rng, double q, double v, double a) {
  std::uniform_real_distribution<double> u(-1, 1);
  Boundary b;
  for (int j = 0; j < kNumJoints; ++j) {
    b.q(j) = q * u(rng);
    b.qd(j) = v * u(rng);
    b.qdd(j) = a * u(rng);
  }
  return b;
}
// max over dense samples of |value| / limit
double dense_ratio(const BSpline& s, const JointLimits& L) {
  double r = 0;
  for (double t = 0; t <= s.t_end(); t += 1e-3) {
    const auto x = s.evaluate(t, 2);
    for (int j = 0; j < kNumJoints; ++j) {
      r = std::max(r, std::abs(x.qd(j)) / L.qd_max(j));
      r = std::max(r, std::abs(x.qdd(j)) / L.qdd_max(j));
      r = std::max(r, std::abs(x.q(j)) / L.q_upper(j));
    }
  }
  return r;
}
}  // namespace

TEST(TrajOpt, BoundaryConditionsMetTo1e6) {
  std::mt19937 rng(3);
  const auto L = limits(10, 60);
  for (int trial = 0; trial < 20; ++trial) {
    const auto a = random_boundary(rng, 1.0, 2.0, 5.0), b = random_boundary(rng, 1.0, 2.0, 5.0);
    const double T = 0.4 + 0.05 * trial;
    const auto r = solve_segment(T, a, b, L);
    ASSERT_TRUE(r.ok) << r.why;
    const auto s0 = r.spline.evaluate(0, 2), s1 = r.spline.evaluate(T, 2);
    EXPECT_LT((s0.q - a.q).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((s0.qd - a.qd).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((s0.qdd - a.qdd).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((s1.q - b.q).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((s1.qd - b.qd).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((s1.qdd - b.qdd).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LE(dense_ratio(r.spline, L), 1.0);
  }
}

TEST(TrajOpt, NloptRepairsHullViolationsAndLimitsHoldAtDenseSamples) {
  // a long sweep at a tight speed limit: the unconstrained optimum overshoots, NLopt brings it inside
  const auto L = limits(2.0, 15);
  Boundary a, b;
  a.q.setConstant(0.5);
  b.q.setConstant(0.5);
  a.qd.setConstant(1.8);
  b.qd.setConstant(-1.8);
  TrajOptOptions o;  // the seed's cost alone (path length): it turns around as sharply as it can
  o.w_accel_s2 = 0;
  o.knot_spacing_s = 0.02;
  o.repair = false;
  const auto unconstrained = solve_segment(1.2, a, b, L, o);
  EXPECT_FALSE(unconstrained.ok);  // the KKT optimum alone breaks a hull limit
  o.repair = true;
  o.nlopt_max_time_s = 1.0;
  const auto r = solve_segment(1.2, a, b, L, o);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_TRUE(r.used_nlopt);
  EXPECT_LE(dense_ratio(r.spline, L), 1.0);
  const auto s1 = r.spline.evaluate(1.2, 2);
  EXPECT_LT((s1.q - b.q).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((s1.qd - b.qd).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(TrajOpt, InfeasibleReportsTheBindingLimit) {
  const auto L = limits(1.0, 5);
  Boundary a, b;
  a.q.setConstant(-1.0);
  b.q.setConstant(1.0);
  const auto r = solve_segment(0.5, a, b, L);  // 2 rad in 0.5 s at 1 rad/s: impossible
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.binding == LimitKind::Velocity || r.binding == LimitKind::Acceleration)
      << limit_name(r.binding);
  EXPECT_GE(r.binding_joint, 0);
  EXPECT_FALSE(r.why.empty());
}

TEST(TrajOpt, FreeEndPositionStopsAtRest) {
  const auto L = limits(3, 20);
  Boundary a;
  a.qd.setConstant(1.0);
  Boundary b;
  b.has_q = false;
  const auto r = solve_segment(0.8, a, b, L);
  ASSERT_TRUE(r.ok) << r.why;
  const auto s1 = r.spline.evaluate(0.8, 2);
  EXPECT_LT(s1.qd.norm(), 1e-6);
  EXPECT_LT(s1.qdd.norm(), 1e-6);
}

TEST(TrajOpt, FitSamplesReproducesASmoothPath) {
  std::vector<double> t;
  std::vector<JointVector> q;
  for (int k = 0; k <= 20; ++k) {
    t.push_back(1.0 + 0.005 * k);
    q.push_back(JointVector::Constant(std::sin(t.back())));
  }
  const auto s = fit_samples(t, q, 5, 8);
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(s.evaluate(t[k] - 1.0).q(0), q[k](0), 1e-9);
}

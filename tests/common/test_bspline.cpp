#include <gtest/gtest.h>

#include <random>

#include "daemon/common/bspline.hpp"

using juggler::BSpline;

namespace {

BSpline random_spline(int degree, int n, double duration, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0, 1);
  BSpline::ControlPoints P(n, juggler::kNumJoints);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < juggler::kNumJoints; ++j) P(i, j) = nd(rng);
  return BSpline(degree, BSpline::uniform_knots(degree, n, duration), P);
}

}  // namespace

TEST(BSpline, DerivativesMatchCentralDifferences) {
  for (int degree : {3, 4, 5}) {
    const auto s = random_spline(degree, 12, 1.3, 7 + degree);
    const double h = 1e-5;
    for (double t = 0.01; t < 1.29; t += 0.037) {
      const auto a = s.evaluate(t, 3);
      const auto p = s.evaluate(t + h, 3), m = s.evaluate(t - h, 3);
      EXPECT_LT((a.qd - (p.q - m.q) / (2 * h)).norm(), 1e-5 * (1 + a.qd.norm())) << "t=" << t;
      EXPECT_LT((a.qdd - (p.qd - m.qd) / (2 * h)).norm(), 1e-4 * (1 + a.qdd.norm())) << "t=" << t;
      if (degree >= 4) {
        EXPECT_LT((a.qddd - (p.qdd - m.qdd) / (2 * h)).norm(), 1e-3 * (1 + a.qddd.norm()));
      }
    }
  }
}

TEST(BSpline, ClampedEndsInterpolateControlPoints) {
  const auto s = random_spline(5, 10, 2.0, 3);
  EXPECT_LT((s.evaluate(0).q - s.control_points().row(0).transpose()).norm(), 1e-12);
  EXPECT_LT((s.evaluate(2.0).q - s.control_points().row(9).transpose()).norm(), 1e-12);
  // Clamped outside the span.
  EXPECT_LT((s.evaluate(5.0).q - s.evaluate(2.0).q).norm(), 1e-12);
}

TEST(BSpline, DerivativeSplineAgreesWithAnalyticDerivative) {
  const auto s = random_spline(5, 11, 0.8, 11);
  const auto d = s.derivative();
  EXPECT_EQ(d.degree(), 4);
  for (double t = 0; t <= 0.8; t += 0.05) EXPECT_LT((d.evaluate(t, 0).q - s.evaluate(t, 1).qd).norm(), 1e-9);
}

TEST(BSpline, BasisRowReproducesEvaluation) {
  const auto s = random_spline(4, 9, 1.0, 5);
  for (double t : {0.0, 0.13, 0.5, 0.99, 1.0}) {
    const auto e = s.evaluate(t, 2);
    const juggler::JointVector* want[3] = {&e.q, &e.qd, &e.qdd};
    for (int k = 0; k <= 2; ++k) {
      const Eigen::RowVectorXd r = s.basis_row(t, k);
      const juggler::JointVector got = (r * s.control_points()).transpose();
      EXPECT_LT((got - *want[k]).norm(), 1e-9) << "t=" << t << " k=" << k;
    }
  }
}

TEST(BSpline, ValidateNamesTheDefect) {
  EXPECT_NE(BSpline::validate(5, {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1}, 6).find("knots"), std::string::npos);
  EXPECT_NE(BSpline::validate(3, {0, 0, 0, 0, 0.5, 0.4, 1, 1, 1, 1}, 6).find("decrease"), std::string::npos);
  EXPECT_NE(BSpline::validate(9, {}, 3).find("degree"), std::string::npos);
  EXPECT_EQ(BSpline::validate(3, BSpline::uniform_knots(3, 6, 1.0), 6), "");
  EXPECT_THROW(BSpline(3, {0, 0, 0, 0, 1, 1, 1}, BSpline::ControlPoints::Zero(4, 7)), std::invalid_argument);
}

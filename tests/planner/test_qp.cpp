#include <gtest/gtest.h>

#include <nlopt.hpp>
#include <random>

#include "daemon/planner/qp.hpp"
#include "daemon/planner/trajopt.hpp"

using namespace juggler;
using namespace juggler::planner;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

namespace {

// KKT conditions of min 1/2 z'Qz + c'z s.t. G z <= h at (z, lambda), all relative to the data's scale
struct Kkt {
  double primal = 0, dual = 0, complementarity = 0, stationarity = 0;
};
Kkt kkt(const Mat& Q, const Vec& c, const Mat& G, const Vec& h, const Vec& z, const Vec& lambda) {
  Kkt k;
  const Vec slack = h - G * z;
  for (int j = 0; j < G.rows(); ++j) {
    const double sc = G.row(j).norm() * (1 + z.norm()) + std::abs(h(j));
    k.primal = std::max(k.primal, -slack(j) / sc);
    k.dual = std::max(k.dual, -lambda(j));
    k.complementarity = std::max(k.complementarity, std::abs(lambda(j) * slack(j)) / sc);
  }
  const Vec grad = Q * z + c + G.transpose() * lambda;
  const double sc = 1 + (Q * z).cwiseAbs().maxCoeff() + c.cwiseAbs().maxCoeff();
  k.stationarity = grad.cwiseAbs().maxCoeff() / sc;
  return k;
}

Mat random_pd(std::mt19937& rng, int n) {
  std::normal_distribution<double> nd(0, 1);
  Mat M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = nd(rng);
  Mat Q = M.transpose() * M / n + 0.1 * Mat::Identity(n, n);
  return 0.5 * (Q + Q.transpose());
}

struct SlsqpData {
  const Mat* Q;
  const Vec* c;
  const Mat* G;
  const Vec* h;
};
double sl_cost(unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<SlsqpData*>(data);
  Eigen::Map<const Vec> zz(z, n);
  const Vec Qz = *d->Q * zz;
  if (grad) Eigen::Map<Vec>(grad, n) = Qz + *d->c;
  return 0.5 * zz.dot(Qz) + d->c->dot(zz);
}
void sl_ineq(unsigned m, double* result, unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<SlsqpData*>(data);
  Eigen::Map<const Vec> zz(z, n);
  Eigen::Map<Vec>(result, m) = *d->G * zz - *d->h;
  if (grad)
    for (unsigned i = 0; i < m; ++i)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = (*d->G)(i, j);
}
// NLopt SLSQP from z = 0; false unless it ends on its f or x tolerance at a feasible point
bool slsqp(const Mat& Q, const Vec& c, const Mat& G, const Vec& h, Vec* z, double* f) {
  SlsqpData data{&Q, &c, &G, &h};
  const unsigned n = static_cast<unsigned>(Q.rows());
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_min_objective(sl_cost, &data);
  std::vector<double> tol(G.rows(), 1e-12);
  opt.add_inequality_mconstraint(sl_ineq, &data, tol);
  opt.set_maxeval(5000);
  opt.set_ftol_rel(1e-14);
  opt.set_xtol_rel(1e-12);
  std::vector<double> x(n, 0.0);
  nlopt::result res = nlopt::FAILURE;
  try {
    res = opt.optimize(x, *f);
  } catch (const std::exception&) {
    return false;  // roundoff-limited: SLSQP gave up, nothing to compare
  }
  if (res != nlopt::FTOL_REACHED && res != nlopt::XTOL_REACHED && res != nlopt::SUCCESS) return false;
  *z = Eigen::Map<Vec>(x.data(), n);
  *f = sl_cost(n, x.data(), nullptr, &data);
  return ((G * *z - h).array() <= 1e-9 * (1 + h.cwiseAbs().array())).all();
}

}  // namespace

TEST(Qp, UnconstrainedOptimumWhenNoConstraintIsViolated) {
  std::mt19937 rng(3);
  const int n = 8;
  const Mat Q = random_pd(rng, n);
  Vec c = Vec::LinSpaced(n, -1, 1);
  Mat G = Mat::Identity(n, n);
  const Vec h = Vec::Constant(n, 1e3);  // far away
  const auto r = solve_qp(Q, c, G, h);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.active.empty());
  const Vec z_star = -Q.llt().solve(c);
  EXPECT_LT((r.z - z_star).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(r.objective, 0.5 * c.dot(z_star), 1e-12);
  EXPECT_EQ(r.lambda.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Qp, TwoDimensionalProblemSolvedByHand) {
  // min 1/2 (2 z1^2 + z2^2) - 5 z1 - z2 (unconstrained minimum (2.5, 1))
  // s.t. z1 + z2 <= 2, z1 <= 1.5, -z2 <= 0
  // by hand: both first rows active at (1.5, 0.5); Qz + c = (-2, -0.5) = -(l1 + l2, l1): l1 = 0.5, l2 = 1.5;
  // objective 1/2 (4.5 + 0.25) - 7.5 - 0.5 = -5.625
  Mat Q(2, 2);
  Q << 2, 0, 0, 1;
  Vec c(2);
  c << -5, -1;
  Mat G(3, 2);
  G << 1, 1, 1, 0, 0, -1;
  Vec h(3);
  h << 2, 1.5, 0;
  const auto r = solve_qp(Q, c, G, h);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_NEAR(r.z(0), 1.5, 1e-12);
  EXPECT_NEAR(r.z(1), 0.5, 1e-12);
  EXPECT_NEAR(r.lambda(0), 0.5, 1e-12);
  EXPECT_NEAR(r.lambda(1), 1.5, 1e-12);
  EXPECT_EQ(r.lambda(2), 0.0);
  EXPECT_NEAR(r.objective, -5.625, 1e-12);
  EXPECT_EQ(r.active.size(), 2u);
  EXPECT_GE(r.iterations, 2);
}

TEST(Qp, InfeasibleProblemsAreDetected) {
  Mat Q = Mat::Identity(2, 2);
  Vec c = Vec::Zero(2);
  {
    // z1 <= 0 and z1 >= 1
    Mat G(2, 2);
    G << 1, 0, -1, 0;
    Vec h(2);
    h << 0, -1;
    EXPECT_EQ(solve_qp(Q, c, G, h).status, QpStatus::Infeasible);
  }
  {
    // z1 + z2 <= -1 with z >= 0: the violated row is a combination of two active ones
    Mat G(3, 2);
    G << -1, 0, 0, -1, 1, 1;
    Vec h(3);
    h << 0, 0, -1;
    EXPECT_EQ(solve_qp(Q, c, G, h).status, QpStatus::Infeasible);
    // the same rows, feasible right-hand side: optimal at the origin's projection
    h << 0, 0, 1;
    EXPECT_EQ(solve_qp(Q, c, G, h).status, QpStatus::Optimal);
  }
  {
    // a zero row with a negative right-hand side
    Mat G = Mat::Zero(1, 2);
    Vec h(1);
    h << -1e-3;
    EXPECT_EQ(solve_qp(Q, c, G, h).status, QpStatus::Infeasible);
  }
}

TEST(Qp, InvalidAndIterationLimit) {
  Mat Q(2, 2);
  Q << 1, 0, 0, -1;  // indefinite
  EXPECT_EQ(solve_qp(Q, Vec::Zero(2), Mat::Identity(2, 2), Vec::Ones(2)).status, QpStatus::InvalidProblem);
  Q(1, 1) = 1;
  QpOptions o;
  o.max_iterations = 1;  // the problem above needs two additions
  Mat G(2, 2);
  G << 1, 0, 0, 1;
  Vec h(2);
  h << -1, -1;
  const auto r = solve_qp(Q, Vec::Zero(2), G, h, o);
  EXPECT_EQ(r.status, QpStatus::IterationLimit);
  EXPECT_EQ(r.iterations, 1);
}

TEST(Qp, RandomProblemsSatisfyKktAndMatchSlsqp) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> un(5, 30);
  std::normal_distribution<double> nd(0, 1);
  std::uniform_real_distribution<double> uu(0, 1);
  int compared = 0, agree = 0, with_active = 0, degenerate = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = un(rng);
    const int m = std::uniform_int_distribution<int>(1, 3 * n)(rng);
    const Mat Q = random_pd(rng, n);
    Vec c(n);
    for (int i = 0; i < n; ++i) c(i) = 3 * nd(rng);
    Mat G(m, n);
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) G(j, i) = nd(rng) * (j % 3 == 0 ? 10.0 : 1.0);  // mixed row scales
    // a few rows repeated or positive combinations of others (dependent active sets)
    if (trial % 4 == 0 && m >= 3) {
      G.row(m - 1) = 2 * G.row(0);
      G.row(m - 2) = G.row(0) + 0.5 * G.row(1);
      ++degenerate;
    }
    // feasible by construction: a random point with non-negative slack (some exactly 0)
    Vec z0(n);
    for (int i = 0; i < n; ++i) z0(i) = nd(rng);
    Vec h = G * z0;
    for (int j = 0; j < m; ++j) h(j) += uu(rng) < 0.2 ? 0.0 : uu(rng);
    DenseQp qp;
    ASSERT_TRUE(qp.setup(Q, G));
    const auto r = qp.solve(c, h);
    ASSERT_EQ(r.status, QpStatus::Optimal) << "trial " << trial << " n " << n << " m " << m;
    const auto k = kkt(Q, c, G, h, r.z, r.lambda);
    EXPECT_LE(k.primal, 1e-8) << "trial " << trial;
    EXPECT_LE(k.dual, 1e-8) << "trial " << trial;
    EXPECT_LE(k.complementarity, 1e-8) << "trial " << trial;
    EXPECT_LE(k.stationarity, 1e-8) << "trial " << trial;
    with_active += !r.active.empty();
    // the same setup, another right-hand side: the workspace is reset between solves
    const auto r2 = qp.solve(c, h + Vec::Constant(m, 0.5));
    ASSERT_EQ(r2.status, QpStatus::Optimal);
    const auto k2 = kkt(Q, c, G, h + Vec::Constant(m, 0.5), r2.z, r2.lambda);
    EXPECT_LE(std::max({k2.primal, k2.dual, k2.complementarity, k2.stationarity}), 1e-8) << "trial " << trial;
    // an independent solver never finds a lower objective (the KKT conditions above certify the optimum)
    Vec zs;
    double fs = 0;
    if (slsqp(Q, c, G, h, &zs, &fs)) {
      ++compared;
      EXPECT_LE(r.objective, fs + 1e-7 * (1 + std::abs(fs))) << "trial " << trial;
      agree += std::abs(r.objective - fs) <= 1e-5 * (1 + std::abs(fs));
    }
  }
  // SLSQP (from z = 0) stops early now and then (roundoff, or on its tolerances at a worse point): it must
  // never beat the QP, and agree with it on most problems
  std::printf("SLSQP converged on %d of 200 problems, same objective on %d\n", compared, agree);
  EXPECT_GE(compared, 150);
  EXPECT_GE(agree, 140);
  EXPECT_GE(with_active, 150);  // the problems are constrained, not trivially unconstrained
  EXPECT_GE(degenerate, 40);
}

TEST(Qp, RandomInfeasibleProblemsAreDetected) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 5 + trial % 20, m = 2 * n;
    const Mat Q = random_pd(rng, n);
    Vec c(n);
    Mat G(m, n);
    for (int i = 0; i < n; ++i) c(i) = nd(rng);
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) G(j, i) = nd(rng);
    Vec h = Vec::Constant(m, 1.0);
    // g z <= -1 and a positive combination of it and another row that demands the opposite
    G.row(m - 1) = -(G.row(0) + G.row(1));
    h(0) = -1;
    h(1) = -1;
    h(m - 1) = 1.5;  // -(g0 + g1) z <= 1.5 contradicts g0 z + g1 z <= -2
    EXPECT_EQ(solve_qp(Q, c, G, h).status, QpStatus::Infeasible) << "trial " << trial;
  }
}

TEST(Qp, SegmentSolverQpMatchesSlsqp) {
  // the trajopt sweep that the KKT solution alone cannot do within the speed limit: both repair solvers
  // reach the same (unique) optimum; QP satisfies the hull, at dense samples too
  JointLimits L;
  L.q_lower = JointVector::Constant(-2.5);
  L.q_upper = JointVector::Constant(2.5);
  L.qd_max = JointVector::Constant(2.0);
  L.qdd_max = JointVector::Constant(15.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int both = 0, repaired = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Boundary a, b;
    for (int j = 0; j < kNumJoints; ++j) {
      a.q(j) = 0.5 * u(rng);
      b.q(j) = 0.5 * u(rng);
      a.qd(j) = 1.9 * u(rng);
      b.qd(j) = 1.9 * u(rng);
      a.qdd(j) = 5 * u(rng);
      b.qdd(j) = 5 * u(rng);
    }
    TrajOptOptions o;
    o.knot_spacing_s = 0.02;
    o.solver = HullSolver::Qp;
    const auto rq = solve_segment(0.8, a, b, L, o);
    o.solver = HullSolver::Slsqp;
    o.nlopt_max_evals = 5000;
    o.nlopt_max_time_s = 5.0;
    const auto rs = solve_segment(0.8, a, b, L, o);
    repaired += rq.used_nlopt;  // a repair ran (the KKT solution broke a limit)
    if (rs.ok) {
      EXPECT_TRUE(rq.ok) << "trial " << trial << ": " << rq.why;
    }
    if (!rq.ok || !rs.ok) continue;
    ++both;
    EXPECT_LE(hull_ratio(rq.spline, L), 1.0);
    const double scale = 1 + rs.spline.control_points().cwiseAbs().maxCoeff();
    EXPECT_LT((rq.spline.control_points() - rs.spline.control_points()).cwiseAbs().maxCoeff(), 2e-3 * scale)
        << "trial " << trial;
  }
  EXPECT_GE(repaired, 10);
  EXPECT_GE(both, 10);
}

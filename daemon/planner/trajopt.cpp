#include "trajopt.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <nlopt.hpp>

namespace juggler::planner {

const char* limit_name(LimitKind k) {
  switch (k) {
    case LimitKind::None: return "none";
    case LimitKind::Position: return "position";
    case LimitKind::Velocity: return "velocity";
    case LimitKind::Acceleration: return "acceleration";
    case LimitKind::Torque: return "torque";
    case LimitKind::Tracking: return "tracking";
    case LimitKind::Boundary: return "boundary";
    case LimitKind::Solver: return "solver";
    case LimitKind::Floor: return "floor clearance";
  }
  return "?";
}

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Map from control points to derivative control points of a clamped spline (degree p, knots u).
Mat derivative_map(int p, const std::vector<double>& u, int n) {
  Mat D = Mat::Zero(n - 1, n);
  for (int i = 0; i < n - 1; ++i) {
    const double dt = u[i + p + 1] - u[i + 1];
    if (dt <= 0) continue;
    D(i, i) = -p / dt;
    D(i, i + 1) = p / dt;
  }
  return D;
}

struct Problem {
  Mat G;   // inequality rows G x <= h (on the full control points of one joint)
  Vec h;
  Mat N;   // null-space basis of the equalities
  Mat Q;   // N^T H N
};

struct NloptData {
  const Problem* pb;
  Vec x0;  // KKT solution of this joint
};

double nl_cost(unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  Eigen::Map<const Vec> zz(z, n);
  const Vec Qz = d->pb->Q * zz;
  if (grad) Eigen::Map<Vec>(grad, n) = 2 * Qz;
  return zz.dot(Qz);
}

void nl_ineq(unsigned m, double* result, unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  Eigen::Map<const Vec> zz(z, n);
  const Mat& G = d->pb->G;
  Eigen::Map<Vec>(result, m) = G * (d->x0 + d->pb->N * zz) - d->pb->h;
  if (grad) {
    const Mat GN = G * d->pb->N;  // m x n, row-major expected by NLopt
    for (unsigned i = 0; i < m; ++i)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = GN(i, j);
  }
}

}  // namespace

SegmentResult solve_segment(double T, const Boundary& s, const Boundary& e, const JointLimits& L,
                            const TrajOptOptions& o) {
  SegmentResult r;
  if (!(T > 0) || !std::isfinite(T)) {
    r.why = "segment duration must be > 0";
    r.binding = LimitKind::Solver;
    return r;
  }
  const int p = o.degree;
  const int intervals = std::max(o.min_intervals, static_cast<int>(std::ceil(T / o.knot_spacing_s - 1e-9)));
  const int n = intervals + p;
  const auto knots = BSpline::uniform_knots(p, n, T);
  BSpline basis(p, knots, BSpline::ControlPoints::Zero(n, kNumJoints));

  // equality rows
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<JointVector> rhs;
  auto add = [&](double t, int k, const JointVector& v) {
    rows.push_back(basis.basis_row(t, k));
    rhs.push_back(v);
  };
  if (s.has_q) add(0, 0, s.q);
  if (s.has_qd) add(0, 1, s.qd);
  if (s.has_qdd && p >= 3) add(0, 2, s.qdd);
  if (e.has_q) add(T, 0, e.q);
  if (e.has_qd) add(T, 1, e.qd);
  if (e.has_qdd && p >= 3) add(T, 2, e.qdd);
  const int m = static_cast<int>(rows.size());
  if (m >= n) {
    r.why = "too few control points for the boundary conditions";
    r.binding = LimitKind::Solver;
    return r;
  }
  Mat A(m, n);
  Mat B(m, kNumJoints);
  for (int i = 0; i < m; ++i) {
    A.row(i) = rows[i];
    B.row(i) = rhs[i].transpose();
  }
  // cost
  const double hstep = T / intervals;
  const Mat D1 = derivative_map(p, knots, n);
  std::vector<double> k1(knots.begin() + 1, knots.end() - 1);
  const Mat D2 = derivative_map(p - 1, k1, n - 1) * D1;
  Mat Dl = Mat::Zero(n - 1, n);
  for (int i = 0; i < n - 1; ++i) {
    Dl(i, i) = -1;
    Dl(i, i + 1) = 1;
  }
  Mat H = o.w_length * Dl.transpose() * Dl + o.w_accel_s2 * hstep * hstep * D2.transpose() * D2;
  H.diagonal().array() += 1e-12;
  Mat K = Mat::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = 2 * H;
  K.topRightCorner(n, m) = A.transpose();
  K.bottomLeftCorner(m, n) = A;
  Mat R = Mat::Zero(n + m, kNumJoints);
  R.bottomRows(m) = B;
  const Mat X = K.partialPivLu().solve(R).topRows(n);  // n x 7 control points

  // hull constraints G x <= h per joint
  Problem pb;
  const int nv = n - 1, na = n - 2;
  pb.G = Mat::Zero(2 * (n + nv + na), n);
  pb.G.block(0, 0, n, n) = Mat::Identity(n, n);
  pb.G.block(n, 0, n, n) = -Mat::Identity(n, n);
  pb.G.block(2 * n, 0, nv, n) = D1;
  pb.G.block(2 * n + nv, 0, nv, n) = -D1;
  pb.G.block(2 * n + 2 * nv, 0, na, n) = D2;
  pb.G.block(2 * n + 2 * nv + na, 0, na, n) = -D2;

  BSpline::ControlPoints P(n, kNumJoints);
  r.ok = true;
  r.worst_ratio = 0;
  bool null_ready = false;
  for (int j = 0; j < kNumJoints; ++j) {
    Vec x = X.col(j);
    const double sh = o.hull_shrink;
    auto ratios = [&](const Vec& xx, LimitKind* kind, double* worst) {
      const Vec v = D1 * xx, a = D2 * xx;
      const double mid = 0.5 * (L.q_upper(j) + L.q_lower(j)), half = 0.5 * (L.q_upper(j) - L.q_lower(j));
      const double rq = ((xx.array() - mid).abs() / half).maxCoeff();
      const double rv = v.cwiseAbs().maxCoeff() / L.qd_max(j);
      const double ra = a.cwiseAbs().maxCoeff() / L.qdd_max(j);
      *worst = rq;
      *kind = LimitKind::Position;
      if (rv > *worst) { *worst = rv; *kind = LimitKind::Velocity; }
      if (ra > *worst) { *worst = ra; *kind = LimitKind::Acceleration; }
    };
    LimitKind kind;
    double worst;
    ratios(x, &kind, &worst);
    if (worst > sh && o.use_nlopt) {
      if (!null_ready) {
        Eigen::FullPivLU<Mat> lu(A);
        pb.N = lu.kernel();
        pb.Q = pb.N.transpose() * H * pb.N;
        pb.Q = 0.5 * (pb.Q + pb.Q.transpose());
        null_ready = true;
      }
      Vec hv(pb.G.rows());
      hv.segment(0, n).setConstant(sh * L.q_upper(j));
      hv.segment(n, n).setConstant(-sh * L.q_lower(j));
      hv.segment(2 * n, 2 * nv).setConstant(sh * L.qd_max(j));
      hv.segment(2 * n + 2 * nv, 2 * na).setConstant(sh * L.qdd_max(j));
      pb.h = hv;
      NloptData data{&pb, x};
      const unsigned nz = static_cast<unsigned>(pb.N.cols());
      nlopt::opt opt(nlopt::LD_SLSQP, nz);
      opt.set_min_objective(nl_cost, &data);
      std::vector<double> tol(pb.G.rows(), 1e-10);
      opt.add_inequality_mconstraint(nl_ineq, &data, tol);
      opt.set_maxeval(o.nlopt_max_evals);
      opt.set_maxtime(o.nlopt_max_time_s);
      opt.set_xtol_rel(1e-6);  // the result is checked against the hull (with hull_shrink slack) anyway
      opt.set_ftol_rel(1e-8);
      std::vector<double> z(nz, 0.0);
      double f = 0;
      try {
        opt.optimize(z, f);
      } catch (const std::exception&) {
        // roundoff / max-eval: check the point we have
      }
      r.used_nlopt = true;
      const Vec xn = x + pb.N * Eigen::Map<Vec>(z.data(), nz);
      LimitKind k2;
      double w2;
      ratios(xn, &k2, &w2);
      if (w2 < worst) {
        x = xn;
        kind = k2;
        worst = w2;
      }
    }
    if (worst > r.worst_ratio) {
      r.worst_ratio = worst;
      r.binding = kind;
      r.binding_joint = j;
    }
    if (worst > 1.0) r.ok = false;
    P.col(j) = x;
  }
  if (!P.allFinite()) {
    r.ok = false;
    r.why = "non-finite solution";
    r.binding = LimitKind::Solver;
    return r;
  }
  r.spline = BSpline(p, knots, P);
  if (!r.ok)
    r.why = std::string(limit_name(r.binding)) + " limit of joint " + std::to_string(r.binding_joint + 1) +
            " exceeded (hull ratio " + std::to_string(r.worst_ratio) + ")";
  return r;
}

BSpline fit_samples(const std::vector<double>& t, const std::vector<JointVector>& q, int degree, int n) {
  const double t0 = t.front(), T = t.back() - t.front();
  const auto knots = BSpline::uniform_knots(degree, n, T);
  BSpline basis(degree, knots, BSpline::ControlPoints::Zero(n, kNumJoints));
  Mat A(t.size(), n);
  Mat Y(t.size(), kNumJoints);
  for (std::size_t k = 0; k < t.size(); ++k) {
    A.row(k) = basis.basis_row(t[k] - t0, 0);
    Y.row(k) = q[k].transpose();
  }
  const Mat X = A.colPivHouseholderQr().solve(Y);
  BSpline::ControlPoints P = X;
  return BSpline(degree, knots, P);
}

}  // namespace juggler::planner

namespace juggler::planner {
double hull_ratio(const BSpline& s, const JointLimits& L, LimitKind* kind, int* joint) {
  double worst = 0;
  auto upd = [&](double r, LimitKind k, int j) {
    if (r > worst) {
      worst = r;
      if (kind) *kind = k;
      if (joint) *joint = j;
    }
  };
  const auto d1 = s.derivative();
  const auto d2 = d1.derivative();
  for (int j = 0; j < kNumJoints; ++j) {
    const double mid = 0.5 * (L.q_upper(j) + L.q_lower(j)), half = 0.5 * (L.q_upper(j) - L.q_lower(j));
    upd((s.control_points().col(j).array() - mid).abs().maxCoeff() / half, LimitKind::Position, j);
    upd(d1.control_points().col(j).cwiseAbs().maxCoeff() / L.qd_max(j), LimitKind::Velocity, j);
    upd(d2.control_points().col(j).cwiseAbs().maxCoeff() / L.qdd_max(j), LimitKind::Acceleration, j);
  }
  return worst;
}
}  // namespace juggler::planner

namespace juggler::planner {
double sampled_ratio(const BSpline& s, const JointLimits& L, double dt, LimitKind* kind, int* joint) {
  double worst = 0;
  auto upd = [&](double r, LimitKind k, int j) {
    if (r > worst) {
      worst = r;
      if (kind) *kind = k;
      if (joint) *joint = j;
    }
  };
  const double T = s.t_end();
  const int n = std::max(1, static_cast<int>(std::ceil(T / dt)));
  for (int i = 0; i <= n; ++i) {
    const auto x = s.evaluate(T * i / n, 2);
    for (int j = 0; j < kNumJoints; ++j) {
      const double mid = 0.5 * (L.q_upper(j) + L.q_lower(j)), half = 0.5 * (L.q_upper(j) - L.q_lower(j));
      upd(std::abs(x.q(j) - mid) / half, LimitKind::Position, j);
      upd(std::abs(x.qd(j)) / L.qd_max(j), LimitKind::Velocity, j);
      upd(std::abs(x.qdd(j)) / L.qdd_max(j), LimitKind::Acceleration, j);
    }
  }
  return worst;
}
}  // namespace juggler::planner

#include "daemon/planner/trajopt.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlopt.hpp>

#include "daemon/planner/qp.hpp"

namespace juggler::planner {

const char* hull_solver_name(HullSolver s) {
  switch (s) {
    case HullSolver::Qp:
      return "qp";
    case HullSolver::Slsqp:
      return "slsqp";
  }
  return "?";
}

const char* limit_name(LimitKind k) {
  switch (k) {
    case LimitKind::None:
      return "none";
    case LimitKind::Position:
      return "position";
    case LimitKind::Velocity:
      return "velocity";
    case LimitKind::Acceleration:
      return "acceleration";
    case LimitKind::Torque:
      return "torque";
    case LimitKind::Tracking:
      return "tracking";
    case LimitKind::Boundary:
      return "boundary";
    case LimitKind::Solver:
      return "solver";
    case LimitKind::Floor:
      return "floor clearance";
  }
  return "?";
}

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Map from control points to derivative control points of a clamped spline (degree p, knots u).
void derivative_map(int p, const std::vector<double>& u, int n, Mat* D) {
  D->setZero(n - 1, n);
  for (int i = 0; i < n - 1; ++i) {
    const double dt = u[i + p + 1] - u[i + 1];
    if (dt <= 0) continue;
    (*D)(i, i) = -p / dt;
    (*D)(i, i + 1) = p / dt;
  }
}

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The derivative maps and the cost are banded: row i of a derivative map has its nonzeros in columns
// [i, i + w). Products with them in O(rows w cols) instead of dense ones (long segments: hundreds of points).
template <class Out, class In>
void banded_times(const Mat& M, int w, const In& X, Out* out) {
  out->setZero(M.rows(), X.cols());
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index k = i; k < std::min<Eigen::Index>(i + w, M.cols()); ++k)
      if (M(i, k) != 0) out->row(i) += M(i, k) * X.row(k);
}
// weight * M'M for such an M, added to H (bandwidth w - 1 on each side)
void add_banded_gram(const Mat& M, int w, double weight, Mat* H) {
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    const Eigen::Index k1 = std::min<Eigen::Index>(i + w, M.cols());
    for (Eigen::Index a = i; a < k1; ++a)
      for (Eigen::Index b = i; b < k1; ++b) (*H)(a, b) += weight * M(i, a) * M(i, b);
  }
}
// H X for the symmetric banded cost matrix H (nonzeros within `band` of the diagonal)
template <class Out, class In>
void symmetric_banded_times(const Mat& H, int band, const In& X, Out* out) {
  out->setZero(H.rows(), X.cols());
  for (Eigen::Index i = 0; i < H.rows(); ++i) {
    const Eigen::Index k0 = std::max<Eigen::Index>(0, i - band);
    const Eigen::Index k1 = std::min<Eigen::Index>(i + band + 1, H.cols());
    for (Eigen::Index k = k0; k < k1; ++k)
      if (H(i, k) != 0) out->row(i) += H(i, k) * X.row(k);
  }
}

// What the joints of one segment share once a joint needs a repair: the reduced problem in z with
// x = x0 + N z (N an orthonormal basis of the null space of the equality rows A):
//   min 1/2 z'Q z + c'z,  Q = 2 N'HN,  c = 2 N'H x0 (0 at the exact KKT point)
//   s.t. sign (B_i N) z <= limit - sign B_i x0, B = I (q), D1 (qd), D2 (qdd) control points, both signs,
//   for the rows that depend on z (the others are fixed by the boundary values: their ratio is checked
//   afterwards like every other control point).
struct HullRow {
  int block;    // 0 q, 1 qd, 2 qdd
  int i;        // control point
  double sign;  // +1 upper, -1 lower bound
};
struct Reduced {
  Mat N;         // n x nz
  RowMat HN;     // H N
  Mat NtH2;      // 2 N'H (nz x n): c = NtH2 x0
  Mat Q;         // nz x nz
  RowMat BN[3];  // N, D1 N, D2 N
  RowMat C;      // the rows kept, sign (B N)_i
  std::vector<HullRow> rows;
  DenseQp qp;  // Q factorised, C row-scaled, workspace
  bool qp_ok = false;
};

void reduce(const Mat& A, const Mat& H, const Mat& D1, const Mat& D2, Reduced* rd) {
  const int n = static_cast<int>(A.cols());
  Eigen::ColPivHouseholderQR<Mat> qr(A.transpose());
  const Mat Qf = qr.householderQ();
  rd->N = Qf.rightCols(n - qr.rank());
  RowMat* BN = rd->BN;
  BN[0] = rd->N;
  symmetric_banded_times(H, 2, BN[0], &rd->HN);
  rd->NtH2 = 2 * rd->HN.transpose();
  rd->Q.noalias() = rd->NtH2 * rd->N;
  rd->Q = 0.5 * (rd->Q + rd->Q.transpose());
  banded_times(D1, 2, BN[0], &BN[1]);
  banded_times(D2, 3, BN[0], &BN[2]);
  const Mat* B[3] = {nullptr, &D1, &D2};
  rd->rows.clear();
  for (int b = 0; b < 3; ++b)
    for (int i = 0; i < BN[b].rows(); ++i) {
      const double bnorm = b == 0 ? 1.0 : B[b]->row(i).norm();
      if (BN[b].row(i).norm() <= 1e-9 * bnorm) continue;  // fixed by the boundary rows
      rd->rows.push_back({b, i, 1.0});
      rd->rows.push_back({b, i, -1.0});
    }
  rd->C.resize(static_cast<Eigen::Index>(rd->rows.size()), rd->N.cols());
  for (std::size_t k = 0; k < rd->rows.size(); ++k) {
    const HullRow& hr = rd->rows[k];
    rd->C.row(static_cast<Eigen::Index>(k)) = hr.sign * BN[hr.block].row(hr.i);
  }
  rd->qp_ok = rd->qp.setup(rd->Q, rd->C);
}

struct NloptData {
  const Reduced* rd;
  const Vec* c;
  const Vec* h;
};

double nl_cost(unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  Eigen::Map<const Vec> zz(z, n);
  const Vec Qz = d->rd->Q * zz;
  if (grad) Eigen::Map<Vec>(grad, n) = Qz + *d->c;
  return 0.5 * zz.dot(Qz) + d->c->dot(zz);
}

void nl_ineq(unsigned m, double* result, unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  Eigen::Map<const Vec> zz(z, n);
  const RowMat& C = d->rd->C;
  Eigen::Map<Vec>(result, m) = C * zz - *d->h;
  if (grad) Eigen::Map<RowMat>(grad, m, n) = C;  // row-major, as NLopt expects
}

// Re-solves joint j (KKT point x0) against sh times its limits: the new control points.
Vec repair(Reduced& rd, const Mat& D1, const Mat& D2, const Vec& x0, const JointLimits& L, int j, double sh,
           const TrajOptOptions& o) {
  const Vec c = rd.NtH2 * x0;
  const Vec v[3] = {x0, D1 * x0, D2 * x0};
  const double upper[3] = {sh * L.q_upper(j), sh * L.qd_max(j), sh * L.qdd_max(j)};
  const double lower[3] = {sh * L.q_lower(j), -sh * L.qd_max(j), -sh * L.qdd_max(j)};
  Vec h(static_cast<Eigen::Index>(rd.rows.size()));
  for (std::size_t k = 0; k < rd.rows.size(); ++k) {
    const HullRow& hr = rd.rows[k];
    const double val = v[hr.block](hr.i);
    h(static_cast<Eigen::Index>(k)) = hr.sign > 0 ? upper[hr.block] - val : val - lower[hr.block];
  }
  const Eigen::Index nz = rd.N.cols();
  Vec z = Vec::Zero(nz);
  if (o.solver == HullSolver::Qp && rd.qp_ok) {
    QpOptions qo;
    qo.max_iterations = o.qp_max_iterations;
    z = rd.qp.solve(c, h, qo).z;  // optimal, else the last iterate: checked by the caller either way
  } else {
    // SLSQP (also when the reduced Hessian is not numerically positive definite for the QP)
    NloptData data{&rd, &c, &h};
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(nz));
    opt.set_min_objective(nl_cost, &data);
    std::vector<double> tol(static_cast<std::size_t>(h.size()), 1e-10);
    opt.add_inequality_mconstraint(nl_ineq, &data, tol);
    opt.set_maxeval(o.nlopt_max_evals);
    opt.set_maxtime(o.nlopt_max_time_s);
    opt.set_xtol_rel(1e-6);  // the result is checked against the hull (with hull_shrink slack) anyway
    opt.set_ftol_rel(1e-8);
    std::vector<double> zs(static_cast<std::size_t>(nz), 0.0);
    double f = 0;
    try {
      opt.optimize(zs, f);
    } catch (const std::exception&) {
      // roundoff / max-eval: check the point we have
    }
    z = Eigen::Map<Vec>(zs.data(), nz);
  }
  if (!z.allFinite()) return x0;
  return x0 + rd.N * z;
}

// Storage of one solve, kept from call to call by each thread: the same sizes come again and again (no
// allocation, no page faults on fresh memory: a long segment's KKT matrix is hundreds of kB).
struct Workspace {
  Mat A, B, D1, Dd, D2, H, K, R, X;
  Eigen::PartialPivLU<Mat> lu;
  Reduced rd;
};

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
  thread_local Workspace ws;
  Mat& A = ws.A;
  A.resize(m, n);
  ws.B.resize(m, kNumJoints);
  for (int i = 0; i < m; ++i) {
    A.row(i) = rows[i];
    ws.B.row(i) = rhs[i].transpose();
  }
  // cost: w_length sum ||P_{i+1} - P_i||^2 + w_accel h^2 ||D2 P||^2 (H banded: bandwidth 2)
  const double hstep = T / intervals;
  Mat& D1 = ws.D1;
  Mat& D2 = ws.D2;
  Mat& H = ws.H;
  derivative_map(p, knots, n, &D1);
  std::vector<double> k1(knots.begin() + 1, knots.end() - 1);
  derivative_map(p - 1, k1, n - 1, &ws.Dd);
  banded_times(ws.Dd, 2, D1, &D2);
  H.setZero(n, n);
  for (int i = 0; i < n - 1; ++i) {
    H(i, i) += o.w_length;
    H(i + 1, i + 1) += o.w_length;
    H(i, i + 1) -= o.w_length;
    H(i + 1, i) -= o.w_length;
  }
  add_banded_gram(D2, 3, o.w_accel_s2 * hstep * hstep, &H);
  H.diagonal().array() += 1e-12;
  Mat& K = ws.K;
  K.setZero(n + m, n + m);
  K.topLeftCorner(n, n) = 2 * H;
  K.topRightCorner(n, m) = A.transpose();
  K.bottomLeftCorner(m, n) = A;
  ws.R.setZero(n + m, kNumJoints);
  ws.R.bottomRows(m) = ws.B;
  ws.lu.compute(K);
  ws.X = ws.lu.solve(ws.R);  // the first n rows: n x 7 control points

  // hull constraints on the control points of q, qd (D1 x), qdd (D2 x) per joint
  BSpline::ControlPoints P(n, kNumJoints);
  r.ok = true;
  r.worst_ratio = 0;
  Reduced& rd = ws.rd;
  bool reduced = false;
  for (int j = 0; j < kNumJoints; ++j) {
    Vec x = ws.X.col(j).head(n);
    const double sh = o.hull_shrink;
    auto ratios = [&](const Vec& xx, LimitKind* kind, double* worst) {
      const Vec v = D1 * xx, a = D2 * xx;
      const double mid = 0.5 * (L.q_upper(j) + L.q_lower(j)), half = 0.5 * (L.q_upper(j) - L.q_lower(j));
      const double rq = ((xx.array() - mid).abs() / half).maxCoeff();
      const double rv = v.cwiseAbs().maxCoeff() / L.qd_max(j);
      const double ra = a.cwiseAbs().maxCoeff() / L.qdd_max(j);
      *worst = rq;
      *kind = LimitKind::Position;
      if (rv > *worst) {
        *worst = rv;
        *kind = LimitKind::Velocity;
      }
      if (ra > *worst) {
        *worst = ra;
        *kind = LimitKind::Acceleration;
      }
    };
    LimitKind kind;
    double worst;
    ratios(x, &kind, &worst);
    if (worst > sh && o.repair) {
      if (!reduced) {
        reduce(A, H, D1, D2, &rd);  // once per segment, shared by the joints
        reduced = true;
      }
      r.used_nlopt = true;
      const Vec xn = repair(rd, D1, D2, x, L, j, sh, o);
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

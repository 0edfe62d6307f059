#include "daemon/planner/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace juggler::planner {

const char* qp_status_name(QpStatus s) {
  switch (s) {
    case QpStatus::Optimal:
      return "optimal";
    case QpStatus::Infeasible:
      return "infeasible";
    case QpStatus::IterationLimit:
      return "iteration limit";
    case QpStatus::InvalidProblem:
      return "invalid problem";
  }
  return "?";
}

namespace {
// Givens rotation (c, s) with [c s; -s c] [a; b] = [hyp; 0].
inline void givens(double a, double b, double* c, double* s, double* hyp) {
  *hyp =
      std::sqrt(a * a + b * b);  // (std::hypot guards against overflow, which these magnitudes never reach)
  *c = a / *hyp;
  *s = b / *hyp;
}
// Columns i, k of M <- (c M_i + s M_k, -s M_i + c M_k).
inline void rotate_columns(Eigen::MatrixXd& M, int i, int k, double c, double s) {
  double* mi = M.col(i).data();
  double* mk = M.col(k).data();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    const double a = mi[r], b = mk[r];
    mi[r] = c * a + s * b;
    mk[r] = -s * a + c * b;
  }
}
}  // namespace

bool DenseQp::setup(const Eigen::MatrixXd& Q, const QpRowMatrix& G) {
  ready_ = false;
  const Eigen::Index n = Q.rows(), m = G.rows();
  if (n == 0 || Q.cols() != n || (m > 0 && G.cols() != n) || !Q.allFinite() || !G.allFinite()) return false;
  Q_ = Q;
  llt_.compute(Q_);
  if (llt_.info() != Eigen::Success) return false;
  // J = L^-T = U^-1 with U = L'
  J0_ = Eigen::MatrixXd::Identity(n, n);
  llt_.matrixU().solveInPlace(J0_);
  scale_ = G.rowwise().norm();
  G_ = G;
  for (Eigen::Index j = 0; j < m; ++j) {
    if (scale_(j) > 0)
      G_.row(j) /= scale_(j);
    else
      scale_(j) = 1;  // a zero row: its slack is h_j whatever z
  }
  J_.resize(n, n);
  R_ = Eigen::MatrixXd::Zero(n, n);
  x_.resize(n);
  d_.resize(n);
  step_.resize(n);
  r_.resize(n);
  u_.resize(n);
  s_.resize(m);
  hn_.resize(m);
  Gstep_.resize(m);
  active_.assign(n, -1);
  is_active_.assign(m, 0);
  ready_ = true;
  return true;
}

void DenseQp::add_constraint(int p, double u_p) {
  // rotate d = J'n+ so that only its first q+1 entries are nonzero (the same rotations on J's columns);
  // R's new column is then d's first q+1 entries
  const int n = static_cast<int>(d_.size());
  for (int i = n - 1; i > q_; --i) {
    if (d_(i) == 0) continue;
    double c, s, hyp;
    givens(d_(i - 1), d_(i), &c, &s, &hyp);
    d_(i - 1) = hyp;
    d_(i) = 0;
    rotate_columns(J_, i - 1, i, c, s);
  }
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_[q_] = p;
  u_(q_) = u_p;
  is_active_[p] = 1;
  ++q_;
}

void DenseQp::drop_constraint(int l) {
  // remove column l of R (upper Hessenberg from l on), then rotations on rows k, k+1 (J's columns k, k+1)
  is_active_[active_[l]] = 0;
  for (int k = l; k < q_ - 1; ++k) {
    R_.col(k).head(q_) = R_.col(k + 1).head(q_);
    active_[k] = active_[k + 1];
    u_(k) = u_(k + 1);
  }
  --q_;
  for (int k = l; k < q_; ++k) {
    const double b = R_(k + 1, k);
    if (b == 0) continue;
    double c, s, hyp;
    givens(R_(k, k), b, &c, &s, &hyp);
    R_(k, k) = hyp;
    R_(k + 1, k) = 0;
    for (int j = k + 1; j < q_; ++j) {
      const double a0 = R_(k, j), a1 = R_(k + 1, j);
      R_(k, j) = c * a0 + s * a1;
      R_(k + 1, j) = -s * a0 + c * a1;
    }
    rotate_columns(J_, k, k + 1, c, s);
  }
}

QpResult DenseQp::solve(const Eigen::VectorXd& c, const Eigen::VectorXd& h, const QpOptions& o) {
  QpResult res;
  const int n = num_variables(), m = num_constraints();
  if (!ready_ || c.size() != n || h.size() != m || !c.allFinite() || !h.allFinite()) {
    res.status = QpStatus::InvalidProblem;
    return res;
  }
  const double inf = std::numeric_limits<double>::infinity();
  const double dep2 = o.dependency_tol * o.dependency_tol;
  // step 0: the unconstrained minimum, no active constraint
  J_ = J0_;
  q_ = 0;
  std::fill(is_active_.begin(), is_active_.end(), 0);
  x_ = llt_.solve(c);
  x_ = -x_;
  hn_ = h.cwiseQuotient(scale_);
  s_ = hn_;
  s_.noalias() -= G_ * x_;
  int it = 0;
  res.status = QpStatus::Optimal;
  for (;;) {
    // step 1: the most violated constraint (unit rows: the slack is the distance to its plane)
    int p = -1;
    double worst = 0;
    for (int j = 0; j < m; ++j) {
      if (is_active_[j]) continue;
      const double sj = s_(j);
      if (sj < -o.feasibility_tol * std::max(1.0, std::abs(hn_(j))) && sj < worst) {
        worst = sj;
        p = j;
      }
    }
    if (p < 0) break;  // primal feasible: optimal
    double u_p = 0;    // multiplier of the constraint being added
    bool added = false;
    while (!added) {
      if (it >= o.max_iterations) {
        res.status = QpStatus::IterationLimit;
        break;
      }
      ++it;
      // step 2a: n+ = -G_p' (the constraint as n+'z >= -h_p); d = J'n+, primal direction z = J2 d2,
      // dual direction r = R^-1 d1
      d_.noalias() = J_.transpose() * G_.row(p).transpose();
      d_ = -d_;
      const int k = n - q_;
      step_.noalias() = J_.rightCols(k) * d_.tail(k);
      auto r = r_.head(q_);
      r = d_.head(q_);
      R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r);
      // step 2b: partial step (an active multiplier reaches 0), full step (the new constraint holds)
      double t1 = inf;
      int l = -1;
      for (int i = 0; i < q_; ++i) {
        if (r(i) > 0) {
          const double t = u_(i) / r(i);
          if (t < t1) {
            t1 = t;
            l = i;
          }
        }
      }
      const double d2 = d_.tail(k).squaredNorm();
      const bool independent = d2 > 0 && d2 > dep2 * d_.squaredNorm();
      if (!independent) {
        // step 2c: no primal step possible
        if (l < 0) {
          // the violated constraint is a non-negative combination of active ones
          res.status = QpStatus::Infeasible;
          break;
        }
        u_.head(q_) -= t1 * r;
        u_p += t1;
        drop_constraint(l);
        continue;
      }
      const double t2 = -s_(p) / d2;
      const double t = std::min(t1, t2);
      x_.noalias() += t * step_;
      Gstep_.noalias() = G_ * step_;
      s_.noalias() -= t * Gstep_;
      u_.head(q_) -= t * r;
      u_p += t;
      if (t2 <= t1) {
        add_constraint(p, u_p);
        added = true;
      } else {
        drop_constraint(l);
      }
    }
    if (!added) break;
  }
  res.iterations = it;
  res.z = x_;
  res.lambda = Eigen::VectorXd::Zero(m);
  res.active.assign(active_.begin(), active_.begin() + q_);
  for (int i = 0; i < q_; ++i) res.lambda(active_[i]) = u_(i) / scale_(active_[i]);
  res.objective = 0.5 * x_.dot(Q_ * x_) + c.dot(x_);
  return res;
}

QpResult solve_qp(const Eigen::MatrixXd& Q, const Eigen::VectorXd& c, const QpRowMatrix& G,
                  const Eigen::VectorXd& h, const QpOptions& options) {
  DenseQp qp;
  if (!qp.setup(Q, G)) {
    QpResult r;
    r.status = QpStatus::InvalidProblem;
    return r;
  }
  return qp.solve(c, h, options);
}

}  // namespace juggler::planner

#include "daemon/planner/arm.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlopt.hpp>
#include <random>

namespace juggler::planner {

namespace {
constexpr double kDamping = 1e-4;  // damped least squares: keeps the solutions bounded near singularities
}

Arm::Arm(const RobotDescription& robot, IkOptions options) : robot_(robot), opt_(options), kin_(robot) {
  w_ = robot_.profile.velocity_rad_s.array().square();
}

Eigen::Vector3d Arm::position(const JointVector& q) { return kin_.grasp_pose(q).translation(); }

Eigen::Vector3d Arm::axis(const JointVector& q) { return kin_.grasp_pose(q).linear().col(2); }

Eigen::Matrix<double, 3, kNumJoints> Arm::jacobian_v(const JointVector& q) {
  return kin_.jacobian(q).topRows<3>();
}

Eigen::Matrix3d Arm::rotation(const JointVector& q) { return kin_.grasp_pose(q).linear(); }

Eigen::Vector3d Arm::velocity_product(const JointVector& q, const JointVector& qd) {
  const double n = qd.norm();
  if (n < 1e-12) return Eigen::Vector3d::Zero();
  const double h = 1e-4 / n;  // a 1e-4 rad step along qd
  return (jacobian_v(q + h * qd) - jacobian_v(q - h * qd)) * qd / (2 * h);
}

namespace {
// weighted pseudo-inverse W J^T (J W J^T)^-1 of the translational Jacobian, W = diag(w)
Eigen::Matrix<double, kNumJoints, 3> weighted_pinv(const Eigen::Matrix<double, 3, kNumJoints>& J,
                                                   const JointVector& w) {
  const Eigen::Matrix<double, kNumJoints, 3> WJt = w.asDiagonal() * J.transpose();
  Eigen::Matrix3d M = J * WJt;
  M.diagonal().array() += kDamping;
  return WJt * M.ldlt().solve(Eigen::Matrix3d::Identity());
}
}  // namespace

namespace {
// Joint values x = P (centre + R delta - offset) for a hand quantity (acceleration or jerk) within +- box of
// `centre` (grasp frame R): the centre itself when it keeps every |x_i| <= share * limit_i, otherwise the
// point nearest the centre on the way to the least-used solution (min sum (x_i / limit_i)^2 over the box,
// a 3-variable box QP by coordinate descent) that does, or that solution.
JointVector within_box(const Eigen::Matrix<double, kNumJoints, 3>& P, const Eigen::Vector3d& centre,
                       const Eigen::Vector3d& offset, const Eigen::Matrix3d& R, const Eigen::Vector3d& box,
                       const JointVector& limit, double share, Eigen::Vector3d* chosen) {
  const JointVector inv = limit.cwiseInverse();
  JointVector x_c = P * (centre - offset);
  auto ratio = [&](const JointVector& x) { return x.cwiseProduct(inv).cwiseAbs().maxCoeff(); };
  if (ratio(x_c) <= share) {
    if (chosen) *chosen = centre;
    return x_c;
  }
  const Eigen::Matrix<double, kNumJoints, 3> S = inv.asDiagonal() * P * R;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  JointVector s = inv.asDiagonal() * x_c;
  for (int sweep = 0; sweep < 100; ++sweep) {
    double moved = 0;
    for (int i = 0; i < 3; ++i) {
      const double nn = S.col(i).squaredNorm();
      if (nn < 1e-15) continue;
      const double di = std::clamp(delta(i) - S.col(i).dot(s) / nn, -box(i), box(i));
      s += S.col(i) * (di - delta(i));
      moved = std::max(moved, std::abs(di - delta(i)));
      delta(i) = di;
    }
    if (moved < 1e-9) break;
  }
  const JointVector step = P * (R * delta);
  double lo = 0, hi = 1;
  if (ratio(x_c + step) <= share) {
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ratio(x_c + mid * step) <= share ? hi : lo) = mid;
    }
  }
  if (chosen) *chosen = centre + hi * (R * delta);
  return x_c + hi * step;
}
}  // namespace

JointVector Arm::contact_jerk(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                              const Eigen::Vector3d& box, const JointVector& qddd_max) {
  // hand acceleration f = J(q) qdd + dJ/dt qd; its rate with zero joint jerk by central differences
  auto f = [&](const JointVector& qq, const JointVector& qqd) -> Eigen::Vector3d {
    return jacobian_v(qq) * qdd + velocity_product(qq, qqd);
  };
  const double h = 1e-4 / std::max(1e-6, qd.norm() + qdd.norm());
  const Eigen::Vector3d rate = (f(q + h * qd, qd + h * qdd) - f(q - h * qd, qd - h * qdd)) / (2 * h);
  const auto P = weighted_pinv(jacobian_v(q), qddd_max.array().square());
  return within_box(P, Eigen::Vector3d::Zero(), rate, rotation(q), box, qddd_max, 0.0, nullptr);
}

JointVector Arm::contact_acceleration(const JointVector& q, const JointVector& qd,
                                      const Eigen::Vector3d& a_centre, const Eigen::Vector3d& box,
                                      const JointVector& qdd_max, double share, Eigen::Vector3d* a_out) {
  const auto P = weighted_pinv(jacobian_v(q), qdd_max.array().square());
  return within_box(P, a_centre, velocity_product(q, qd), rotation(q), box, qdd_max, share, a_out);
}

// The velocity task: hand velocity (3 rows) and, when tilt_weight > 0, no tilting of the gripper axis
// (world x, y angular rates, 2 rows) so the ball keeps leaving / arriving along the gripper axis.
int Arm::task(const JointVector& q, const Eigen::Vector3d& v, Eigen::Matrix<double, 5, kNumJoints>* A,
              Eigen::Matrix<double, 5, 1>* b) {
  const auto J6 = kin_.jacobian(q);
  A->setZero();
  b->setZero();
  A->topRows<3>() = J6.topRows<3>();
  b->head<3>() = v;
  if (opt_.tilt_weight <= 0) return 3;
  A->bottomRows<2>() = opt_.tilt_weight * J6.block<2, kNumJoints>(3, 0);
  return 5;
}

JointVector Arm::joint_velocity(const JointVector& q, const Eigen::Vector3d& v, const JointVector& qc,
                                const JointVector* bias) {
  Eigen::Matrix<double, 5, kNumJoints> A;
  Eigen::Matrix<double, 5, 1> b;
  const int m = task(q, v, &A, &b);
  const Eigen::MatrixXd Am = A.topRows(m);
  const Eigen::MatrixXd WAt = w_.asDiagonal() * Am.transpose();
  Eigen::MatrixXd M = Am * WAt;
  M.diagonal().array() += kDamping;
  const Eigen::MatrixXd Ap = WAt * M.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  JointVector q0 = opt_.null_gain * (qc - q);
  if (bias) q0 += *bias;
  return Ap * b.head(m) + (q0 - Ap * (Am * q0));
}

namespace {
// min t  s.t.  A qd = b,  |qd_i| <= t vmax_i   (x = [qd; t]), solved with NLopt SLSQP
struct MinmaxData {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  JointVector vmax;
};
double mm_obj(unsigned, const double* x, double* g, void*) {
  if (g) {
    for (int i = 0; i < kNumJoints; ++i) g[i] = 0;
    g[kNumJoints] = 1;
  }
  return x[kNumJoints];
}
void mm_eq(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) {
  auto* md = static_cast<MinmaxData*>(d);
  Eigen::Map<const JointVector> qd(x);
  const Eigen::VectorXd e = md->A * qd - md->b;
  for (unsigned i = 0; i < m; ++i) {
    r[i] = e(i);
    if (g) {
      for (int j = 0; j < kNumJoints; ++j) g[i * n + j] = md->A(i, j);
      g[i * n + kNumJoints] = 0;
    }
  }
}
void mm_ineq(unsigned, double* r, unsigned n, const double* x, double* g, void* d) {
  auto* md = static_cast<MinmaxData*>(d);
  for (int i = 0; i < kNumJoints; ++i) {
    // qd_i - t vmax_i <= 0 and -qd_i - t vmax_i <= 0
    r[2 * i] = x[i] - x[kNumJoints] * md->vmax(i);
    r[2 * i + 1] = -x[i] - x[kNumJoints] * md->vmax(i);
    if (g) {
      for (unsigned j = 0; j < n; ++j) g[(2 * i) * n + j] = g[(2 * i + 1) * n + j] = 0;
      g[(2 * i) * n + i] = 1;
      g[(2 * i + 1) * n + i] = -1;
      g[(2 * i) * n + kNumJoints] = g[(2 * i + 1) * n + kNumJoints] = -md->vmax(i);
    }
  }
}
}  // namespace

JointVector Arm::minmax_joint_velocity(const JointVector& q, const Eigen::Vector3d& v, int iterations) {
  Eigen::Matrix<double, 5, kNumJoints> A;
  Eigen::Matrix<double, 5, 1> b;
  const int m = task(q, v, &A, &b);
  JointVector start = joint_velocity(q, v, q);  // weighted pseudo-inverse
  MinmaxData d{A.topRows(m), b.head(m), robot_.profile.velocity_rad_s};
  std::vector<double> x(kNumJoints + 1);
  for (int i = 0; i < kNumJoints; ++i) x[i] = start(i);
  x[kNumJoints] = start.cwiseAbs().cwiseQuotient(d.vmax).maxCoeff() * 1.01 + 1e-9;
  nlopt::opt opt(nlopt::LD_SLSQP, kNumJoints + 1);
  opt.set_min_objective(mm_obj, nullptr);
  opt.add_equality_mconstraint(mm_eq, &d, std::vector<double>(m, 1e-12));
  opt.add_inequality_mconstraint(mm_ineq, &d, std::vector<double>(2 * kNumJoints, 1e-12));
  opt.set_maxeval(std::max(20, iterations));
  opt.set_xtol_rel(1e-10);
  double f = 0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
  }
  Eigen::Map<JointVector> qd(x.data());
  const double r_new = qd.cwiseAbs().cwiseQuotient(d.vmax).maxCoeff();
  const double r_old = start.cwiseAbs().cwiseQuotient(d.vmax).maxCoeff();
  const bool task_ok = (d.A * qd - d.b).norm() < 1e-6 * (1 + d.b.norm());
  if (!task_ok || !(r_new < 0.98 * r_old)) return start;
  // The min-max optimum is not unique (joints off the bound may take any value up to it): among the joint
  // velocities within 1 % of it take the least weighted norm, so no spurious null-space motion remains.
  MinmaxData d2 = d;
  d2.vmax = d.vmax * (1.01 * r_new);
  std::vector<double> y(x.begin(), x.begin() + kNumJoints);
  nlopt::opt o2(nlopt::LD_SLSQP, kNumJoints);
  struct Obj {
    static double f(unsigned, const double* z, double* g, void* vd) {
      const auto* vm = static_cast<const JointVector*>(vd);
      double s = 0;
      for (int i = 0; i < kNumJoints; ++i) {
        const double w = 1.0 / ((*vm)(i) * (*vm)(i));
        s += w * z[i] * z[i];
        if (g) g[i] = 2 * w * z[i];
      }
      return s;
    }
    static void eq(unsigned m, double* r, unsigned n, const double* z, double* g, void* vd) {
      auto* md = static_cast<MinmaxData*>(vd);
      Eigen::Map<const JointVector> qq(z);
      const Eigen::VectorXd e = md->A * qq - md->b;
      for (unsigned i = 0; i < m; ++i) {
        r[i] = e(i);
        if (g)
          for (unsigned j = 0; j < n; ++j) g[i * n + j] = md->A(i, j);
      }
    }
  };
  o2.set_min_objective(Obj::f, &d.vmax);
  o2.add_equality_mconstraint(Obj::eq, &d2, std::vector<double>(m, 1e-12));
  std::vector<double> lb(kNumJoints), ub(kNumJoints);
  for (int i = 0; i < kNumJoints; ++i) {
    ub[i] = d2.vmax(i);
    lb[i] = -d2.vmax(i);
    y[i] = std::clamp(y[i], lb[i], ub[i]);
  }
  o2.set_lower_bounds(lb);
  o2.set_upper_bounds(ub);
  o2.set_maxeval(100);
  o2.set_xtol_rel(1e-10);
  try {
    o2.optimize(y, f);
  } catch (const std::exception&) {
  }
  Eigen::Map<JointVector> q2(y.data());
  if ((d.A * q2 - d.b).norm() < 1e-6 * (1 + d.b.norm())) return q2;
  return qd;
}

IkResult Arm::solve_ik(const JointVector& q_start, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& axis_target, const JointVector& qc) {
  IkResult r;
  JointVector q = q_start;
  const Eigen::Vector3d a_t = axis_target.normalized();
  const double lambda2 = 1e-6;
  for (r.iterations = 0; r.iterations < opt_.max_iterations; ++r.iterations) {
    const auto T = kin_.grasp_pose(q);
    const Eigen::Vector3d e = p - T.translation();
    r.error_m = e.norm();
    if (r.error_m < opt_.tolerance_m && r.iterations > 0) break;
    const auto J6 = kin_.jacobian(q);
    Eigen::Matrix<double, 5, kNumJoints> A;
    Eigen::Matrix<double, 5, 1> b;
    A.topRows<3>() = J6.topRows<3>();
    b.head<3>() = e;
    // tilt error: rotation vector taking the current axis onto the target (its x, y world components)
    const Eigen::Vector3d tilt = T.linear().col(2).cross(a_t);
    A.bottomRows<2>() = opt_.tilt_weight * J6.block<2, kNumJoints>(3, 0);
    b.tail<2>() = opt_.tilt_weight * tilt.head<2>();
    const Eigen::Matrix<double, kNumJoints, 5> WAt = w_.asDiagonal() * A.transpose();
    Eigen::Matrix<double, 5, 5> M = A * WAt;
    M.diagonal().array() += lambda2;
    const Eigen::Matrix<double, kNumJoints, 5> Ap =
        WAt * M.ldlt().solve(Eigen::Matrix<double, 5, 5>::Identity());
    const JointVector z = 0.05 * (qc - q);
    JointVector dq = Ap * b + (z - Ap * (A * z));
    const double n = dq.norm();
    if (n > 0.3) dq *= 0.3 / n;
    q += dq;
  }
  r.error_m = (p - kin_.grasp_pose(q).translation()).norm();
  r.q = q;
  r.ok = r.error_m < 1e-5 && within_ranges(q, opt_.range_margin_rad);
  return r;
}

double Arm::max_speed_along(const JointVector& q, const Eigen::Vector3d& dir, int* binding) {
  const JointVector qd = minmax_joint_velocity(q, dir.normalized());
  // near a singularity the damped solution misses the task: no speed there
  if ((jacobian_v(q) * qd - dir.normalized()).norm() > 1e-3) {
    if (binding) *binding = -1;
    return 0.0;
  }
  const JointVector ratio = qd.cwiseAbs().cwiseQuotient(robot_.profile.velocity_rad_s);
  int j = 0;
  const double m = ratio.maxCoeff(&j);
  if (binding) *binding = j;
  return m > 0 ? 1.0 / m : 0.0;
}

double Arm::range_clearance(const JointVector& q) const {
  const JointVector lo = robot_.lower(), hi = robot_.upper();
  double c = 1.0;
  for (int i = 0; i < kNumJoints; ++i) {
    const double half = 0.5 * (hi(i) - lo(i));
    c = std::min(c, std::min(q(i) - lo(i), hi(i) - q(i)) / half);
  }
  return c;
}

bool Arm::within_ranges(const JointVector& q, double m) const {
  return ((q.array() >= robot_.lower().array() + m) && (q.array() <= robot_.upper().array() - m)).all();
}

JointVector Arm::search_configuration(const JointVector& q_seed, const Eigen::Vector3d& dir,
                                      const Eigen::Vector3d& axis_target, int iterations, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0, 1);
  auto score = [&](const JointVector& q) {
    const double tilt = std::acos(std::clamp(axis(q).dot(axis_target.normalized()), -1.0, 1.0));
    const double c = range_clearance(q);
    if (c <= 0.05) return -1e9;
    return max_speed_along(q, dir) * std::min(1.0, c / 0.3) - 5.0 * tilt;
  };
  JointVector best = q_seed;
  double best_s = score(best);
  double step = 0.3;
  for (int it = 0; it < iterations; ++it) {
    JointVector cand = best;
    for (int i = 0; i < kNumJoints; ++i) cand(i) += step * nd(rng);
    const double s = score(cand);
    if (s > best_s) {
      best = cand;
      best_s = s;
    }
    if (it % 100 == 99) step *= 0.5;
  }
  return best;
}

}  // namespace juggler::planner

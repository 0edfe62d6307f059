#include "arm.hpp"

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

Eigen::Matrix<double, 3, kNumJoints> Arm::jacobian_v(const JointVector& q) { return kin_.jacobian(q).topRows<3>(); }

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
  const JointVector start = joint_velocity(q, v, q);  // weighted pseudo-inverse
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

IkResult Arm::solve_ik(const JointVector& q_start, const Eigen::Vector3d& p, const Eigen::Vector3d& axis_target,
                       const JointVector& qc) {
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
    const Eigen::Matrix<double, kNumJoints, 5> Ap = WAt * M.ldlt().solve(Eigen::Matrix<double, 5, 5>::Identity());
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

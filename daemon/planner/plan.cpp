#include "plan.hpp"

#include <cmath>
#include <cstdio>

namespace juggler::planner {

int Plan::piece_at(double t) const {
  int k = 0;
  for (int i = 0; i < static_cast<int>(pieces.size()); ++i)
    if (pieces[i].t0_s <= t) k = i;
  return k;
}

JointSample Plan::sample(double t, int order) const {
  if (pieces.empty()) return {};
  const auto& p = pieces[piece_at(t)];
  return p.spline.evaluate(t - p.t0_s, order);
}

bool Plan::holding_at(double t) const { return !pieces.empty() && pieces[piece_at(t)].holding; }

LimitChecker::LimitChecker(const RobotDescription& robot, double m, double r)
    : robot_(robot), empty_(robot), held_(robot, m, r) {}

double LimitChecker::torque_margin(const Plan& plan, double t0, double t1, double dt, int* joint) {
  double margin = 1;
  for (double t = t0; t <= t1 + 1e-12; t += dt) {
    const auto s = plan.sample(t);
    auto& kin = plan.holding_at(t) ? held_ : empty_;
    const JointVector tau = kin.inverse_dynamics(s.q, s.qd, s.qdd);
    const JointVector ratio = tau.cwiseAbs().cwiseQuotient(robot_.profile.torque_nm);
    int j;
    const double m = 1 - ratio.maxCoeff(&j);
    if (m < margin) {
      margin = m;
      if (joint) *joint = j;
    }
  }
  return margin;
}

CheckReport LimitChecker::check(const Plan& plan, const CheckOptions& o, double t_from, double t_to) {
  CheckReport r;
  if (plan.pieces.empty()) return r;
  if (t_to <= t_from) {
    t_from = plan.t_begin();
    t_to = plan.t_end();
  }
  const JointVector lo = robot_.lower(), hi = robot_.upper();
  const auto& L = robot_.profile;
  double worst_margin = 2;
  auto note = [&](double t, LimitKind k, int j, double value, double limit, double& margin) {
    const double m = 1 - std::abs(value) / limit;
    if (m < margin) margin = m;
    if (m < worst_margin) {
      worst_margin = m;
      r.binding = k;
      r.binding_joint = j;
    }
    if (m < 0) {
      if (r.violations == 0) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "t=%.4f s: %s joint %d |%g| > %g", t, limit_name(k), j + 1, std::abs(value), limit);
        r.first_violation = buf;
      }
      ++r.violations;
    }
  };
  // samples at dt plus the exact end
  const int n = static_cast<int>(std::floor((t_to - t_from) / o.dt_s + 1e-9)) + 1;
  for (int k = 0; k <= n; ++k) {
    const double t = (k == n) ? t_to : t_from + k * o.dt_s;
    if (k == n && t - (t_from + (n - 1) * o.dt_s) < 1e-9) break;
    ++r.samples;
    const auto s = plan.sample(t);
    for (int j = 0; j < kNumJoints; ++j) {
      // position: distance to the nearer bound relative to the half range
      const double mid = 0.5 * (hi(j) + lo(j)), half = 0.5 * (hi(j) - lo(j));
      note(t, LimitKind::Position, j, s.q(j) - mid, half, r.margin_position);
      note(t, LimitKind::Velocity, j, s.qd(j), L.velocity_rad_s(j), r.margin_velocity);
      note(t, LimitKind::Acceleration, j, s.qdd(j), L.acceleration_rad_s2(j), r.margin_acceleration);
    }
    auto& kin = plan.holding_at(t) ? held_ : empty_;
    const JointVector tau = kin.inverse_dynamics(s.q, s.qd, s.qdd);
    for (int j = 0; j < kNumJoints; ++j) note(t, LimitKind::Torque, j, tau(j), L.torque_nm(j), r.margin_torque);
    for (const auto& w : plan.windows) {
      if (t < w.t0_s - 1e-9 || t > w.t1_s + 1e-9) continue;
      const double e = (empty_.grasp_pose(s.q).translation() - w.ball.position(t)).norm();
      r.max_tracking_error_m = std::max(r.max_tracking_error_m, e);
      if (e > o.tracking_tolerance_m) {
        if (r.violations == 0) r.first_violation = "t=" + std::to_string(t) + " s: grasp point " + std::to_string(e * 1e3) + " mm off the ball";
        ++r.violations;
      }
    }
  }
  // continuity at the joins
  for (std::size_t i = 1; i < plan.pieces.size(); ++i) {
    const auto& a = plan.pieces[i - 1];
    const auto& b = plan.pieces[i];
    if (b.t0_s < t_from || b.t0_s > t_to) continue;
    const auto sa = a.spline.evaluate(b.t0_s - a.t0_s, 2);
    const auto sb = b.spline.evaluate(0, 2);
    const double d = std::max({(sa.q - sb.q).cwiseAbs().maxCoeff(), (sa.qd - sb.qd).cwiseAbs().maxCoeff(),
                               (sa.qdd - sb.qdd).cwiseAbs().maxCoeff()});
    r.max_discontinuity = std::max(r.max_discontinuity, d);
    if (d > o.continuity_tolerance) {
      if (r.violations == 0) r.first_violation = "discontinuity " + std::to_string(d) + " at the start of piece " + std::to_string(i) + " (" + b.label + ")";
      ++r.violations;
    }
  }
  return r;
}

}  // namespace juggler::planner

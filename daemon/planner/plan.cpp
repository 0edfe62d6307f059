#include "daemon/planner/plan.hpp"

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
    : robot_(robot), empty_(robot), held_(robot, m, r), ball_radius_m_(r) {}

double LimitChecker::floor_clearance(const JointVector& q) {
  empty_.link_poses(q, frames_);
  double low = INFINITY;
  for (int i = 0; i < kNumJoints; ++i) {
    const Eigen::Vector3d a = frames_[i].translation();
    const Eigen::Vector3d b = i + 1 < kNumJoints ? frames_[i + 1].translation() : frames_[i] * robot_.flange;
    low = std::min(low, std::min(a.z(), b.z()) - robot_.joints[i].radius_m);
  }
  // the gripper body's corners (a box on the flange)
  const auto& g = robot_.gripper;
  const Eigen::Isometry3d flange = frames_[kNumJoints - 1] * Eigen::Translation3d(robot_.flange);
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1 ? 1 : -1) * g.body_half_size.x(),
                                 (c & 2 ? 1 : -1) * g.body_half_size.y(),
                                 (c & 4 ? 2 : 0) * g.body_half_size.z());
    low = std::min(low, (flange * corner).z());
  }
  return low + robot_.mount_height_m;  // the floor lies mount_height_m below the base
}

double LimitChecker::min_floor_clearance(const Plan& plan, double t0, double t1, double dt, double* at) {
  double low = INFINITY;
  for (double t = t0; t <= t1 + 1e-12; t += dt) {
    const double c = floor_clearance(plan.sample(t, 0).q);
    if (c < low) {
      low = c;
      if (at) *at = t;
    }
  }
  return low;
}

double LimitChecker::penetration(const Eigen::Vector3d& e, double opening) const {
  const auto& g = robot_.gripper;
  const Eigen::Vector3d c = e + g.grasp_point;  // ball centre in the flange frame
  // signed distance from the ball centre to a box (positive outside), minus the radius
  auto depth = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
    const Eigen::Vector3d d = (c - centre).cwiseAbs() - half;
    const double outside = d.cwiseMax(0.0).norm(), inside = std::min(d.maxCoeff(), 0.0);
    return ball_radius_m_ - (outside + inside);
  };
  double p = depth({0, 0, g.body_half_size.z()}, g.body_half_size);
  const double zf = g.finger_base_z + g.finger_half_size.z();
  for (int side : {-1, 1})
    p = std::max(p, depth({side * (0.5 * opening + g.finger_half_size.x()), 0, zf}, g.finger_half_size));
  return p;
}

double LimitChecker::window_ratio(const Plan& plan, const TrackWindow& w, double dt, double tol,
                                  double* t_worst, Eigen::Vector3d* offset) {
  double worst = 0;
  auto sample = [&](double t, bool inside) {
    if (t < plan.t_begin() - 1e-9 || t > plan.t_end() + 1e-9) return;
    const auto T = empty_.grasp_pose(plan.sample(t, 0).q);
    const Eigen::Vector3d e = T.linear().transpose() * (w.ball.position(t) - T.translation());
    double r;
    if (inside)
      r = w.box_m.isZero() ? e.norm() / tol : e.cwiseAbs().cwiseQuotient(w.box_m).maxCoeff();
    else
      r = 1 + penetration(e, w.opening_at(t)) / ball_radius_m_;
    if (r > worst) {
      worst = r;
      if (t_worst) *t_worst = t;
      if (offset) *offset = e;
    }
  };
  for (double t = w.t0_s; t <= w.t1_s + 1e-9; t += dt) sample(t, true);
  if (w.clear_s > 0) {
    const double a = w.is_catch ? w.t0_s - w.clear_s : w.t1_s, b = w.is_catch ? w.t0_s : w.t1_s + w.clear_s;
    for (double t = a; t <= b + 1e-9; t += dt) sample(t, false);
  }
  return worst;
}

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
        std::snprintf(buf, sizeof buf, "t=%.4f s: %s joint %d |%g| > %g", t, limit_name(k), j + 1,
                      std::abs(value), limit);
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
    for (int j = 0; j < kNumJoints; ++j)
      note(t, LimitKind::Torque, j, tau(j), L.torque_nm(j), r.margin_torque);
    const double fc = floor_clearance(s.q);
    r.min_floor_clearance_m = std::min(r.min_floor_clearance_m, fc);
    if (fc < o.floor_clearance_m) {
      if (r.violations == 0) {
        char buf[120];
        std::snprintf(buf, sizeof buf, "t=%.4f s: the arm %.3f m above the floor (< %.3f)", t, fc,
                      o.floor_clearance_m);
        r.first_violation = buf;
      }
      ++r.violations;
    }
  }
  // the ball inside its box while the fingers move, and clear of the gripper around the windows
  for (const auto& w : plan.windows) {
    if (w.t1_s < t_from || w.t0_s > t_to) continue;
    double tw = 0;
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    const double ratio = window_ratio(plan, w, o.dt_s, o.tracking_tolerance_m, &tw, &e);
    r.max_window_ratio = std::max(r.max_window_ratio, ratio);
    if (tw >= w.t0_s - 1e-9 && tw <= w.t1_s + 1e-9)
      r.max_tracking_error_m = std::max(r.max_tracking_error_m, e.norm());
    if (ratio > 1) {
      if (r.violations == 0) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "t=%.4f s: ball %s at [%.1f %.1f %.1f] mm from the grasp point (ratio %.2f)", tw,
                      w.is_catch ? "catch" : "release", 1e3 * e.x(), 1e3 * e.y(), 1e3 * e.z(), ratio);
        r.first_violation = buf;
      }
      ++r.violations;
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
      if (r.violations == 0)
        r.first_violation = "discontinuity " + std::to_string(d) + " at the start of piece " +
                            std::to_string(i) + " (" + b.label + ")";
      ++r.violations;
    }
  }
  return r;
}

}  // namespace juggler::planner

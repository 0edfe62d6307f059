#include "daemon/planner/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "daemon/common/robot_kdl.hpp"

namespace juggler::planner {

std::string limit_label(LimitKind k, int joint) {
  std::string s = limit_name(k);
  if (joint >= 0) s += " joint " + std::to_string(joint + 1);
  return s;
}

bool feasible_apex(Planner& pl, int balls, double apex, const EnvelopeOptions& o, double* dwell_out,
                   std::string* why) {
  double best_margin = -1;
  bool found = false;
  std::string last;
  for (double D = o.dwell_min_s; D <= o.dwell_max_s + 1e-9; D += o.dwell_step_s) {
    const auto err = pl.set_pattern({balls, apex, D});
    if (!err.empty()) {
      // prefer a reason from the optimiser over a timing reason
      if (last.empty() || pl.nominal().binding != LimitKind::Solver) last = err;
      continue;
    }
    const auto& c = pl.nominal().cycle_check;
    const double m = std::min({c.margin_velocity, c.margin_acceleration, c.margin_torque});
    if (m > best_margin) {
      best_margin = m;
      found = true;
      if (dwell_out) *dwell_out = D;
    }
  }
  if (why) *why = last;
  return found;
}

EnvelopeEntry search_pattern(Planner& pl, int balls, const EnvelopeOptions& o) {
  EnvelopeEntry e;
  e.balls = balls;
  std::set<double> grid;
  for (double h = o.apex_min_m; h <= o.apex_max_m + 1e-9; h += o.apex_step_m)
    grid.insert(std::round(h * 1000) / 1000);
  for (double h : o.extra_heights_m) grid.insert(h);
  std::string blocked;
  for (double h : grid) {
    double D = 0;
    std::string why;
    const bool ok = feasible_apex(pl, balls, h, o, &D, &why);
    e.patterns_tried += static_cast<int>((o.dwell_max_s - o.dwell_min_s) / o.dwell_step_s) + 1;
    e.heights.push_back({h, ok});
    if (ok) {
      e.exists = true;
      e.apex_m = h;
      e.dwell_s = D;
      blocked.clear();
    } else if (e.exists && blocked.empty()) {
      blocked = why;
    } else if (!e.exists) {
      // keep the reason from the highest apex that is not just the pattern timing
      const bool timing =
          why.find("too short") != std::string::npos || why.find("no time") != std::string::npos;
      if (e.blocked_by.empty() || !timing) e.blocked_by = why;
    }
  }
  if (e.exists) {
    e.blocked_by = blocked.empty() ? "none up to the grid's top" : blocked;
    pl.set_pattern({balls, e.apex_m, e.dwell_s});
    const auto& n = pl.nominal();
    e.beat_s = n.beat_s;
    e.flight_s = n.flight_s;
    e.throw_speed_mps = n.ballistic.v_throw.norm();
    e.binding = limit_label(n.cycle_check.binding, n.cycle_check.binding_joint);
  }
  return e;
}

AccelCapacity vertical_accel_capacity(Arm& arm, const JointLimits& L, double max_tilt_rad, int samples,
                                      unsigned seed) {
  AccelCapacity c;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double min_axis_z = std::cos(max_tilt_rad);
  for (int k = 0; k < samples; ++k) {
    JointVector q;
    for (int j = 0; j < kNumJoints; ++j) q(j) = L.q_lower(j) + u(rng) * (L.q_upper(j) - L.q_lower(j));
    if (arm.position(q).z() < 0.3) continue;
    ++c.samples;
    const double a = arm.jacobian_v(q).row(2).cwiseAbs().dot(L.qdd_max);
    c.any_mps2 = std::max(c.any_mps2, a);
    if (arm.axis(q).z() >= min_axis_z && a > c.gripper_up_mps2) {
      c.gripper_up_mps2 = a;
      c.q_best = q;
    }
  }
  // then climb from the best catching posture (shrinking random steps) toward the local maximum
  std::normal_distribution<double> nd(0, 1);
  double step = 0.2;
  for (int k = 0; k < 4000 && c.samples > 0; ++k, step *= 0.999) {
    JointVector q = c.q_best;
    for (int j = 0; j < kNumJoints; ++j) q(j) = std::clamp(q(j) + step * nd(rng), L.q_lower(j), L.q_upper(j));
    if (arm.position(q).z() < 0.3 || arm.axis(q).z() < min_axis_z) continue;
    const double a = arm.jacobian_v(q).row(2).cwiseAbs().dot(L.qdd_max);
    if (a > c.gripper_up_mps2) {
      c.gripper_up_mps2 = a;
      c.q_best = q;
    }
  }
  c.any_mps2 = std::max(c.any_mps2, c.gripper_up_mps2);
  return c;
}

std::vector<PostureResult> scan_postures(const RobotDescription& robot, PlannerConfig cfg, int balls,
                                         const std::vector<double>& q2s, const std::vector<double>& q4s,
                                         const std::vector<double>& tilts, double offset_deg,
                                         const EnvelopeOptions& o) {
  const double d2r = M_PI / 180;
  std::vector<PostureResult> out;
  for (double q2 : q2s)
    for (double q4 : q4s)
      for (double tilt : tilts) {
        PostureResult r;
        r.q2_deg = q2;
        r.q4_deg = q4;
        r.tilt_deg = tilt;
        const double q6 = tilt - q2 + q4;  // joint 2 and 6 pitch the same way, joint 4 the other (axis -y)
        r.q_throw << 0, q2, 0, q4, 0, q6, 0;
        r.q_throw *= d2r;
        r.q_catch = r.q_throw;
        r.q_catch(0) = offset_deg * d2r;
        if (!(q6 * d2r > robot.lower()(5) + cfg.range_margin_rad &&
              q6 * d2r < robot.upper()(5) - cfg.range_margin_rad))
          continue;
        cfg.q_throw = r.q_throw;
        cfg.q_catch = r.q_catch;
        cfg.q_throw_several = cfg.q_catch_several =
            JointVector::Zero();  // the scanned posture for every ball count
        Planner pl(robot, cfg);
        if (pl.arm().position(r.q_catch).z() < 0.3) continue;  // a hand that low leaves no room below it
        r.envelope = search_pattern(pl, balls, o);
        out.push_back(r);
      }
  std::stable_sort(out.begin(), out.end(), [](const PostureResult& a, const PostureResult& b) {
    return a.envelope.apex_m > b.envelope.apex_m;
  });
  return out;
}

double empty_phase_accel_mps2(int balls, double T, double D) {
  const double E = (T + D) / balls - D;
  return E > 0 ? kGravity * T / E : INFINITY;
}

JointVector torque_acceleration_bound(const RobotDescription& robot, int samples, unsigned seed) {
  RobotKinematics kin(robot);
  std::mt19937 rng(seed);
  JointVector best = JointVector::Zero();
  const JointVector lo = robot.lower(), hi = robot.upper();
  for (int k = 0; k <= samples; ++k) {
    // first the arm stretched straight up (q = 0), where every link lies nearest the axes of the joints below
    JointVector q = JointVector::Zero();
    if (k > 0)
      for (int i = 0; i < kNumJoints; ++i) q(i) = std::uniform_real_distribution<double>(lo(i), hi(i))(rng);
    const auto m = kin.mass_matrix(q);
    for (int i = 0; i < kNumJoints; ++i) best(i) = std::max(best(i), robot.profile.torque_nm(i) / m(i, i));
  }
  return best;
}

}  // namespace juggler::planner

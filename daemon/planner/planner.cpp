#include "planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace juggler::planner {

namespace {
// Time [s] for fingers starting at rest to travel `mm` with speed and acceleration limits.
double finger_time(double mm, double v, double a) {
  if (mm <= 0) return 0;
  const double s_acc = v * v / (2 * a);
  return mm <= s_acc ? std::sqrt(2 * mm / a) : v / a + (mm - s_acc) / v;
}

// Plan times land on whole microseconds of the robot clock (PLAN carries integer utimes).
double round_us(double t_s) { return std::round(t_s * 1e6) * 1e-6; }

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Boundary rest_at(const JointVector& q) {
  Boundary b;
  b.q = q;
  return b;
}
}  // namespace

double GripperTiming::close_window_s() const {
  return latency_s + finger_time(open_width_mm - ball_diameter_mm, speed_mm_s, accel_mm_s2);
}

double GripperTiming::release_window_s() const {
  return latency_s + finger_time(release_gap_mm, speed_mm_s, accel_mm_s2);
}

Boundary boundary_at(const BSpline& s, double t) {
  const auto x = s.evaluate(t, 2);
  Boundary b;
  b.q = x.q;
  b.qd = x.qd;
  b.qdd = x.qdd;
  return b;
}

Planner::Planner(const RobotDescription& robot, const PlannerConfig& cfg)
    : robot_(robot), cfg_(cfg), arm_(robot, cfg.ik), checker_(robot, cfg.ball_mass_kg, cfg.ball_radius_m) {
  limits_.q_lower = robot.lower().array() + cfg.range_margin_rad;
  limits_.q_upper = robot.upper().array() - cfg.range_margin_rad;
  limits_.qd_max = robot.profile.velocity_rad_s * cfg.velocity_scale;
  limits_.qdd_max = robot.profile.acceleration_rad_s2 * cfg.acceleration_scale;
}

Planner::Event Planner::make_event(const BallFlight& ball, double t0, double w, const JointVector& q0,
                                  const JointVector& qc, const char* label, const JointVector* given_bias) {
  Event ev;
  // the fastest joint velocity for the ball's velocity here (min-max), kept in the null space of the task;
  // re-plans pass the nominal one (near the nominal configuration it is as good, and cheaper)
  const JointVector bias = given_bias ? *given_bias : arm_.minmax_joint_velocity(q0, ball.velocity(t0));
  if (cfg_.contact == ContactModel::Instant || w <= 0) {
    ev.before.q = q0;
    ev.before.qd = arm_.joint_velocity(q0, ball.velocity(t0), qc, &bias);
    ev.before.qdd.setZero();
    ev.after = ev.before;
    const JointVector r = ev.before.qd.cwiseAbs().cwiseQuotient(limits_.qd_max);
    ev.ratio = r.maxCoeff(&ev.joint);
    ev.kind = LimitKind::Velocity;
    if ((arm_.jacobian_v(q0) * ev.before.qd - ball.velocity(t0)).norm() > 1e-3) ev.why = "singular configuration";
    return ev;
  }
  const auto path = track_path(
      arm_, q0, qc, t0, t0 + w, cfg_.track_dt_s, [&](double t) { return ball.position(t); },
      [&](double t) { return ball.velocity(t); }, &bias);
  const int n = std::min<int>(cfg_.window_control_points, static_cast<int>(path.t_s.size()));
  if (n < cfg_.traj.degree + 1) {
    ev.why = "window too short";
    return ev;
  }
  ev.has_piece = true;
  ev.piece.t0_s = t0;
  ev.piece.spline = fit_samples(path.t_s, path.q, cfg_.traj.degree, n);
  ev.piece.label = label;
  ev.piece.holding = true;
  if (path.max_error_m > 1e-3 || !ev.piece.spline.control_points().allFinite()) {
    ev.why = std::string("cannot track the ball over the ") + label + " window (" + std::to_string(path.max_error_m) + " m)";
    ev.kind = LimitKind::Tracking;
    return ev;
  }
  ev.before = boundary_at(ev.piece.spline, 0);
  ev.after = boundary_at(ev.piece.spline, w);
  ev.ratio = sampled_ratio(ev.piece.spline, limits_, 0.002, &ev.kind, &ev.joint);
  if (ev.ratio > 1)
    ev.why = std::string(limit_name(ev.kind)) + " limit of joint " + std::to_string(ev.joint + 1) + " in the " + label + " window";
  return ev;
}

std::string Planner::set_pattern(const PatternSpec& spec) {
  Nominal& n = nominal_;
  n = Nominal{};
  n.spec = spec;
  auto fail = [&](const std::string& why, LimitKind k = LimitKind::Solver, int j = -1) {
    n.ok = false;
    n.why = why;
    n.binding = k;
    n.binding_joint = j;
    return why;
  };
  if (spec.balls < 1) return fail("pattern needs at least one ball");
  n.p_throw = arm_.position(cfg_.q_throw);
  n.p_catch = arm_.position(cfg_.q_catch);
  n.axis_throw = arm_.axis(cfg_.q_throw);
  n.axis_catch = arm_.axis(cfg_.q_catch);
  if (!(spec.apex_m > std::max(0.0, n.p_catch.z() - n.p_throw.z()) + 1e-3))
    return fail("apex must be above the catch point");
  n.ballistic = throw_for_apex(n.p_throw, n.p_catch, spec.apex_m);
  n.flight_s = n.ballistic.flight_time_s;
  n.beat_s = (n.flight_s + spec.dwell_s) / spec.balls;
  n.empty_s = round_us(n.beat_s - spec.dwell_s);
  const bool instant = cfg_.contact == ContactModel::Instant;
  n.w_catch_s = instant ? 0.0 : round_us(cfg_.gripper.close_window_s());
  n.w_release_s = instant ? 0.0 : round_us(cfg_.gripper.release_window_s());
  n.spec.dwell_s = round_us(spec.dwell_s);
  const double D = n.spec.dwell_s, E = n.empty_s, wc = n.w_catch_s, wr = n.w_release_s;
  if (D - wc < cfg_.min_free_s) return fail("dwell " + std::to_string(D) + " s leaves no time to carry the ball");
  if (E - wr < cfg_.min_free_s)
    return fail("empty-hand time " + std::to_string(E) + " s too short (beat " + std::to_string(n.beat_s) + " s)");
  // separation of the balls of the pattern (same parabola, shifted by whole beats)
  n.min_separation_m = INFINITY;
  const BallFlight f{n.p_throw, n.ballistic.v_throw, 0.0};
  for (int k = 1; k < spec.balls; ++k) {
    const double lag = k * n.beat_s;
    if (lag >= n.flight_s) break;
    BallFlight g = f;
    g.t0_s = lag;  // thrown lag later
    n.min_separation_m = std::min(n.min_separation_m, min_distance(f, g, lag, n.flight_s, 1e-3));
  }
  if (spec.balls > 1 && n.min_separation_m < 2 * cfg_.ball_radius_m + cfg_.separation_margin_m)
    return fail("balls pass " + std::to_string(n.min_separation_m * 1e3) + " mm apart in the air", LimitKind::Tracking);

  const BallFlight catch_ball{n.p_catch, n.ballistic.v_catch, 0.0};
  const BallFlight release_ball{n.p_throw, n.ballistic.v_throw, D};
  const Event ec = make_event(catch_ball, 0, wc, cfg_.q_catch, cfg_.q_catch, "catch");
  if (!ec.why.empty()) return fail(ec.why, ec.kind, ec.joint);
  const Event er = make_event(release_ball, D, wr, cfg_.q_throw, cfg_.q_throw, "release");
  if (!er.why.empty()) return fail(er.why, er.kind, er.joint);
  if (ec.ratio > 1) return fail("catch velocity beyond the limit of joint " + std::to_string(ec.joint + 1), ec.kind, ec.joint);
  if (er.ratio > 1) return fail("throw velocity beyond the limit of joint " + std::to_string(er.joint + 1), er.kind, er.joint);
  auto dwell = solve_segment(D - wc, ec.after, er.before, limits_, cfg_.traj);
  if (!dwell.ok) return fail("dwell: " + dwell.why, dwell.binding, dwell.binding_joint);
  auto ret = solve_segment(E - wr, er.after, ec.before, limits_, cfg_.traj);
  if (!ret.ok) return fail("return: " + ret.why, ret.binding, ret.binding_joint);
  n.binding = dwell.worst_ratio > ret.worst_ratio ? dwell.binding : ret.binding;
  n.binding_joint = dwell.worst_ratio > ret.worst_ratio ? dwell.binding_joint : ret.binding_joint;
  const PlanPiece pd{wc, dwell.spline, true, "dwell"};
  const PlanPiece pe{D + wr, ret.spline, false, "return"};
  n.cycle.pieces.clear();
  if (ec.has_piece) n.cycle.pieces.push_back(ec.piece);
  n.cycle.pieces.push_back(pd);
  if (er.has_piece) n.cycle.pieces.push_back(er.piece);
  n.cycle.pieces.push_back(pe);
  if (!instant) n.cycle.windows = {{0, wc, catch_ball, 0, true}, {D, D + wr, release_ball, 0, false}};
  n.cycle_check = checker_.check(n.cycle);
  const double tmargin = 1 - cfg_.torque_scale;
  if (!n.cycle_check.ok() || n.cycle_check.margin_torque < tmargin) {
    if (n.cycle_check.margin_torque < tmargin)
      return fail("torque limit of joint " + std::to_string(n.cycle_check.binding_joint + 1) + " (margin " +
                      std::to_string(n.cycle_check.margin_torque) + ")", LimitKind::Torque, n.cycle_check.binding_joint);
    return fail("cycle check: " + n.cycle_check.first_violation, n.cycle_check.binding, n.cycle_check.binding_joint);
  }
  // the tail: release at 0, return, the nominal catch, stop at rest holding the ball
  n.tail = Plan{};
  if (er.has_piece) {
    PlanPiece tr = er.piece;
    tr.t0_s = 0;
    n.tail.pieces.push_back(tr);
  }
  PlanPiece te = pe;
  te.t0_s = wr;
  n.tail.pieces.push_back(te);
  if (ec.has_piece) {
    PlanPiece tc = ec.piece;
    tc.t0_s = E;
    n.tail.pieces.push_back(tc);
  }
  n.release_boundary = er.before;
  n.catch_qd = ec.before.qd;
  if (!instant) {
    const BallFlight tail_catch{n.p_catch, n.ballistic.v_catch, E};
    const BallFlight tail_release{n.p_throw, n.ballistic.v_throw, 0};
    n.tail.windows = {{0, wr, tail_release, 0, false}, {E, E + wc, tail_catch, 0, true}};
  }
  const auto& last = n.tail.pieces.back();
  auto st = stop(E + wc, last.spline.evaluate(last.spline.t_end(), 2), true);
  if (!st.ok) return fail("cannot stop after the catch: " + st.why, st.binding, st.binding_joint);
  for (const auto& p : st.plan.pieces) n.tail.pieces.push_back(p);
  n.ok = true;
  n.why.clear();
  return "";
}

ReplanResult Planner::stop(double t0, const JointSample& s, bool holding) {
  ReplanResult r;
  const double start = now_ms();
  Boundary b0;
  b0.q = s.q;
  b0.qd = s.qd;
  b0.qdd = s.qdd;
  Boundary b1;
  b1.has_q = false;
  for (double T : cfg_.stop_durations_s) {
    auto seg = solve_segment(T, b0, b1, limits_, cfg_.traj);
    r.binding = seg.binding;
    r.binding_joint = seg.binding_joint;
    r.worst_ratio = seg.worst_ratio;
    if (!seg.ok) {
      r.why = seg.why;
      continue;
    }
    Plan p;
    p.pieces = {{t0, seg.spline, holding, "stop"}};
    int j = -1;
    r.torque_margin = checker_.torque_margin(p, t0, t0 + T, cfg_.torque_check_dt_s, &j);
    if (r.torque_margin < 1 - cfg_.torque_scale) {
      r.why = "torque limit of joint " + std::to_string(j + 1);
      r.binding = LimitKind::Torque;
      r.binding_joint = j;
      continue;
    }
    r.ok = true;
    r.why.clear();
    r.plan = std::move(p);
    break;
  }
  r.solve_ms = now_ms() - start;
  return r;
}

ReplanResult Planner::move_to(double t0, const JointVector& q_from, const JointVector& q_to, bool holding) {
  ReplanResult r;
  const double start = now_ms();
  const JointVector dq = (q_to - q_from).cwiseAbs();
  // at about half the speed and acceleration limits: a repositioning is not urgent, and the measured speed
  // of a fast point-to-point move overshoots the plan (the robot faults at its speed limit)
  double T = 0.2;
  for (int j = 0; j < kNumJoints; ++j)
    T = std::max({T, 3.8 * dq(j) / limits_.qd_max(j), std::sqrt(12.0 * dq(j) / limits_.qdd_max(j))});
  for (int it = 0; it < 25; ++it, T *= 1.2) {
    auto seg = solve_segment(T, rest_at(q_from), rest_at(q_to), limits_, cfg_.traj);
    r.binding = seg.binding;
    r.binding_joint = seg.binding_joint;
    if (!seg.ok) {
      r.why = seg.why;
      continue;
    }
    Plan p;
    p.pieces = {{t0, seg.spline, holding, "move"}};
    int j = -1;
    r.torque_margin = checker_.torque_margin(p, t0, t0 + T, cfg_.torque_check_dt_s, &j);
    if (r.torque_margin < 1 - cfg_.torque_scale) continue;
    r.ok = true;
    r.why.clear();
    r.worst_ratio = seg.worst_ratio;
    r.plan = std::move(p);
    break;
  }
  r.solve_ms = now_ms() - start;
  return r;
}

ReplanResult Planner::replan(const ReplanRequest& q) {
  ReplanResult r;
  const double start = now_ms();
  const Nominal& n = nominal_;
  if (!n.ok) {
    r.why = "no feasible pattern: " + n.why;
    r.solve_ms = now_ms() - start;
    return r;
  }
  if (!q.state.q.allFinite() || !q.state.qd.allFinite() || !q.state.qdd.allFinite() || !q.ball.p0.allFinite() ||
      !q.ball.v0.allFinite()) {
    r.why = "non-finite re-planning input";
    r.solve_ms = now_ms() - start;
    return r;
  }
  const double ts = q.t_splice_s, tr = q.t_release_s, wc = n.w_catch_s;
  const Boundary b_splice{q.state.q, q.state.qd, q.state.qdd, true, true, true};
  const Boundary b_release = n.release_boundary;
  struct Candidate {
    double t_c, ratio;
    PlanPiece to, c, dwell;
    JointVector q_c;
    bool nlopt = false, has_c = false;
  };
  std::vector<Candidate> good;
  const int nc = std::max(1, cfg_.catch_candidates);
  for (int i = 0; i < nc; ++i) {
    // nominal first, then alternating around it
    const int k = (i + 1) / 2 * ((i % 2) ? 1 : -1);
    const double step = nc > 1 ? cfg_.catch_window_s / ((nc - 1) / 2 + ((nc - 1) % 2)) : 0;
    const double tc = round_us(q.t_catch_nominal_s + k * step);
    ++r.candidates;
    if (tc - ts < cfg_.min_free_s || tr - tc - wc < cfg_.min_free_s) {
      r.why = "no time: catch " + std::to_string(tc - ts) + " s after the splice";
      r.binding = LimitKind::Solver;
      continue;
    }
    const Eigen::Vector3d pc = q.ball.position(tc);
    const auto ik = arm_.solve_ik(cfg_.q_catch, pc, n.axis_catch, cfg_.q_catch);
    if (!ik.ok) {
      if (ik.error_m > 1e-5) {
        r.why = "catch point out of reach (IK error " + std::to_string(ik.error_m) + " m)";
      } else {
        int j = 0;
        const JointVector mid = 0.5 * (limits_.q_lower + limits_.q_upper);
        (ik.q - mid).cwiseAbs().cwiseQuotient(0.5 * (limits_.q_upper - limits_.q_lower)).maxCoeff(&j);
        r.why = "catch configuration beyond the range of joint " + std::to_string(j + 1);
        r.binding_joint = j;
      }
      r.binding = LimitKind::Position;
      continue;
    }
    Candidate c;
    c.t_c = tc;
    c.q_c = ik.q;
    const Event ev = make_event(q.ball, tc, wc, ik.q, cfg_.q_catch, "catch", &n.catch_qd);
    if (!ev.why.empty() || ev.ratio > 1) {
      r.why = ev.why.empty() ? "catch velocity beyond the limit of joint " + std::to_string(ev.joint + 1) : ev.why;
      r.binding = ev.kind;
      r.binding_joint = ev.joint;
      continue;
    }
    const double rw = ev.ratio;
    c.has_c = ev.has_piece;
    c.c = ev.piece;
    auto s1 = solve_segment(tc - ts, b_splice, ev.before, limits_, cfg_.traj);
    if (!s1.ok) {
      r.why = "to catch: " + s1.why;
      r.binding = s1.binding;
      r.binding_joint = s1.binding_joint;
      if (s1.used_nlopt) break;  // NLopt found no way: neighbouring catch times will not either (time budget)
      continue;
    }
    auto s2 = solve_segment(tr - tc - wc, ev.after, b_release, limits_, cfg_.traj);
    if (!s2.ok) {
      r.why = "dwell: " + s2.why;
      r.binding = s2.binding;
      r.binding_joint = s2.binding_joint;
      if (s2.used_nlopt) break;
      continue;
    }
    c.ratio = std::max({rw, s1.worst_ratio, s2.worst_ratio});
    c.nlopt = s1.used_nlopt || s2.used_nlopt;
    c.to = {ts, s1.spline, false, "to-catch"};
    c.dwell = {tc + wc, s2.spline, true, "dwell"};
    good.push_back(std::move(c));
    if (good.back().ratio <= cfg_.accept_ratio) break;  // margin enough: no need to try other catch times
  }
  std::sort(good.begin(), good.end(), [](const Candidate& a, const Candidate& b) { return a.ratio < b.ratio; });
  for (auto& c : good) {
    Plan p;
    p.pieces = {c.to};
    if (c.has_c) p.pieces.push_back(c.c);
    p.pieces.push_back(c.dwell);
    int j = -1;
    const double tm = checker_.torque_margin(p, ts, tr, cfg_.torque_check_dt_s, &j);
    if (tm < 1 - cfg_.torque_scale) {
      r.why = "torque limit of joint " + std::to_string(j + 1);
      r.binding = LimitKind::Torque;
      r.binding_joint = j;
      continue;
    }
    for (auto piece : n.tail.pieces) {
      piece.t0_s += tr;
      p.pieces.push_back(piece);
    }
    if (c.has_c) p.windows.push_back({c.t_c, c.t_c + wc, q.ball, q.ball_id, true});
    for (auto w : n.tail.windows) {
      w.t0_s += tr;
      w.t1_s += tr;
      w.ball.t0_s += tr;
      w.ball_id = w.is_catch ? q.next_ball_id : q.ball_id;
      p.windows.push_back(w);
    }
    const auto& g = cfg_.gripper;
    p.events.push_back({c.t_c, true, g.grip_width_mm, g.force_n, q.ball_id});
    // instant model: the fingers open before the throw instant (the ball rides on the gripper body while the
    // hand accelerates up and leaves when the hand decelerates faster than g); windows: at the throw
    const double t_open = cfg_.contact == ContactModel::Instant ? round_us(tr - cfg_.gripper.release_window_s()) : tr;
    p.events.push_back({t_open, false, g.open_width_mm, g.force_n, q.ball_id});
    p.events.push_back({tr + n.empty_s, true, g.grip_width_mm, g.force_n, q.next_ball_id});
    r.ok = true;
    r.why.clear();
    r.plan = std::move(p);
    r.t_catch_s = c.t_c;
    r.p_catch = q.ball.position(c.t_c);
    r.q_catch = c.q_c;
    r.worst_ratio = c.ratio;
    r.torque_margin = tm;
    r.used_nlopt = c.nlopt;
    r.binding = LimitKind::None;
    break;
  }
  r.solve_ms = now_ms() - start;
  return r;
}

}  // namespace juggler::planner

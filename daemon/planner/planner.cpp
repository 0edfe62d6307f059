#include "daemon/planner/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace juggler::planner {

namespace {
// Plan times land on whole microseconds of the robot clock (PLAN carries integer utimes).
double round_us(double t_s) { return std::round(t_s * 1e6) * 1e-6; }

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Boundary rest_at(const JointVector& q) {
  Boundary b;
  b.q = q;
  return b;
}
}  // namespace

double GripperTiming::close_window_s() const {
  return latency_s +
         motion.travel_time_s(open_width_mm, ball_diameter_mm, grip_width_mm, force_n, finger_mass_kg);
}

double GripperTiming::preshape_s(double from_width_mm) const {
  if (from_width_mm <= open_width_mm) return latency_s;
  return latency_s +
         motion.travel_time_s(from_width_mm, open_width_mm, open_width_mm, force_n, finger_mass_kg);
}

// The fingers squeeze the ball (blocked at its diameter) and open toward the release width.
double GripperTiming::release_window_s() const {
  return latency_s + motion.travel_time_s(ball_diameter_mm, ball_diameter_mm + release_gap_mm,
                                          release_width_mm, force_n, finger_mass_kg);
}

double GripperTiming::release_rate_mm_s() const {
  return motion.speed_at_mm_s(grip_width_mm, ball_diameter_mm + release_gap_mm, release_width_mm, force_n,
                              finger_mass_kg);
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
  cfg_.gripper.motion = robot.gripper.motion;  // the gripper profile is the robot description's
  cfg_.gripper.finger_mass_kg = robot.gripper.finger_mass_kg;
  q_single_[0] = cfg.q_throw;
  q_single_[1] = cfg.q_catch;
  limits_.q_lower = robot.lower().array() + cfg.range_margin_rad;
  limits_.q_upper = robot.upper().array() - cfg.range_margin_rad;
  limits_.qd_max = robot.profile.velocity_rad_s * cfg.velocity_scale;
  limits_.qdd_max = robot.profile.acceleration_rad_s2 * cfg.acceleration_scale;
}

Planner::Event Planner::make_event(const BallFlight& ball, double t0, const JointVector& q0,
                                   const JointVector& qc, bool is_catch, const JointVector* given_bias) {
  Event ev;
  // the fastest joint velocity for the ball's velocity here (min-max), kept in the null space of the task;
  // re-plans pass the nominal one (near the nominal configuration it is as good, and cheaper)
  const JointVector bias = given_bias ? *given_bias : arm_.minmax_joint_velocity(q0, ball.velocity(t0));
  ev.state.q = q0;
  ev.state.qd = arm_.joint_velocity(q0, ball.velocity(t0), qc, &bias);
  ev.state.qdd.setZero();
  const bool windows = cfg_.contact == ContactModel::Windows;
  const double w = windows ? (is_catch ? nominal_.w_catch_s : nominal_.w_release_s) : 0.0;
  if (windows && !is_catch && w <= 0) {
    // the ball leaves the pads now: from here on the hand must fall behind it (decelerate harder than g along
    // the gripper axis), not drift sideways into a finger
    const Eigen::Vector3d a = Eigen::Vector3d(0, 0, -kGravity) - cfg_.release_decel_mps2 * arm_.axis(q0);
    ev.state.qdd = arm_.contact_acceleration(q0, ev.state.qd, a, cfg_.release_box_mps2, limits_.qdd_max,
                                             cfg_.accel_share);
  }
  if (w > 0) {
    // relative acceleration d held over the window moves the ball d w^2 / 8 from its place at the middle
    // relative jerk j held over w/2 moves it j w^3 / 48: the box is shared between the two
    const Eigen::Vector3d box_a = cfg_.catch_box_m * (8.0 / (w * w)) * cfg_.box_share;
    const Eigen::Vector3d box_j = cfg_.catch_box_m * (48.0 / (w * w * w)) * (1 - cfg_.box_share);
    ev.state.qdd = arm_.contact_acceleration(q0, ev.state.qd, Eigen::Vector3d(0, 0, -kGravity), box_a,
                                             limits_.qdd_max, cfg_.accel_share);
    ev.state.qddd = arm_.contact_jerk(q0, ev.state.qd, ev.state.qdd, box_j, limits_.qdd_max);
    // the window piece: q(tau) = q + qd tau + qdd tau^2 / 2 + qddd tau^3 / 6, exactly a quintic B-spline
    std::vector<double> ts;
    std::vector<JointVector> qs;
    for (int k = 0; k <= 12; ++k) {
      const double tau = w * (k / 12.0 - 0.5);
      ts.push_back(t0 + tau);
      qs.push_back(ev.state.q + tau * (ev.state.qd + tau / 2 * (ev.state.qdd + tau / 3 * ev.state.qddd)));
    }
    ev.has_piece = true;
    ev.piece.t0_s = t0 - 0.5 * w;
    ev.piece.spline = fit_samples(ts, qs, cfg_.traj.degree, cfg_.traj.degree + 1);
    ev.piece.label = is_catch ? "catch" : "release";
    ev.before = boundary_at(ev.piece.spline, 0);
    ev.after = boundary_at(ev.piece.spline, w);
  } else {
    ev.before = ev.after = ev.state;
  }
  int jv = 0, ja = 0;
  LimitKind ka = LimitKind::Acceleration;
  const double rv = ev.state.qd.cwiseAbs().cwiseQuotient(limits_.qd_max).maxCoeff(&jv);
  const double ra = ev.has_piece ? sampled_ratio(ev.piece.spline, limits_, 0.002, &ka, &ja)
                                 : ev.state.qdd.cwiseAbs().cwiseQuotient(limits_.qdd_max).maxCoeff(&ja);
  ev.ratio = std::max(rv, ra);
  ev.kind = rv >= ra ? LimitKind::Velocity : ka;
  ev.joint = rv >= ra ? jv : ja;
  const char* what = is_catch ? "catch" : "throw";
  if ((arm_.jacobian_v(q0) * ev.state.qd - ball.velocity(t0)).norm() > 1e-3)
    ev.why = "singular configuration";
  else if (ev.ratio > 1)
    ev.why =
        std::string(what) + ": " + limit_name(ev.kind) + " limit of joint " + std::to_string(ev.joint + 1);
  return ev;
}

TrackWindow Planner::window(double t, const BallFlight& ball, int ball_id, bool is_catch) const {
  const double w =
      is_catch ? nominal_.w_catch_s : nominal_.w_release_s;  // release: 0 = the instant the pads let go
  TrackWindow tw;
  tw.t0_s = t - 0.5 * w;
  tw.t1_s = t + 0.5 * w;
  tw.ball = ball;
  tw.ball_id = ball_id;
  tw.is_catch = is_catch;
  tw.box_m = cfg_.catch_box_m;
  tw.clear_s = cfg_.clear_s;
  const auto& g = cfg_.gripper;
  tw.opening_m = 1e-3 * (is_catch ? g.open_width_mm : nominal_.release_width_mm);
  if (!is_catch) {
    // the pads let go at the release gap and the fingers go on opening at the speed they have reached there
    tw.opening_max_m = tw.opening_m;
    tw.opening_m = 1e-3 * (g.ball_diameter_mm + g.release_gap_mm);
    tw.opening_rate_mps = 1e-3 * g.release_rate_mm_s();
  }
  return tw;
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
  const bool several = spec.balls > 1 && !(cfg_.q_throw_several.isZero() && cfg_.q_catch_several.isZero());
  cfg_.q_throw = several ? cfg_.q_throw_several : q_single_[0];
  cfg_.q_catch = several ? cfg_.q_catch_several : q_single_[1];
  n.p_throw = arm_.position(cfg_.q_throw);
  n.p_catch = arm_.position(cfg_.q_catch);
  n.axis_throw = arm_.axis(cfg_.q_throw);
  n.axis_catch = arm_.axis(cfg_.q_catch);
  if (!(spec.apex_m > std::max(0.0, n.p_catch.z() - n.p_throw.z()) + 1e-3))
    return fail("apex must be above the catch point");
  n.aim_point = n.p_catch + Eigen::Vector3d(aim_offset_.x(), aim_offset_.y(), 0);
  n.ballistic = throw_for_apex(n.p_throw, n.aim_point, spec.apex_m);
  n.flight_s = n.ballistic.flight_time_s;
  n.beat_s = (n.flight_s + spec.dwell_s) / spec.balls;
  n.empty_s = round_us(n.beat_s - spec.dwell_s);
  const bool instant = cfg_.contact == ContactModel::Instant;
  n.w_catch_s = instant ? 0.0 : round_us(cfg_.gripper.close_window_s());
  n.w_release_s = instant ? 0.0 : round_us(cfg_.release_free_s);
  // Windows: the catch instant is the middle of the closing window. Both: the fingers open one release window
  // before the pads let go of the ball: at the throw instant, or (release_free_s) at the end of the window
  // centred on it, over which the hand has moved with the ball. Fingers faster than half that window are
  // commanded after the throw instant (a negative lead).
  n.lead_catch_s = 0.5 * n.w_catch_s;
  n.lead_release_s = round_us(cfg_.gripper.release_window_s() - 0.5 * n.w_release_s);
  n.spec.dwell_s = round_us(spec.dwell_s);
  const double D = n.spec.dwell_s, E = n.empty_s, wc = n.w_catch_s, wr = n.w_release_s;
  const auto& g = cfg_.gripper;
  // the widest release opening from which the fingers are back at the catch opening in time (1 mm steps)
  n.release_width_mm = g.release_width_mm;
  while (n.release_width_mm > g.open_width_mm &&
         cfg_.clear_s + g.preshape_s(n.release_width_mm) > E - n.lead_catch_s)
    n.release_width_mm = std::max(g.open_width_mm, n.release_width_mm - 1);
  if (D - 0.5 * (wc + wr) < cfg_.min_free_s)
    return fail("dwell " + std::to_string(D) + " s leaves no time to carry the ball");
  if (E - 0.5 * (wc + wr) < cfg_.min_free_s)
    return fail("empty-hand time " + std::to_string(E) + " s too short (beat " + std::to_string(n.beat_s) +
                " s)");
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
    return fail("balls pass " + std::to_string(n.min_separation_m * 1e3) + " mm apart in the air",
                LimitKind::Tracking);

  const BallFlight catch_ball{n.p_catch, n.ballistic.v_catch, 0.0};
  // the hand releases at the throw velocity less the aim correction (the ball then leaves with the nominal
  // one)
  n.aim = aim_;
  const BallFlight release_ball{n.p_throw, n.ballistic.v_throw, D};
  const BallFlight release_hand{n.p_throw, n.ballistic.v_throw - aim_, D};
  const Event ec = make_event(catch_ball, 0, cfg_.q_catch, cfg_.q_catch, true);
  if (!ec.why.empty()) return fail(ec.why, ec.kind, ec.joint);
  const Event er = make_event(release_hand, D, cfg_.q_throw, cfg_.q_throw, false);
  if (!er.why.empty()) return fail(er.why, er.kind, er.joint);
  const double hc = 0.5 * wc, hr = 0.5 * wr;  // half windows
  auto dwell = solve_segment(D - hc - hr, ec.after, er.before, limits_, cfg_.traj);
  if (!dwell.ok) return fail("dwell: " + dwell.why, dwell.binding, dwell.binding_joint);
  auto ret = solve_segment(E - hc - hr, er.after, ec.before, limits_, cfg_.traj);
  if (!ret.ok) return fail("return: " + ret.why, ret.binding, ret.binding_joint);
  n.binding = dwell.worst_ratio > ret.worst_ratio ? dwell.binding : ret.binding;
  n.binding_joint = dwell.worst_ratio > ret.worst_ratio ? dwell.binding_joint : ret.binding_joint;
  // one beat from the start of the catch window: catch, dwell, release, return
  const PlanPiece pd{hc, dwell.spline, true, "dwell"};
  const PlanPiece pe{D + hr, ret.spline, false, "return"};
  n.cycle.pieces.clear();
  if (ec.has_piece) n.cycle.pieces.push_back(ec.piece);
  n.cycle.pieces.push_back(pd);
  if (er.has_piece) n.cycle.pieces.push_back(er.piece);
  n.cycle.pieces.push_back(pe);
  if (!instant) n.cycle.windows = {window(0, catch_ball, 0, true), window(D, release_ball, 0, false)};
  CheckOptions co;
  co.floor_clearance_m = cfg_.floor_clearance_m < 0 ? -INFINITY : cfg_.floor_clearance_m;
  n.cycle_check = checker_.check(n.cycle, co);
  const double tmargin = 1 - cfg_.torque_scale;
  if (!n.cycle_check.ok() || n.cycle_check.margin_torque < tmargin) {
    if (n.cycle_check.margin_torque < tmargin)
      return fail("torque limit of joint " + std::to_string(n.cycle_check.binding_joint + 1) + " (margin " +
                      std::to_string(n.cycle_check.margin_torque) + ")",
                  LimitKind::Torque, n.cycle_check.binding_joint);
    const LimitKind k = n.cycle_check.max_window_ratio > 1 ? LimitKind::Tracking : n.cycle_check.binding;
    return fail("cycle check: " + n.cycle_check.first_violation, k, n.cycle_check.binding_joint);
  }
  // the tail, local time 0 at the throw: release, return, the nominal catch at E, stop at rest holding the
  // ball
  n.tail = Plan{};
  auto shifted = [](PlanPiece piece, double t0) {
    piece.t0_s = t0;
    return piece;
  };
  if (er.has_piece) n.tail.pieces.push_back(shifted(er.piece, -hr));
  n.tail.pieces.push_back(shifted(pe, hr));
  if (ec.has_piece) n.tail.pieces.push_back(shifted(ec.piece, E - hc));
  n.release_boundary = er.before;
  n.catch_qd = ec.state.qd;
  const auto& last = n.tail.pieces.back();
  auto st =
      stop(E + (ec.has_piece ? hc : 0.0), last.spline.evaluate(ec.has_piece ? wc : E - hc - hr, 2), true);
  if (!st.ok) return fail("cannot stop after the catch: " + st.why, st.binding, st.binding_joint);
  for (const auto& p : st.plan.pieces) n.tail.pieces.push_back(p);
  if (!instant) {
    n.tail.windows = {window(0, BallFlight{n.p_throw, n.ballistic.v_throw, 0}, 0, false),
                      window(E, BallFlight{n.p_catch, n.ballistic.v_catch, E}, 0, true)};
    const auto tail_check = checker_.check(n.tail, co);
    if (!tail_check.ok())
      return fail("tail check: " + tail_check.first_violation,
                  tail_check.max_window_ratio > 1 ? LimitKind::Tracking : tail_check.binding,
                  tail_check.binding_joint);
  }
  n.ok = true;
  n.why.clear();
  return "";
}

std::string Planner::reaim(const Eigen::Vector3d& aim, const Eigen::Vector2d& offset) {
  const Nominal before = nominal_;
  const Eigen::Vector3d aim_before = aim_;
  const Eigen::Vector2d offset_before = aim_offset_;
  aim_ = aim;
  aim_offset_ = offset;
  std::string why = set_pattern(before.spec);
  if (!why.empty()) {
    nominal_ = before;
    aim_ = aim_before;
    aim_offset_ = offset_before;
  }
  return why;
}

std::string Planner::learn_release(const Eigen::Vector3d& offset_m) {
  if (!nominal_.ok) return "no nominal pattern";
  if (!offset_m.allFinite()) return "non-finite catch offset";
  Eigen::Vector3d step = cfg_.aim_gain * offset_m / nominal_.flight_s;
  step.z() = 0;  // a vertical error moves the catch time, not the point: the catch candidates absorb it
  const Eigen::Vector3d next = aim_ + step;
  if (next.norm() > cfg_.aim_max_mps)
    return "aim correction would exceed " + std::to_string(cfg_.aim_max_mps) + " m/s";
  if (step.norm() < 1e-4) return "";  // nothing to learn
  const std::string why = reaim(next, aim_offset_);
  return why.empty() ? "" : "aim correction infeasible: " + why;
}

void Planner::add_release_events(Plan* p, double tr, int ball_id, int next_ball_id) const {
  const Nominal& n = nominal_;
  const auto& g = cfg_.gripper;
  p->events.push_back({round_us(tr - n.lead_release_s), false, n.release_width_mm, g.force_n, ball_id});
  // back to the catch opening once the ball is out of the fingers (or as late as the next catch allows)
  const double t_next_close = tr + n.empty_s - n.lead_catch_s;
  const double t_pre = std::min(tr + cfg_.clear_s, t_next_close - g.preshape_s(n.release_width_mm));
  if (t_pre > tr && n.release_width_mm != g.open_width_mm)
    p->events.push_back({round_us(t_pre), false, g.open_width_mm, g.force_n, next_ball_id});
  p->events.push_back({round_us(t_next_close), true, g.grip_width_mm, g.force_n, next_ball_id});
}

void Planner::append_tail(Plan* p, double tr, int ball_id, int next_ball_id) const {
  for (auto piece : nominal_.tail.pieces) {
    piece.t0_s += tr;
    p->pieces.push_back(piece);
  }
  for (auto w : nominal_.tail.windows) {
    w.t0_s += tr;
    w.t1_s += tr;
    w.ball.t0_s += tr;
    w.ball_id = w.is_catch ? next_ball_id : ball_id;
    p->windows.push_back(w);
  }
}

bool Planner::lacks_nominal(ReplanResult* r, double start_ms) const {
  if (nominal_.ok) return false;
  r->why = "no feasible pattern: " + nominal_.why;
  r->solve_ms = now_ms() - start_ms;
  return true;
}

ReplanResult Planner::throw_from(double t0, const JointSample& s, int ball_id, int next_ball_id) {
  ReplanResult r;
  const double start = now_ms();
  const Nominal& n = nominal_;
  if (lacks_nominal(&r, start)) return r;
  const Boundary b0{s.q, s.qd, s.qdd, true, true, true};
  for (double T : {0.6, 0.8, 1.0, 1.5, 2.5}) {
    const double tr = round_us(t0 + T), hr = 0.5 * n.w_release_s;
    auto seg = solve_segment(tr - hr - t0, b0, n.release_boundary, limits_, cfg_.traj);
    r.binding = seg.binding;
    r.binding_joint = seg.binding_joint;
    if (!seg.ok) {
      r.why = "to the throw: " + seg.why;
      continue;
    }
    Plan p;
    p.pieces = {{t0, seg.spline, true, "to-throw"}};
    int j = -1;
    r.torque_margin = checker_.torque_margin(p, t0, tr - hr, cfg_.torque_check_dt_s, &j);
    if (r.torque_margin < 1 - cfg_.torque_scale) {
      r.why = "torque limit of joint " + std::to_string(j + 1);
      r.binding = LimitKind::Torque;
      r.binding_joint = j;
      continue;
    }
    append_tail(&p, tr, ball_id, next_ball_id);
    // the fingers close on the ball in the hand first (it may lie loose on the palm)
    p.events.push_back({round_us(t0), true, cfg_.gripper.grip_width_mm, cfg_.gripper.force_n, ball_id});
    add_release_events(&p, tr, ball_id, next_ball_id);
    r.ok = true;
    r.why.clear();
    r.binding = LimitKind::None;
    r.worst_ratio = seg.worst_ratio;
    r.t_catch_s = tr;  // no catch: the throw instant
    r.plan = std::move(p);
    break;
  }
  r.solve_ms = now_ms() - start;
  return r;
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

double Planner::thrown_clearance_ratio(const Plan& plan, const BallFlight& released, int id, double t) {
  return checker_.window_ratio(plan, window(t, released, id, false), 1e-3, 1e-3);
}

double Planner::replan_coverage(const std::vector<Eigen::Vector2d>& offsets, double splice_after_s) {
  const Nominal& n = nominal_;
  if (!n.ok || offsets.empty()) return 0;
  // the nominal tail has the throw at t = 0 and the next catch at empty_s; that ball left flight_s before
  const double ts = round_us(0.5 * n.w_release_s + splice_after_s), t_known = ts - 0.01;
  int solved = 0;
  for (const auto& d : offsets) {
    const Eigen::Vector3d dv(d.x() / n.flight_s, d.y() / n.flight_s, 0);
    const BallFlight ball{n.p_throw, n.ballistic.v_throw + dv, n.empty_s - n.flight_s};
    ReplanRequest rq;
    rq.t_splice_s = ts;
    rq.state = n.tail.sample(ts, 2);
    rq.ball = BallFlight{ball.position(t_known), ball.velocity(t_known), t_known};
    rq.t_catch_nominal_s = n.empty_s;
    rq.t_release_s = round_us(n.empty_s + n.spec.dwell_s);
    if (cfg_.contact == ContactModel::Windows) {  // the ball just thrown, on its nominal flight
      rq.has_released = true;
      rq.released = BallFlight{n.p_throw, n.ballistic.v_throw, 0.0};
      rq.t_released_s = 0;
    }
    solved += replan(rq).ok ? 1 : 0;
  }
  return static_cast<double>(solved) / offsets.size();
}

ReplanResult Planner::replan(const ReplanRequest& q) {
  ReplanResult r;
  const double start = now_ms();
  const Nominal& n = nominal_;
  if (lacks_nominal(&r, start)) return r;
  if (!q.state.q.allFinite() || !q.state.qd.allFinite() || !q.state.qdd.allFinite() ||
      !q.ball.p0.allFinite() || !q.ball.v0.allFinite()) {
    r.why = "non-finite re-planning input";
    r.solve_ms = now_ms() - start;
    return r;
  }
  const double ts = q.t_splice_s, tr = q.t_release_s;
  const Boundary b_splice{q.state.q, q.state.qd, q.state.qdd, true, true, true};
  const Boundary b_release = n.release_boundary;
  const bool windows = cfg_.contact == ContactModel::Windows;
  const double hc = 0.5 * n.w_catch_s, hr = 0.5 * n.w_release_s;
  struct Candidate {
    double t_c, ratio, window_ratio = 0;
    PlanPiece to, c, dwell;
    JointVector q_c;
    bool nlopt = false, has_c = false;
  };
  std::vector<Candidate> good;
  const int nc = std::max(1, cfg_.catch_candidates);
  const int per_side = nc / 2;  // candidates on the wider side of the nominal: ceil((nc - 1) / 2)
  for (int i = 0; i < nc; ++i) {
    // nominal first, then alternating around it
    const int k = (i + 1) / 2 * ((i % 2) ? 1 : -1);
    const double step = nc > 1 ? cfg_.catch_window_s / per_side : 0;
    const double tc = round_us(q.t_catch_nominal_s + k * step);
    ++r.candidates;
    if (tc - hc - ts < cfg_.min_free_s || tr - tc - hc - hr < cfg_.min_free_s) {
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
    const Event ev = make_event(q.ball, tc, ik.q, cfg_.q_catch, true, &n.catch_qd);
    if (!ev.why.empty()) {
      r.why = ev.why;
      r.binding = ev.kind;
      r.binding_joint = ev.joint;
      continue;
    }
    c.has_c = ev.has_piece;
    c.c = ev.piece;
    auto s1 = solve_segment(tc - hc - ts, b_splice, ev.before, limits_, cfg_.traj);
    if (!s1.ok) {
      r.why = "to catch: " + s1.why;
      r.binding = s1.binding;
      r.binding_joint = s1.binding_joint;

      continue;
    }
    auto s2 = solve_segment(tr - hr - tc - hc, ev.after, b_release, limits_, cfg_.traj);
    if (!s2.ok) {
      r.why = "dwell: " + s2.why;
      r.binding = s2.binding;
      r.binding_joint = s2.binding_joint;

      continue;
    }
    c.to = {ts, s1.spline, false, "to-catch"};
    c.dwell = {tc + hc, s2.spline, true, "dwell"};
    if (windows) {
      // the ball between the pads while the fingers close, clear of them before
      Plan p;
      p.pieces = {c.to, c.c, c.dwell};
      c.window_ratio = checker_.window_ratio(p, window(tc, q.ball, q.ball_id, true), 1e-3, 1e-3);
      if (c.window_ratio > 1) {
        r.why = "the ball leaves the pads' box while the fingers close (ratio " +
                std::to_string(c.window_ratio) + ")";
        r.binding = LimitKind::Tracking;
        continue;
      }
      // and the ball just thrown clear of the gripper (only the part of its window after the splice counts)
      if (q.has_released) {
        const double rr =
            checker_.window_ratio(p, window(q.t_released_s, q.released, q.released_id, false), 1e-3, 1e-3);
        if (rr > std::max(1.0, q.released_ratio_in_force) + 1e-9) {
          r.why = "the hand would hit the ball just thrown (ratio " + std::to_string(rr) +
                  ", the plan in force " + std::to_string(q.released_ratio_in_force) + ")";
          r.binding = LimitKind::Tracking;
          continue;
        }
        c.window_ratio = std::max(c.window_ratio, rr);
      }
    }
    c.ratio = std::max({ev.ratio, s1.worst_ratio, s2.worst_ratio, c.window_ratio});
    c.nlopt = s1.used_nlopt || s2.used_nlopt;
    good.push_back(std::move(c));
    if (good.back().ratio <= cfg_.accept_ratio) break;  // margin enough: no need to try other catch times
  }
  std::sort(good.begin(), good.end(),
            [](const Candidate& a, const Candidate& b) { return a.ratio < b.ratio; });
  for (auto& c : good) {
    Plan p;
    p.pieces = {c.to};
    if (c.has_c) p.pieces.push_back(c.c);
    p.pieces.push_back(c.dwell);
    const double floor = cfg_.floor_clearance_m < 0
                             ? INFINITY
                             : checker_.min_floor_clearance(p, ts, tr - hr, cfg_.torque_check_dt_s * 2);
    if (floor < cfg_.floor_clearance_m) {
      r.why = "the arm would come " + std::to_string(floor) + " m near the floor";
      r.binding = LimitKind::Floor;
      continue;
    }
    int j = -1;
    const double tm = checker_.torque_margin(p, ts, tr - hr, cfg_.torque_check_dt_s, &j);
    if (tm < 1 - cfg_.torque_scale) {
      r.why = "torque limit of joint " + std::to_string(j + 1);
      r.binding = LimitKind::Torque;
      r.binding_joint = j;
      continue;
    }
    if (windows) p.windows.push_back(window(c.t_c, q.ball, q.ball_id, true));
    append_tail(&p, tr, q.ball_id, q.next_ball_id);
    // the fingers back at the catch opening before they close (the plan in force opened them to let the last
    // ball go, and its own pre-shape event after the splice is replaced by this plan)
    const auto& g = cfg_.gripper;
    const double t_close = c.t_c - n.lead_catch_s;
    p.events.push_back({round_us(std::max(ts, t_close - g.preshape_s(n.release_width_mm) - 0.02)), false,
                        g.open_width_mm, g.force_n, q.ball_id});
    p.events.push_back({round_us(t_close), true, g.grip_width_mm, g.force_n, q.ball_id});
    add_release_events(&p, tr, q.ball_id, q.next_ball_id);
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

std::string Planner::centre_aim(double max_m, double splice_after_s) {
  if (!nominal_.ok) return "no nominal pattern";
  if (max_m <= 0) return "";
  const double step = 0.0025;
  const int steps = static_cast<int>(std::ceil(2 * max_m / step));
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    double reach[2] = {0, 0};  // farthest absorbed offset toward - and +
    for (int side = 0; side < 2; ++side)
      for (int k = 1; k <= steps; ++k) {
        Eigen::Vector2d d = Eigen::Vector2d::Zero();
        d(axis) = (side ? 1 : -1) * k * step;
        if (replan_coverage({d}, splice_after_s) < 1) break;
        reach[side] = d(axis);
      }
    shift(axis) = std::clamp(0.5 * (reach[0] + reach[1]), -max_m, max_m);
  }
  if (shift.norm() < 1e-4) return "";
  const std::string why = reaim(aim_, aim_offset_ + shift);
  return why.empty() ? "" : "aim point infeasible: " + why;
}

DwellChoice choose_dwell(Planner& pl, const PatternSpec& spec, double splice_after_s, double d0, double d1,
                         double step) {
  DwellChoice best;
  std::vector<Eigen::Vector2d> offsets;
  for (double r : {0.01, 0.02})
    for (int k = 0; k < 8; ++k) offsets.emplace_back(r * std::cos(k * M_PI / 4), r * std::sin(k * M_PI / 4));
  best.why = pl.set_pattern(spec);
  for (int i = 0; d0 + i * step <= d1 + 1e-9; ++i) {
    PatternSpec sp = spec;
    sp.dwell_s = d0 + i * step;
    if (!pl.set_pattern(sp).empty()) continue;
    ++best.feasible;
    const double c = pl.replan_coverage(offsets, splice_after_s);
    if (!best.ok || c > best.coverage) {
      best.ok = true;
      best.spec = sp;
      best.coverage = c;
    }
  }
  pl.set_pattern(best.ok ? best.spec : spec);
  if (best.ok) best.why.clear();
  return best;
}

}  // namespace juggler::planner

#include "daemon/planner/juggle_supervisor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "daemon/planner/pattern.hpp"

namespace juggler::planner {

namespace {
constexpr double kInHandM = 0.04;     //!< [m] a ball this near the grasp point is in the hand
constexpr double kHeldRecentS = 0.2;  //!< [s] a held ball reported this recently is still there
constexpr double kHeldBeforeThrowS =
    0.5;  //!< [s] waiting at rest with a ball in the hand this long: throw it
constexpr double kRelatchedRad =
    1e-3;  //!< [rad] a controller holding this far from our plan's end holds its own pose
constexpr double kAimLearnLeadS = 0.12;  //!< [s] before the catch: measured to 2-3 mm, fingers not yet near
constexpr double kAimLearnMaxM = 0.012;  //!< [m] farther off the nominal catch: a failed release
constexpr double kDropBelowM = 0.15;  //!< [m] a ball falling this far below the catch height was missed ...
constexpr double kDropBandFloorM =
    0.1;  //!< [m] ... seen above this height (world z; the base at 0, the floor
          //!< below it): lower, a ball has been counted or lies on the floor

BallBookConfig book_config(const ProcessConfig& pc) {
  BallBookConfig b;
  b.perception = pc.ball_source == "perception";
  b.max_future_s = pc.max_future_s;
  b.max_age_s = pc.max_age_s;
  b.max_ball_speed_mps = pc.max_ball_speed_mps;
  b.workspace_radius_m = pc.workspace_radius_m;
  b.settle_sigma_m = pc.settle_sigma_m;
  b.release_prior_sigma = pc.release_prior_sigma;
  b.launch_prior_sigma = pc.launch_prior_sigma;
  return b;
}
}  // namespace

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::WaitStatus:
      return "waiting for IIWA_STATUS";
    case Phase::MovingToCatch:
      return "moving to the catch configuration";
    case Phase::Waiting:
      return "waiting for a ball";
    case Phase::Juggling:
      return "juggling";
    case Phase::Stopped:
      return "stopped (holding)";
  }
  return "?";
}

JuggleSupervisor::JuggleSupervisor(const RobotDescription& robot, const PlannerConfig& cfg,
                                   const ProcessConfig& pc)
    : pl_(robot, cfg), cfg_(cfg), pc_(pc), book_(book_config(pc)) {
  const auto d = design_pattern(pl_, cfg, pc_.release_settle_s + pc_.splice_lead_s);
  pattern_ = d.spec;
  if (!d.why.empty()) last_message_ = "pattern infeasible: " + d.why;
  pattern_name_ = std::to_string(cfg.pattern.balls) + " ball(s), " +
                  std::to_string(cfg.pattern.apex_m).substr(0, 4) + " m";
}

SupervisorOutputs JuggleSupervisor::step(const SupervisorInput& in) {
  SupervisorOutputs out;
  out_ = &out;
  std::visit([this](const auto& m) { on(m); }, in);
  out_ = nullptr;
  return out;
}

SupervisorStatus JuggleSupervisor::status() const {
  SupervisorStatus s;
  s.pattern = pattern_name_ + " (" + phase_name(phase_) + ")";
  s.balls = pattern_.balls;
  s.plans = plans_;
  s.failures = failures_;
  s.drops_seen = drops_seen_;
  s.ball_states_rejected = book_.rejected();
  s.solve_ms.assign(solve_ms_.begin(), solve_ms_.end());
  s.next_catch_s = next_catch_s_;
  s.next_catch_ball = expected_ball_;
  s.next_catch_p = next_catch_p_;
  // the ball in the hand is thrown at release_s_ with the nominal throw velocity
  s.to_release = release_s_ > now();
  s.next_release_s = release_s_;
  s.next_release_ball = released_ball_;
  s.next_release_v = pl_.nominal().ballistic.v_throw;
  s.margins = margins_;
  s.last_message = last_message_;
  return s;
}

double JuggleSupervisor::splice_time() const {
  return (utime_ + std::llround(pc_.splice_lead_s * 1e6)) * 1e-6;
}

void JuggleSupervisor::on(const ArmClock& in) {
  if (utime_ == 0) spdlog::info("first IIWA_STATUS at utime {}", in.utime);
  utime_ = in.utime;
  step_phase();
}

void JuggleSupervisor::on(const BallsSeen& in) {
  const auto hand = [this](double t_s, Eigen::Vector3d* grasp, Eigen::Vector3d* axis) {
    const JointVector q = current_.sample(t_s, 0).q;
    *grasp = pl_.arm().position(q);
    *axis = pl_.arm().rotation(q).col(0);
  };
  const auto why = book_.take(in.balls, now(), utime_ > 0, hand);
  if (!why.empty()) last_message_ = why;
  if (!pl_.nominal().ok) return;
  for (const int id : book_.take_fallen(pl_.nominal().p_catch.z() - kDropBelowM, kDropBandFloorM))
    dropped(id, "fell past the hand");
}

// The controller's state: the first plan must start where the controller holds the arm (its desired position,
// not the measured one), only once it is active; a rejected plan is reported and, while moving to the catch
// configuration, retried from the controller's new hold pose.
void JuggleSupervisor::on(const ControllerReport& m) {
  ctrl_active_ = m.active;
  ctrl_holding_ = m.holding;
  robot_commanding_ = m.robot_commanding;
  ctrl_q_ = m.q;
  have_ctrl_ = m.q_finite;
  // only a rejection of one of our own plans concerns us (typed: its id; a stranger's PLAN is not ours)
  if (ctrl_rejected_ >= 0 && m.plans_rejected > ctrl_rejected_ && sent_.count(m.rejected_plan_id)) {
    last_message_ = "controller rejected a plan: " + m.last_rejection;
    spdlog::warn("{}", last_message_);
    if (phase_ == Phase::MovingToCatch) phase_ = Phase::WaitStatus;
    // the controller holds a pose of its own, not our plan's end (it stopped on its own: a speed or range
    // fault, a stale plan), and no plan of ours starts there
    else if (ctrl_holding_ && phase_ != Phase::WaitStatus && !current_.pieces.empty() &&
             (ctrl_q_ - current_.sample(current_.t_end(), 0).q).norm() > kRelatchedRad)
      begin_again("the controller holds a pose of its own");
    on_rejected(m.rejected_plan_id);
  }
  ctrl_rejected_ = m.plans_rejected;
  // the controller latched the measured pose again (the robot braked or faulted, a status gap, a restart):
  // the plan we sent is gone, the arm stands where it stopped; begin again from there once it takes commands
  if (ctrl_activations_ >= 0 && m.activations != ctrl_activations_ && phase_ != Phase::WaitStatus)
    begin_again("the controller re-latched the arm (" + m.last_message_rejection + ")");
  ctrl_activations_ = m.activations;
}

// The controller still runs the newest plan it accepted: splice from that one again (the rejected plan and
// every later one spliced from it are forgotten) and, while juggling, re-plan the catch at once. A plan
// mostly fails its splice check when it arrives after its start (a starved planner on a loaded machine).
void JuggleSupervisor::on_rejected(int64_t id) {
  if (!sent_.count(id)) return;  // not one of ours, or not decodable (-1)
  sent_.erase(sent_.find(id), sent_.end());
  if (sent_.empty()) return;
  current_ = sent_.rbegin()->second;
  spdlog::warn("splicing from plan {} again", sent_.rbegin()->first);
  if (phase_ == Phase::Juggling) resplice_ = true;
}

void JuggleSupervisor::dropped(int id, const std::string& detail) {
  spdlog::warn("ball {} dropped: {}", id, detail);
  // perception numbers its tracks itself (a new id when a track is lost and found again), so with perception
  // any drop while juggling is taken as the expected ball's
  const bool ours = id == expected_ball_ || pc_.ball_source == "perception";
  in_play_ = std::max(0, in_play_ - 1);
  launch_at_s_ = -1;
  if (phase_ == Phase::Juggling && ours) {
    ++drops_seen_;
    stop_here("ball dropped");
  }
  // a dropped ball is launched again once the arm has stopped (the launcher's runs go on)
  if (pc_.launch_first_ball && (phase_ == Phase::Stopped || phase_ == Phase::Waiting)) {
    relaunch_at_s_ = now() + pc_.relaunch_delay_s;
    phase_ = Phase::Stopped;  // (waiting: the first catch failed; Stopped relaunches)
  }
}

void JuggleSupervisor::publish(const Plan& p, const std::string& what) {
  out_->plans.push_back({++plans_, p, what});
  current_ = p;
  sent_[plans_] = p;
  while (sent_.size() > 8) sent_.erase(sent_.begin());
  spdlog::info("PLAN {}: {} ({} segments, {:.3f}..{:.3f} s)", plans_, what, p.pieces.size(), p.t_begin(),
               p.t_end());
}

void JuggleSupervisor::stop_here(const std::string& why) {
  const auto st = pl_.stop(splice_time(), current_.sample(splice_time(), 2), holding_at(splice_time()));
  if (st.ok) publish(st.plan, "stop: " + why);
  last_message_ = "stopped: " + why;
  phase_ = Phase::Stopped;
}

void JuggleSupervisor::plan_catch(int id, double t_catch, const char* what) {
  const auto& n = pl_.nominal();
  ReplanRequest rq;
  rq.t_splice_s = splice_time();
  rq.state = current_.sample(rq.t_splice_s, 2);
  rq.ball = book_.flight(id);
  rq.ball_id = id;
  rq.t_catch_nominal_s = t_catch;
  rq.t_release_s = std::round((t_catch + n.spec.dwell_s) * 1e6) * 1e-6;
  rq.next_ball_id = pattern_.balls == 1 ? id : -1;
  // the ball thrown last, measured since its release, may still be near the fingers
  if (released_ball_ >= 0 && book_.has(released_ball_) && book_.flight(released_ball_).t0_s >= release_s_ &&
      now() < release_s_ + n.w_release_s + pl_.config().clear_s) {
    rq.has_released = true;
    rq.released = book_.flight(released_ball_);
    rq.released_id = released_ball_;
    rq.t_released_s = release_s_;
    rq.released_ratio_in_force =
        pl_.thrown_clearance_ratio(current_, rq.released, rq.released_id, rq.t_released_s);
  }
  const auto r = pl_.replan(rq);
  // how far the measured flight takes the ball from the nominal catch (the release error, seen at the catch)
  const Eigen::Vector3d off = rq.ball.position(t_catch) - n.aim_point;
  const double d2 = book_.fused_d2(id);
  const std::string with = d2 >= 0    ? fmt::format(", with the thrown flight (d2 {:.1f})", d2)
                           : d2 == -2 ? ", the thrown flight too far"
                                      : "";
  spdlog::info(
      "ball {}: catch {:.1f} {:.1f} {:.1f} mm from the aim point (sigma {:.1f} mm{}, {:.3f} s ahead); solve "
      "{:.2f} ms{}",
      id, 1e3 * off.x(), 1e3 * off.y(), 1e3 * off.z(), 1e3 * book_.catch_sigma(id, t_catch), with,
      t_catch - now(), r.solve_ms, r.ok ? "" : " FAILED");
  solve_ms_.push_back(r.solve_ms);
  if (solve_ms_.size() > 1000) solve_ms_.pop_front();
  if (!r.ok) {
    ++failures_;
    last_message_ = std::string(what) + " failed: " + r.why + " (keeping the plan in force: it ends at rest)";
    spdlog::warn("{}", last_message_);
    attempted_ball_ = id;
    attempted_s_ = now();
    return;
  }
  const auto rep = pl_.checker().check(r.plan, CheckOptions{0.004});
  margins_ = {rep.margin_velocity, rep.margin_acceleration, rep.margin_torque};
  publish(r.plan, std::string(what) + " ball " + std::to_string(id));
  expected_ball_ = id;
  next_catch_s_ = r.t_catch_s;
  next_catch_p_ = r.p_catch;
  release_s_ = rq.t_release_s;
  released_ball_ = id;
  thrown_.insert(id);
  release_end_s_ = rq.t_release_s + 0.5 * n.w_release_s + pc_.release_settle_s;
  const double tc = rq.t_release_s + n.flight_s;
  book_.add_throw_prior(id, rq.t_release_s, BallFlight{n.aim_point, n.ballistic.v_catch, tc}, tc);
  attempted_ball_ = -1;
  phase_ = Phase::Juggling;
  schedule_launch(r.t_catch_s);
}

// Several balls: the pattern is started one ball at a time. The next ball is fed onto the pattern's own
// flight at its apex (a feeder at the apex height), so that it comes down to the catch point one beat after
// the catch just planned, with the nominal catch velocity: it is then the next ball to catch after that
// ball's throw, as in the running pattern, and its flight keeps the pattern's separation from the others.
void JuggleSupervisor::schedule_launch(double t_catch_s) {
  if (!pc_.launch_first_ball || in_play_ >= pattern_.balls || launch_at_s_ > 0) return;
  const auto& n = pl_.nominal();
  const double t = t_catch_s + n.beat_s - (n.flight_s - n.ballistic.v_throw.z() / kGravity);
  if (t > now() + pc_.splice_lead_s) {
    launch_at_s_ = t;
    spdlog::info("ball {} of {} to be launched at {:.3f} s (caught one beat after the catch at {:.3f} s)",
                 in_play_ + 1, pattern_.balls, t, t_catch_s);
  }
}

void JuggleSupervisor::step_phase() {
  const auto& n = pl_.nominal();
  if (launch_at_s_ > 0 && now() >= launch_at_s_) {
    launch_at_s_ = -1;
    if (phase_ == Phase::Juggling) feed_onto_pattern();
  }
  switch (phase_) {
    case Phase::WaitStatus: {
      // the controller must hold the arm first, on a robot that follows its commands (a plan started on a
      // braked arm would run ahead of it)
      if (!robot_commanding_ || !have_ctrl_ || !ctrl_active_ || !ctrl_holding_) break;
      const auto r = pl_.move_to(splice_time(), ctrl_q_, pl_.config().q_catch, false);
      if (!r.ok) {
        last_message_ = "cannot move to the catch configuration: " + r.why;
        spdlog::error("{}", last_message_);
        phase_ = Phase::Stopped;
        return;
      }
      Plan p = r.plan;
      p.events.push_back({splice_time(), false, cfg_.gripper.open_width_mm, cfg_.gripper.force_n, -1});
      publish(p, "move to the catch configuration");
      phase_ = Phase::MovingToCatch;
      break;
    }
    case Phase::MovingToCatch:
      if (now() > current_.t_end()) {
        phase_ = Phase::Waiting;
        spdlog::info("at the catch configuration; waiting for a ball");
        if (pc_.launch_first_ball && n.ok) launch();
      }
      break;
    case Phase::Waiting:
      step_waiting();
      break;
    case Phase::Juggling:
      step_juggling();
      break;
    case Phase::Stopped:
      if (now() > current_.t_end() && now() > rethrow_after_s_) {  // holding a ball at rest: juggle it again
        const int held = ball_in_hand();
        if (held >= 0) {
          rethrow(held);
          break;
        }
      }
      if (relaunch_at_s_ > 0 && now() > relaunch_at_s_ && now() > current_.t_end()) {
        spdlog::info("relaunching after a drop ({} so far)", ++relaunches_);
        start_over();
      }
      break;
  }
}

void JuggleSupervisor::step_waiting() {
  // a failed first plan is tried again with newer states (the first ones of a launched ball are ~0.1 m off)
  if (!pl_.nominal().ok) return;
  int id = -1;
  double tc = 0;
  if (!book_.next_ball(pl_.nominal().p_catch.z(), now(), &id, &tc)) {
    // nothing coming, and a ball lies in the hand (kept through a start-over: the launcher then has no free
    // ball to launch): throw that one
    const int held = now() > current_.t_end() + kHeldBeforeThrowS ? ball_in_hand() : -1;
    if (held >= 0) {
      in_play_ = std::max(in_play_, 1);
      rethrow(held);
    }
    return;
  }
  const bool retry = id != attempted_ball_ || now() > attempted_s_ + pc_.refine_period_s;
  if (retry && book_.settled(id, tc, now(), pc_.settle_first_lead_s) && tc > now() + pc_.refine_min_lead_s)
    plan_catch(id, tc, "first catch of");
}

void JuggleSupervisor::step_juggling() {
  const auto& n = pl_.nominal();
  // the plan in force has ended at rest (every plan does: after a failed re-plan it still caught the ball
  // nominally; a release may have failed): a ball at the grasp point is thrown again from here
  if (now() > current_.t_end()) {
    const int held = ball_in_hand();
    if (held >= 0) {
      rethrow(held);
      return;
    }
  }
  if (resplice_ && book_.has(expected_ball_)) {
    resplice_ = false;
    const auto& f = book_.flight(expected_ball_);
    const double dt = time_to_descend_to(f, n.p_catch.z());
    if (dt >= 0 && f.t0_s + dt > now() + 0.02) {
      plan_catch(expected_ball_, f.t0_s + dt, "re-plan after a rejected plan for");
      return;
    }
  }
  // perception: the release error is learnt from the measured flight (not the estimate combined with the
  // thrown one) once it is good, just before the catch
  if (aim_pending_ >= 0 && aim_pending_ == expected_ball_ && now() > next_catch_s_ - kAimLearnLeadS &&
      book_.measured(aim_pending_)) {
    const auto& f = *book_.measured(aim_pending_);
    const double dt = time_to_descend_to(f, n.p_catch.z());
    // a release that went wrong (the ball touched a finger, a bad track) is no systematic error to learn;
    // less where the ball sat in the hand (not the release's error: SeatTracker)
    const BallPrior* pr = book_.prior_for(aim_pending_, f.t0_s);
    const Eigen::Vector3d seat =
        pr ? Eigen::Vector3d(pr->seat.x(), pr->seat.y(), 0) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d off =
        dt >= 0 ? Eigen::Vector3d(f.position(f.t0_s + dt) - n.aim_point - seat) : Eigen::Vector3d::Zero();
    if (dt >= 0 && off.norm() <= kAimLearnMaxM)
      learn_aim(off);
    else if (dt >= 0)
      spdlog::warn("ball {}: measured flight {:.0f} mm off the nominal catch: not learnt as a release error",
                   aim_pending_, 1e3 * off.norm());
    aim_pending_ = -1;
  }
  // before the catch: refine the plan when newer ball states move the predicted catch point (perception
  // estimates improve during the flight; ground truth never moves it)
  if (next_catch_s_ > now() + pc_.refine_min_lead_s && book_.has(expected_ball_) &&
      now() > last_refine_s_ + pc_.refine_period_s) {
    const auto& f = book_.flight(expected_ball_);
    const double dt = time_to_descend_to(f, n.p_catch.z());
    // where the newest state puts the ball at the planned catch instant (the catch time itself may have been
    // moved off the descent time for margin: compare at that instant, not at the descent)
    if (dt >= 0 && (f.position(next_catch_s_) - next_catch_p_).norm() > pc_.refine_tolerance_m) {
      last_refine_s_ = now();
      plan_catch(expected_ball_, f.t0_s + dt, "refined catch of");
      return;
    }
  }
  // after the release (fingers open + settle) re-plan from the measured state of the next ball
  if (now() < release_end_s_ || replanned_for_ == release_s_) return;
  int id = -1;
  double tc = 0;
  if (book_.next_ball(n.p_catch.z(), now(), &id, &tc)) {
    // perception: the thrown ball's newest state may still be from before the throw (the grip is seen to open
    // before the pads let go, and the ball is hidden as they do): wait for one from its flight, and for the
    // track to settle
    if (id == released_ball_ && book_.flight(id).t0_s < release_s_) return;
    if (!book_.settled(id, tc, now(), pc_.settle_lead_s)) return;
    replanned_for_ = release_s_;
    // the ball was thrown by this hand (the one just thrown, or with several balls one thrown a beat or more
    // ago; not a launched or fed one): its offset at the catch is the release's error
    const bool ours = id == released_ball_ || thrown_.count(id);
    plan_catch(id, tc, "re-plan after release for");
    const Eigen::Vector3d off = book_.flight(id).position(tc) - n.aim_point;
    if (ours && !book_.prior_for(id, book_.flight(id).t0_s) && off.norm() <= kAimLearnMaxM)
      learn_aim(off);
    else if (ours)
      aim_pending_ = id;  // from the measured flight, just before its catch
  } else if (now() > current_.t_end()) {
    phase_ = Phase::Stopped;
    last_message_ = "no ball to catch: holding";
  }
}

// The arm follows no plan of ours any more: begin again from where the controller holds it (back to the catch
// configuration; a falling ball is dropped and relaunched). One path for a re-latch and for a controller that
// stopped on its own.
void JuggleSupervisor::begin_again(const std::string& why) {
  last_message_ = why + ": starting over";
  spdlog::warn("{}", last_message_);
  start_over();
}

// Forgets the balls and goes back to the catch configuration (then launches, with --launch).
void JuggleSupervisor::start_over() {
  book_.forget_balls();
  book_.forget_priors();
  attempted_ball_ = expected_ball_ = aim_pending_ = -1;
  relaunch_at_s_ = launch_at_s_ = -1;
  in_play_ = 0;
  thrown_.clear();
  phase_ = Phase::WaitStatus;
}

// The ball at the grasp point, or -1.
int JuggleSupervisor::ball_in_hand() {
  const Eigen::Vector3d grasp = pl_.arm().position(current_.sample(now(), 0).q);
  return book_.ball_in_hand(grasp, now(), kInHandM, kHeldRecentS);
}

void JuggleSupervisor::rethrow(int id) {
  const auto r =
      pl_.throw_from(splice_time(), current_.sample(splice_time(), 2), id, pattern_.balls == 1 ? id : -1);
  if (!r.ok) {
    ++failures_;
    last_message_ = "ball " + std::to_string(id) + " still in the hand; cannot throw it: " + r.why;
    spdlog::warn("{}", last_message_);
    phase_ = Phase::Stopped;
    rethrow_after_s_ = now() + 1.0;
    return;
  }
  last_message_ = "ball " + std::to_string(id) + " in the hand at rest: throwing it again";
  spdlog::warn("{}", last_message_);
  publish(r.plan, "throw from the hand, ball " + std::to_string(id));
  release_s_ = r.t_catch_s;
  released_ball_ = id;
  release_end_s_ = release_s_ + pc_.release_settle_s;
  next_catch_s_ = 0;  // no catch before that throw (nothing to refine)
  expected_ball_ = id;
  phase_ = Phase::Juggling;
}

// The release's systematic error, seen at the catch height, corrects the aim of the next throws
// (Planner::learn_release); applied from the throw after the one just planned.
void JuggleSupervisor::learn_aim(const Eigen::Vector3d& offset_m) {
  if (cfg_.aim_gain <= 0) return;
  const Eigen::Vector3d before = pl_.nominal().aim;
  const std::string why = pl_.learn_release(offset_m);
  const Eigen::Vector3d a = pl_.nominal().aim;
  if (!why.empty())
    spdlog::warn("aim correction kept at {:.1f} {:.1f} {:.1f} mm/s: {}", 1e3 * a.x(), 1e3 * a.y(),
                 1e3 * a.z(), why);
  else if ((a - before).norm() > 0)
    spdlog::info("aim correction {:.1f} {:.1f} {:.1f} mm/s", 1e3 * a.x(), 1e3 * a.y(), 1e3 * a.z());
}

// A launched ball: from beside and below the catch point (process.launch_offset_m), falling onto the hand
// from launch_apex_m above it (0: the pattern's apex).
double JuggleSupervisor::launch_apex() const {
  return pc_.launch_apex_m > 0 ? pc_.launch_apex_m : pattern_.apex_m;
}
ThrowSolution JuggleSupervisor::launch_flight() const {
  const auto& n = pl_.nominal();
  return throw_for_apex(n.p_catch + pc_.launch_offset_m, n.p_catch, launch_apex() - pc_.launch_offset_m.z());
}

// The next ball of a several-ball pattern: at the apex of the nominal flight, moving as a thrown ball does
// there.
void JuggleSupervisor::feed_onto_pattern() {
  const auto& n = pl_.nominal();
  const double t_apex = n.ballistic.v_throw.z() / kGravity;
  const BallFlight f{n.p_throw, n.ballistic.v_throw, 0.0};
  out_->feeds.push_back({f.position(t_apex), f.velocity(t_apex),
                         "ball " + std::to_string(in_play_ + 1) + " of " + std::to_string(pattern_.balls) +
                             " onto the pattern at its apex"});
  ++in_play_;
  book_.add_launch_prior(BallFlight{f.position(t_apex), f.velocity(t_apex), now()},
                         now() + n.flight_s - t_apex + 0.05);
  spdlog::info("fed ball {} of {} onto the pattern's flight at its apex", in_play_, pattern_.balls);
}

void JuggleSupervisor::launch() {
  const Eigen::Vector3d from = pl_.nominal().p_catch + pc_.launch_offset_m;
  const auto th = launch_flight();
  ++in_play_;
  out_->feeds.push_back({from, th.v_throw, "a ball to the catch point"});
  // the flight asked for, as a launcher repeats it (process.launch_prior_sigma): any new track may be it
  book_.add_launch_prior(BallFlight{from, th.v_throw, now()}, now() + th.flight_time_s + 0.05);
  spdlog::info("asked for a ball to the catch point (apex {:.2f} m)", launch_apex());
}

}  // namespace juggler::planner

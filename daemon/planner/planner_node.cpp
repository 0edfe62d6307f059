// juggler-planner's node (main.cpp only reads the options): plans the arm's juggling motion on the LCM bus.
// Subscribes IIWA_STATUS, SCHUNK_WSG_STATUS, BALL_TRUTH or BALL_STATE (configs/planner.yaml: process.ball_source), SIM_EVENT;
// publishes PLAN (spline segments in the robot clock + gripper events) and PLANNER_STATUS.
// Start: move from the measured pose to the catch configuration, open the gripper and wait; a ball seen
// falling toward the hand is caught, and after every release the planner re-plans from the measured
// ball. Every plan ends at rest (catch the next ball nominally, then stop and hold), so a failed re-plan
// leaves a safe plan in force; the failure and its reason go out on PLANNER_STATUS.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/lockstep_ack_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <set>

#include "ball_gate.hpp"
#include "checked_subscriptions.hpp"

#include "planner_config.hpp"
#include "planner_node.hpp"
#include "translate.hpp"

namespace juggler::planner {

namespace {
constexpr double kInHandM = 0.04;  //!< [m] a ball this near the grasp point is in the hand
constexpr double kHeldRecentS = 0.2;  //!< [s] a held ball reported this recently is still there
constexpr double kHeldBeforeThrowS = 0.5;  //!< [s] waiting at rest with a ball in the hand this long: throw it
constexpr double kRelatchedRad = 1e-3;  //!< [rad] a controller holding this far from our plan's end holds its own pose

enum class Phase { WaitStatus, MovingToCatch, Waiting, Juggling, Stopped };
const char* phase_name(Phase p) {
  switch (p) {
    case Phase::WaitStatus: return "waiting for IIWA_STATUS";
    case Phase::MovingToCatch: return "moving to the catch configuration";
    case Phase::Waiting: return "waiting for a ball";
    case Phase::Juggling: return "juggling";
    case Phase::Stopped: return "stopped (holding)";
  }
  return "?";
}

class Node {
 public:
  Node(lcm::LCM& lcm, const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc, bool ack)
      : lcm_(lcm), pl_(robot, cfg), cfg_(cfg), pc_(pc), ack_(ack) {
    auto err = pl_.set_pattern(cfg.pattern);
    if (!err.empty()) {  // the configured dwell does not fit this apex: take the feasible dwell with most room
      const auto ch = choose_dwell(pl_, cfg.pattern, pc_.release_settle_s + pc_.splice_lead_s);
      if (ch.ok) {
        spdlog::info("dwell {:.2f} s is infeasible ({}); using dwell {:.3f} s (of {} feasible, its re-plans absorb "
                     "{:.0f} % of catch offsets within 20 mm)", cfg.pattern.dwell_s, err, ch.spec.dwell_s, ch.feasible,
                     100 * ch.coverage);
        cfg_.pattern = ch.spec;
        err.clear();
      }
    }
    if (err.empty()) {  // aim at the middle of the catch offsets the re-plans absorb
      const auto why = pl_.centre_aim(cfg.aim_centre_max_m, pc_.release_settle_s + pc_.splice_lead_s);
      const Eigen::Vector2d a = pl_.aim_offset();
      if (!why.empty()) spdlog::warn("aim point kept at the catch point: {}", why);
      else if (a.norm() > 0)
        spdlog::info("aim point {:.1f} {:.1f} mm from the catch point: the middle of the offsets the re-plans absorb",
                     1e3 * a.x(), 1e3 * a.y());
    }
    if (!err.empty()) {
      spdlog::warn("pattern {} ball(s), apex {:.2f} m, dwell {:.2f} s is infeasible: {}", cfg.pattern.balls,
                   cfg.pattern.apex_m, cfg.pattern.dwell_s, err);
      last_message_ = "pattern infeasible: " + err;
    } else {
      const auto& n = pl_.nominal();
      spdlog::info("pattern {} ball(s): apex {:.2f} m, beat {:.3f} s, dwell {:.3f} s, throw {:.2f} m/s, catch at [{:.3f} {:.3f} {:.3f}]",
                   cfg.pattern.balls, cfg.pattern.apex_m, n.beat_s, n.spec.dwell_s, n.ballistic.v_throw.norm(),
                   n.p_catch.x(), n.p_catch.y(), n.p_catch.z());
    }
    pattern_ = std::to_string(cfg.pattern.balls) + " ball(s), " + std::to_string(cfg.pattern.apex_m).substr(0, 4) + " m";
  }

  void on_status(const lcm::ReceiveBuffer*, const std::string&, const iiwa_status_t* m) {
    ArmState s;
    const auto why = from_lcm(*m, &s);
    if (!why.empty()) {
      spdlog::warn("{}", why);
      return;
    }
    if (arm_.utime == 0) spdlog::info("first IIWA_STATUS at utime {}", s.utime);
    arm_ = s;
    step();
    if (ack_) {
      lockstep_ack_t a;
      a.utime = s.utime;
      a.participant = "planner";
      lcm_.publish("LOCKSTEP_ACK", &a);
    }
  }

  void on_truth(const lcm::ReceiveBuffer*, const std::string&, const ball_truth_t* m) { take(from_lcm(*m)); }
  void on_state(const lcm::ReceiveBuffer*, const std::string&, const ball_state_t* m) { take(from_lcm(*m)); }
  void on_wsg(const lcm::ReceiveBuffer*, const std::string&, const schunk_wsg_status_t* m) { wsg_mm_ = m->actual_position_mm; }

  // The robot's FRI session: the arm follows commands only once COMMANDING_ACTIVE with the brakes off (a plan
  // started earlier would run ahead of the braked arm).
  void on_fri(const lcm::ReceiveBuffer*, const std::string&, const fri_state_t* m) {
    fri_active_ = m->session_state == fri_state_t::SESSION_COMMANDING_ACTIVE && !m->brakes_engaged &&
                  m->fault == fri_state_t::FAULT_NONE;
  }

  // The controller's state: the first plan must start where the controller holds the arm (its desired
  // position, not the measured one), only once it is active; a rejected plan is reported and, while
  // moving to the catch configuration, retried from the controller's new hold pose.
  void on_controller(const lcm::ReceiveBuffer*, const std::string&, const controller_status_t* m) {
    ctrl_active_ = m->lifecycle == controller_status_t::LIFECYCLE_ACTIVE;
    ctrl_holding_ = m->mode == controller_status_t::MODE_HOLD;
    bool finite = true;
    for (int k = 0; k < 7; ++k) {
      ctrl_q_(k) = m->desired_position_rad[k];
      finite = finite && std::isfinite(ctrl_q_(k));
    }
    have_ctrl_ = finite;
    // only a rejection of one of our own plans concerns us (typed: its id; a stranger's PLAN is not ours)
    if (ctrl_rejected_ >= 0 && m->plans_rejected > ctrl_rejected_ && sent_.count(m->rejected_plan_id)) {
      last_message_ = std::string("controller rejected a plan: ") + m->last_rejection;
      spdlog::warn("{}", last_message_);
      if (phase_ == Phase::MovingToCatch) phase_ = Phase::WaitStatus;
      // the controller holds a pose of its own, not our plan's end (it stopped on its own: a speed or range
      // fault, a stale plan), and no plan of ours starts there
      else if (ctrl_holding_ && phase_ != Phase::WaitStatus && !current_.pieces.empty() &&
               (ctrl_q_ - current_.sample(current_.t_end(), 0).q).norm() > kRelatchedRad)
        begin_again("the controller holds a pose of its own");
      on_rejected(m->rejected_plan_id);
    }
    ctrl_rejected_ = m->plans_rejected;
    // the controller latched the measured pose again (the robot braked or faulted, a status gap, a restart): the
    // plan we sent is gone, the arm stands where it stopped; begin again from there once it takes commands
    if (ctrl_activations_ >= 0 && m->activations != ctrl_activations_ && phase_ != Phase::WaitStatus)
      begin_again("the controller re-latched the arm (" + std::string(m->last_message_rejection) + ")");
    ctrl_activations_ = m->activations;
  }

  // The controller still runs the newest plan it accepted: splice from that one again (the rejected plan and
  // every later one spliced from it are forgotten) and, while juggling, re-plan the catch at once. A plan
  // mostly fails its splice check when it arrives after its start (a starved planner on a loaded machine).
  void on_rejected(int64_t id) {
    if (!sent_.count(id)) return;  // not one of ours, or not decodable (-1)
    sent_.erase(sent_.find(id), sent_.end());
    if (sent_.empty()) return;
    current_ = sent_.rbegin()->second;
    spdlog::warn("splicing from plan {} again", sent_.rbegin()->first);
    if (phase_ == Phase::Juggling) resplice_ = true;
  }

  void on_event(const lcm::ReceiveBuffer*, const std::string&, const sim_event_t* m) {
    if (m->type == sim_event_t::TYPE_DROP) {
      spdlog::warn("ball {} dropped: {}", m->ball_id, m->detail);
      // the simulator's ball id; perception numbers its tracks itself (a new id per track), so with
      // perception any drop while juggling is taken as the expected ball's
      const bool ours = m->ball_id == expected_ball_ || pc_.ball_source == "perception";
      in_play_ = std::max(0, in_play_ - 1);
      launch_at_s_ = -1;
      if (phase_ == Phase::Juggling && ours) stop_here("ball dropped");
      // a dropped ball is launched again once the arm has stopped (the launcher's runs go on)
      if (pc_.launch_first_ball && (phase_ == Phase::Stopped || phase_ == Phase::Waiting)) {
        relaunch_at_s_ = now() + pc_.relaunch_delay_s;
        phase_ = Phase::Stopped;  // (waiting: the first catch failed; Stopped relaunches)
      }
    } else if (m->type == sim_event_t::TYPE_RESET) {
      spdlog::info("simulator reset: starting over");
      phase_ = Phase::WaitStatus;
      balls_.clear();
      held_.clear();
      in_play_ = 0;
      launch_at_s_ = -1;
      thrown_.clear();
    } else if (m->type == sim_event_t::TYPE_RELEASE) {
      spdlog::debug("release of ball {} at {}", m->ball_id, m->utime);
    }
  }

  void publish_status() {
    planner_status_t s{};
    s.utime = arm_.utime;
    s.pattern = pattern_ + " (" + phase_name(phase_) + ")";
    s.num_balls = cfg_.pattern.balls;
    s.plans = plans_;
    s.failures = failures_;
    s.solve_ms_last = solve_ms_.empty() ? 0 : solve_ms_.back();
    std::vector<double> v(solve_ms_.begin(), solve_ms_.end());
    std::sort(v.begin(), v.end());
    s.solve_ms_p50 = v.empty() ? 0 : v[v.size() / 2];
    s.solve_ms_p99 = v.empty() ? 0 : v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * v.size()))];
    s.next_catch_utime = to_utime(next_catch_s_);
    s.next_catch_ball = expected_ball_;
    for (int k = 0; k < 3; ++k) s.next_catch_position[k] = next_catch_p_(k);
    // the ball in the hand is thrown at release_s_ with the nominal throw velocity
    const bool to_release = release_s_ > now();
    s.next_release_utime = to_release ? to_utime(release_s_) : 0;
    s.next_release_ball = to_release ? released_ball_ : -1;
    for (int k = 0; k < 3; ++k) s.next_release_velocity[k] = to_release ? pl_.nominal().ballistic.v_throw(k) : 0.0;
    s.margin_velocity = margins_[0];
    s.margin_acceleration = margins_[1];
    s.margin_torque = margins_[2];
    s.ball_states_rejected = rejected_;
    s.last_message = last_message_;
    lcm_.publish("PLANNER_STATUS", &s);
  }

 private:
  double now() const { return to_seconds(arm_.utime); }
  double splice_time() const { return to_seconds(arm_.utime + to_utime(pc_.splice_lead_s)); }

  void take(const std::vector<BallObservation>& obs) {
    for (const auto& b : obs) {
      if (!b.in_flight) {
        balls_.erase(b.id);
        ball_cov_.erase(b.id);
        if (b.held) held_[b.id] = BallFlight{b.p, Eigen::Vector3d::Zero(), to_seconds(b.utime)};
        // where it sits in the hand: its next flight starts that far off the planned one (SeatTracker)
        if (b.held && perception()) {
          const JointVector q = current_.sample(to_seconds(b.utime), 0).q;
          seats_.observe(b.id, to_seconds(b.utime), seat_in_hand(b.p, pl_.arm().position(q), pl_.arm().rotation(q).col(0)));
        }
        continue;
      }
      held_.erase(b.id);
      const auto why = check_ball_state(b.p, b.v, to_seconds(b.utime), now(), pc_.max_future_s, pc_.max_age_s,
                                        pc_.max_ball_speed_mps, Eigen::Vector3d::Zero(), pc_.workspace_radius_m);
      if (!why.empty() && arm_.utime > 0) {
        ++rejected_;
        last_message_ = "ball " + std::to_string(b.id) + " rejected: " + why;
        continue;
      }
      const BallFlight measured{b.p, b.v, to_seconds(b.utime)};
      measured_[b.id] = measured;
      balls_[b.id] = measured;
      ball_cov_[b.id] = b.P;
      // after our own throw (or launch): combined with the flight we threw it on (a release repeats to a few mm
      // at the catch; a track that has just left the fingers is 20-70 mm off there)
      place_by_seat(b.id, measured.t0_s);
      const Prior* pr = prior_for(b.id, measured.t0_s);
      fused_d2_[b.id] = -1;
      if (pr && !b.P.isZero(0)) {
        const auto fz = fuse_with_prior(measured, b.P, pr->flight, pr->P, kPriorChi2);
        balls_[b.id] = fz.flight;
        ball_cov_[b.id] = fz.P;
        fused_d2_[b.id] = fz.used_prior ? fz.mahalanobis2 : -2;
        if (!fz.used_prior && pr->flight.t0_s != prior_rejected_for_) {
          prior_rejected_for_ = pr->flight.t0_s;
          const Eigen::Vector3d dp = measured.p0 - pr->flight.position(measured.t0_s);
          const Eigen::Vector3d dv = measured.v0 - pr->flight.velocity(measured.t0_s);
          spdlog::warn("ball {}: measured flight {:.0f} sigmas off the thrown one ({:.0f} {:.0f} {:.0f} mm, {:.0f} {:.0f} "
                       "{:.0f} mm/s, {:.3f} s after the throw): taken alone",
                       b.id, std::sqrt(fz.mahalanobis2), 1e3 * dp.x(), 1e3 * dp.y(), 1e3 * dp.z(), 1e3 * dv.x(),
                       1e3 * dv.y(), 1e3 * dv.z(), measured.t0_s - pr->t_from_s);
        }
      }
    }
  }

  // The flight we threw (or launched) a ball on: a state of ball `id` at t_s belongs to it after the throw
  // and before its catch. `flight` is stated where its spread P is known: a throw at its nominal catch (the
  // hand's aim correction makes the ball arrive there; it sits in the hand a few mm off the grasp point and
  // the aim makes up for it), a launch at the launcher.
  struct Prior {
    BallFlight flight;
    Matrix6d P = Matrix6d::Zero();
    double t_from_s = 0, t_until_s = 0;  //!< [s] the throw / launch; a little after the catch
    int id = -1;                         //!< -1: any (a launched ball has no track yet)
    Eigen::Vector3d seat = Eigen::Vector3d::Zero();  //!< [m] a throw: moved by the ball's seat in the hand (SeatTracker)
    bool seated = false;                             //!< that was done (at the first state after the throw)
  };
  // A throw's flight starts where the ball sat in the hand: moved by that seat less the usual one (SeatTracker).
  void place_by_seat(int id, double t_s) {
    for (auto& p : priors_) {
      if (p.id != id || p.seated || t_s < p.t_from_s || t_s >= p.t_until_s) continue;
      p.seated = true;
      if (!seats_.release(id, p.t_from_s, &p.seat)) continue;
      p.flight.p0 += p.seat;
      spdlog::info("ball {}: seat in the hand {:.1f} {:.1f} {:.1f} mm off the usual: its thrown flight moved by as much", id,
                   1e3 * p.seat.x(), 1e3 * p.seat.y(), 1e3 * p.seat.z());
    }
  }
  const Prior* prior_for(int id, double t_s) const {
    const Prior* best = nullptr;
    for (const auto& p : priors_)
      if ((p.id == id || p.id < 0) && p.t_from_s <= t_s && t_s < p.t_until_s && (!best || p.t_from_s > best->t_from_s))
        best = &p;
    return best;
  }
  // (position, velocity) sigmas across (x, y) and along z
  static Matrix6d spread(const Eigen::Vector4d& sigma) {
    Matrix6d P = Matrix6d::Zero();
    for (int k = 0; k < 3; ++k) {
      P(k, k) = std::pow(sigma(k < 2 ? 0 : 2), 2);
      P(k + 3, k + 3) = std::pow(sigma(k < 2 ? 1 : 3), 2);
    }
    return P;
  }
  // A planned throw of ball `id` at t_release_s: its nominal flight. A re-planned throw replaces the one it moves.
  void add_prior(int id, double t_release_s) {
    if (!perception() || pc_.release_prior_sigma.minCoeff() <= 0) return;
    const auto& n = pl_.nominal();
    priors_.erase(std::remove_if(priors_.begin(), priors_.end(),
                                 [&](const Prior& p) { return std::abs(p.t_from_s - t_release_s) < 0.1; }),
                  priors_.end());
    const double tc = t_release_s + n.flight_s;
    priors_.push_back({BallFlight{n.aim_point, n.ballistic.v_catch, tc}, spread(pc_.release_prior_sigma), t_release_s,
                       tc + 0.05, id});
    while (priors_.size() > 4) priors_.erase(priors_.begin());
  }

  bool perception() const { return pc_.ball_source == "perception"; }

  // The state's covariance carried to the catch: 1-sigma [m] of the predicted catch point (0: ground truth).
  double catch_sigma(int id, double t_catch) const {
    const auto it = ball_cov_.find(id);
    return it == ball_cov_.end() ? 0.0 : predicted_position_sigma(it->second, t_catch - balls_.at(id).t0_s);
  }

  // A catch is planned from a ball state once its predicted catch point is good to settle_sigma_m, or once
  // the catch is within settle_lead_s (perception: the first states of a flight are ~0.1 m off; ground truth:
  // at once).
  bool settled(int id, double t_catch, double lead_s) const {
    const auto it = ball_cov_.find(id);
    if (it == ball_cov_.end()) return true;
    return settled_for_catch(it->second, balls_.at(id).t0_s, t_catch, now(), pc_.settle_sigma_m, lead_s);
  }

  void publish(const Plan& p, const std::string& what) {
    auto m = to_lcm(p, ++plans_, &segment_id_, arm_.utime, cfg_.ball_mass_kg);
    lcm_.publish("PLAN", &m);
    current_ = p;
    sent_[plans_] = p;
    while (sent_.size() > 8) sent_.erase(sent_.begin());
    spdlog::info("PLAN {}: {} ({} segments, {:.3f}..{:.3f} s)", plans_, what, p.pieces.size(), p.t_begin(), p.t_end());
  }

  void stop_here(const std::string& why) {
    const auto st = pl_.stop(splice_time(), current_.sample(splice_time(), 2), holding_at(splice_time()));
    if (st.ok) publish(st.plan, "stop: " + why);
    last_message_ = "stopped: " + why;
    phase_ = Phase::Stopped;
  }

  bool holding_at(double t) const { return !current_.pieces.empty() && current_.holding_at(t); }

  // The next ball to catch: in flight, descending to the catch height soonest.
  bool next_ball(int* id, double* t_catch) const {
    const double zc = pl_.nominal().p_catch.z();
    double best = INFINITY;
    for (const auto& [bid, f] : balls_) {
      const double dt = time_to_descend_to(f, zc);
      if (dt < 0) continue;
      const double t = f.t0_s + dt;
      if (t > now() + 0.02 && t < best && (last_released_ != bid || now() > release_end_s_)) {
        best = t;
        *id = bid;
      }
    }
    *t_catch = best;
    return std::isfinite(best);
  }

  void plan_catch(int id, double t_catch, const char* what) {
    const auto& n = pl_.nominal();
    ReplanRequest rq;
    rq.t_splice_s = splice_time();
    rq.state = current_.sample(rq.t_splice_s, 2);
    rq.ball = balls_.at(id);
    rq.ball_id = id;
    rq.t_catch_nominal_s = t_catch;
    rq.t_release_s = std::round((t_catch + n.spec.dwell_s) * 1e6) * 1e-6;
    rq.next_ball_id = cfg_.pattern.balls == 1 ? id : -1;
    // the ball thrown last, measured since its release, may still be near the fingers
    if (released_ball_ >= 0 && balls_.count(released_ball_) &&
        balls_.at(released_ball_).t0_s >= release_s_ && now() < release_s_ + n.w_release_s + pl_.config().clear_s) {
      rq.has_released = true;
      rq.released = balls_.at(released_ball_);
      rq.released_id = released_ball_;
      rq.t_released_s = release_s_;
      rq.released_ratio_in_force = pl_.thrown_clearance_ratio(current_, rq.released, rq.released_id, rq.t_released_s);
    }
    const auto r = pl_.replan(rq);
    // how far the measured flight takes the ball from the nominal catch (the release error, seen at the catch)
    const Eigen::Vector3d off = rq.ball.position(t_catch) - n.aim_point;
    const double d2 = fused_d2_.count(id) ? fused_d2_.at(id) : -1;
    const std::string with = d2 >= 0 ? fmt::format(", with the thrown flight (d2 {:.1f})", d2)
                             : d2 == -2 ? ", the thrown flight too far" : "";
    spdlog::info("ball {}: catch {:.1f} {:.1f} {:.1f} mm from the aim point (sigma {:.1f} mm{}, {:.3f} s ahead); solve {:.2f} ms{}",
                 id, 1e3 * off.x(), 1e3 * off.y(), 1e3 * off.z(), 1e3 * catch_sigma(id, t_catch), with, t_catch - now(),
                 r.solve_ms, r.ok ? "" : " FAILED");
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
    add_prior(id, rq.t_release_s);
    attempted_ball_ = -1;
    phase_ = Phase::Juggling;
    schedule_launch(r.t_catch_s);
  }

  // Several balls: the pattern is started one ball at a time. The next ball is fed onto the pattern's own flight
  // at its apex (a feeder at the apex height), so that it comes down to the catch point one beat after the catch
  // just planned, with the nominal catch velocity: it is then the next ball to catch after that ball's throw, as
  // in the running pattern, and its flight keeps the pattern's separation from the others.
  void schedule_launch(double t_catch_s) {
    if (!pc_.launch_first_ball || in_play_ >= cfg_.pattern.balls || launch_at_s_ > 0) return;
    const auto& n = pl_.nominal();
    const double t = t_catch_s + n.beat_s - (n.flight_s - n.ballistic.v_throw.z() / kGravity);
    if (t > now() + pc_.splice_lead_s) {
      launch_at_s_ = t;
      spdlog::info("ball {} of {} to be launched at {:.3f} s (caught one beat after the catch at {:.3f} s)", in_play_ + 1,
                   cfg_.pattern.balls, t, t_catch_s);
    }
  }

  void step() {
    const auto& n = pl_.nominal();
    if (launch_at_s_ > 0 && now() >= launch_at_s_) {
      launch_at_s_ = -1;
      if (phase_ == Phase::Juggling) feed_onto_pattern();
    }
    switch (phase_) {
      case Phase::WaitStatus: {
        if (!fri_active_ || !have_ctrl_ || !ctrl_active_ || !ctrl_holding_) break;  // the controller must hold the arm first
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
      case Phase::Waiting: {
        int id = -1;
        double tc = 0;
        // a failed first plan is tried again with newer states (the first ones of a launched ball are ~0.1 m off)
        if (!n.ok) break;
        if (!next_ball(&id, &tc)) {
          // nothing coming, and a ball lies in the hand (kept through a start-over: the launcher then has no
          // free ball to launch): throw that one
          const int held = now() > current_.t_end() + kHeldBeforeThrowS ? ball_in_hand() : -1;
          if (held >= 0) {
            in_play_ = std::max(in_play_, 1);
            rethrow(held);
          }
          break;
        }
        const bool retry = id != attempted_ball_ || now() > attempted_s_ + pc_.refine_period_s;
        if (retry && settled(id, tc, pc_.settle_first_lead_s) && tc > now() + pc_.refine_min_lead_s)
          plan_catch(id, tc, "first catch of");
        break;
      }
      case Phase::Juggling: {
        // the plan in force has ended at rest (every plan does: after a failed re-plan it still caught the
        // ball nominally; a release may have failed): a ball at the grasp point is thrown again from here
        if (now() > current_.t_end()) {
          const int held = ball_in_hand();
          if (held >= 0) {
            rethrow(held);
            break;
          }
        }
        if (resplice_ && balls_.count(expected_ball_)) {
          resplice_ = false;
          const auto& f = balls_.at(expected_ball_);
          const double dt = time_to_descend_to(f, n.p_catch.z());
          if (dt >= 0 && f.t0_s + dt > now() + 0.02) {
            plan_catch(expected_ball_, f.t0_s + dt, "re-plan after a rejected plan for");
            break;
          }
        }
        // perception: the release error is learnt from the measured flight (not the estimate combined with the
        // thrown one) once it is good, just before the catch
        if (aim_pending_ >= 0 && aim_pending_ == expected_ball_ && now() > next_catch_s_ - kAimLearnLeadS &&
            measured_.count(aim_pending_)) {
          const auto& f = measured_.at(aim_pending_);
          const double dt = time_to_descend_to(f, n.p_catch.z());
          // a release that went wrong (the ball touched a finger, a bad track) is no systematic error to learn
          // less where the ball sat in the hand (not the release's error: SeatTracker)
          const Prior* pr = prior_for(aim_pending_, f.t0_s);
          const Eigen::Vector3d seat = pr ? Eigen::Vector3d(pr->seat.x(), pr->seat.y(), 0) : Eigen::Vector3d::Zero();
          const Eigen::Vector3d off =
              dt >= 0 ? Eigen::Vector3d(f.position(f.t0_s + dt) - n.aim_point - seat) : Eigen::Vector3d::Zero();
          if (dt >= 0 && off.norm() <= kAimLearnMaxM) learn_aim(off);
          else if (dt >= 0)
            spdlog::warn("ball {}: measured flight {:.0f} mm off the nominal catch: not learnt as a release error",
                         aim_pending_, 1e3 * off.norm());
          aim_pending_ = -1;
        }
        // before the catch: refine the plan when newer ball states move the predicted catch point (perception
        // estimates improve during the flight; ground truth never moves it)
        if (next_catch_s_ > now() + pc_.refine_min_lead_s && balls_.count(expected_ball_) &&
            now() > last_refine_s_ + pc_.refine_period_s) {
          const auto& f = balls_.at(expected_ball_);
          const double dt = time_to_descend_to(f, n.p_catch.z());
          // where the newest state puts the ball at the planned catch instant (the catch time itself may have
          // been moved off the descent time for margin: compare at that instant, not at the descent)
          if (dt >= 0 && (f.position(next_catch_s_) - next_catch_p_).norm() > pc_.refine_tolerance_m) {
            last_refine_s_ = now();
            plan_catch(expected_ball_, f.t0_s + dt, "refined catch of");
            break;
          }
        }
        // after the release (fingers open + settle) re-plan from the measured state of the next ball
        if (now() < release_end_s_ || replanned_for_ == release_s_) break;
        int id = -1;
        double tc = 0;
        if (next_ball(&id, &tc)) {
          // perception: the thrown ball's newest state may still be from before the throw (the grip is seen to
          // open before the pads let go, and the ball is hidden as they do): wait for one from its flight, and
          // for the track to settle
          if (id == released_ball_ && balls_.at(id).t0_s < release_s_) break;
          if (!settled(id, tc, pc_.settle_lead_s)) break;
          replanned_for_ = release_s_;
          // the ball was thrown by this hand (the one just thrown, or with several balls one thrown a beat or
          // more ago; not a launched or fed one): its offset at the catch is the release's error
          const bool ours = id == released_ball_ || thrown_.count(id);
          plan_catch(id, tc, "re-plan after release for");
          const Eigen::Vector3d off = balls_.at(id).position(tc) - n.aim_point;
          if (ours && !prior_for(id, balls_.at(id).t0_s) && off.norm() <= kAimLearnMaxM) learn_aim(off);
          else if (ours) aim_pending_ = id;  // from the measured flight, just before its catch
        } else if (now() > current_.t_end()) {
          phase_ = Phase::Stopped;
          last_message_ = "no ball to catch: holding";
        }
        break;
      }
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

  // The arm follows no plan of ours any more: begin again from where the controller holds it (back to the catch
  // configuration; a falling ball is dropped and relaunched). One path for a re-latch and for a controller that
  // stopped on its own.
  void begin_again(const std::string& why) {
    last_message_ = why + ": starting over";
    spdlog::warn("{}", last_message_);
    start_over();
  }

  // Forgets the balls and goes back to the catch configuration (then launches, with --launch).
  void start_over() {
    balls_.clear();
    held_.clear();
    priors_.clear();
    attempted_ball_ = expected_ball_ = last_released_ = aim_pending_ = -1;
    relaunch_at_s_ = launch_at_s_ = -1;
    in_play_ = 0;
    thrown_.clear();
    phase_ = Phase::WaitStatus;
  }

  // The ball at the grasp point (within kInHandM), or -1.
  int ball_in_hand() {
    const Eigen::Vector3d grasp = pl_.arm().position(current_.sample(now(), 0).q);
    for (const auto& [id, f] : balls_)
      if ((f.position(now()) - grasp).norm() < kInHandM) return id;
    // a ball the state says is held (ground truth's phase, or perception's flag: out of the flights), seen recently
    for (const auto& [id, f] : held_)
      if (now() - f.t0_s < kHeldRecentS && (f.p0 - grasp).norm() < kInHandM) return id;
    return -1;
  }

  void rethrow(int id) {
    const auto r = pl_.throw_from(splice_time(), current_.sample(splice_time(), 2), id,
                                  cfg_.pattern.balls == 1 ? id : -1);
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
  void learn_aim(const Eigen::Vector3d& offset_m) {
    if (cfg_.aim_gain <= 0) return;
    const Eigen::Vector3d before = pl_.nominal().aim;
    const std::string why = pl_.learn_release(offset_m);
    const Eigen::Vector3d a = pl_.nominal().aim;
    if (!why.empty())
      spdlog::warn("aim correction kept at {:.1f} {:.1f} {:.1f} mm/s: {}", 1e3 * a.x(), 1e3 * a.y(), 1e3 * a.z(), why);
    else if ((a - before).norm() > 0)
      spdlog::info("aim correction {:.1f} {:.1f} {:.1f} mm/s", 1e3 * a.x(), 1e3 * a.y(), 1e3 * a.z());
  }

  // A launched ball: from beside and below the catch point (process.launch_offset_m), falling onto the hand
  // from launch_apex_m above it (0: the pattern's apex).
  double launch_apex() const { return pc_.launch_apex_m > 0 ? pc_.launch_apex_m : cfg_.pattern.apex_m; }
  ThrowSolution launch_flight() const {
    const auto& n = pl_.nominal();
    return throw_for_apex(n.p_catch + pc_.launch_offset_m, n.p_catch, launch_apex() - pc_.launch_offset_m.z());
  }

  // The next ball of a several-ball pattern: at the apex of the nominal flight, moving as a thrown ball does there.
  void feed_onto_pattern() {
    const auto& n = pl_.nominal();
    const double t_apex = n.ballistic.v_throw.z() / kGravity;
    const BallFlight f{n.p_throw, n.ballistic.v_throw, 0.0};
    auto m = launch_message(arm_.utime, f.position(t_apex), f.velocity(t_apex));
    lcm_.publish("SIM_CONTROL", &m);
    ++in_play_;
    if (perception() && pc_.launch_prior_sigma.minCoeff() > 0)
      priors_.push_back({BallFlight{f.position(t_apex), f.velocity(t_apex), now()}, spread(pc_.launch_prior_sigma), now(),
                         now() + n.flight_s - t_apex + 0.05, -1});
    spdlog::info("fed ball {} of {} onto the pattern's flight at its apex", in_play_, cfg_.pattern.balls);
  }

  void launch() {
    const Eigen::Vector3d from = pl_.nominal().p_catch + pc_.launch_offset_m;
    const double apex = launch_apex();
    const auto th = launch_flight();
    ++in_play_;
    auto m = launch_message(arm_.utime, from, th.v_throw);
    lcm_.publish("SIM_CONTROL", &m);
    // the flight asked for, as a launcher repeats it (process.launch_prior_sigma): any new track may be it
    if (perception() && pc_.launch_prior_sigma.minCoeff() > 0)
      priors_.push_back({BallFlight{from, th.v_throw, now()}, spread(pc_.launch_prior_sigma), now(),
                         now() + th.flight_time_s + 0.05, -1});
    spdlog::info("asked the simulator to launch a ball to the catch point (apex {:.2f} m)", apex);
  }

  lcm::LCM& lcm_;
  Planner pl_;
  PlannerConfig cfg_;
  ProcessConfig pc_;
  bool ack_;
  ArmState arm_;
  double wsg_mm_ = 0;
  bool fri_active_ = false, have_ctrl_ = false, ctrl_active_ = false, ctrl_holding_ = false;
  long long ctrl_activations_ = -1;  //!< CONTROLLER_STATUS activations seen last
  int64_t ctrl_rejected_ = -1;
  JointVector ctrl_q_ = JointVector::Zero();
  Phase phase_ = Phase::WaitStatus;
  double relaunch_at_s_ = -1, last_refine_s_ = -1;
  int relaunches_ = 0;
  int in_play_ = 0;          //!< balls launched and not dropped since the (re)start
  std::set<int> thrown_;     //!< balls this hand has thrown since the (re)start
  double launch_at_s_ = -1;  //!< [s] launch the next ball of a several-ball pattern then (-1: none due)
  Plan current_;
  std::map<long long, Plan> sent_;  //!< the newest published plans by id (a rejected one is spliced around)
  bool resplice_ = false;
  double rethrow_after_s_ = 0;  //!< [s] a throw from the hand that failed is tried again after this
  std::map<int, BallFlight> balls_;
  std::map<int, Matrix6d> ball_cov_;  //!< covariance of each ball's newest state (BALL_STATE; none: truth)
  std::map<int, BallFlight> held_;      //!< balls in the gripper: where and when last reported
  std::map<int, BallFlight> measured_;  //!< each ball's newest measured state alone (balls_: combined with the prior)
  std::vector<Prior> priors_;           //!< planned throws: the flights they put the balls on
  SeatTracker seats_;                   //!< where caught balls sit in the hand (perception)
  std::map<int, double> fused_d2_;      //!< newest fusion with a thrown flight: d2 (-1: none, -2: too far)
  double prior_rejected_for_ = -1;
  int aim_pending_ = -1;                //!< ball whose measured flight corrects the aim just before its catch
  static constexpr double kPriorChi2 = 22.5;     //!< 6 dof, 99.9 %: beyond, a worse release: the prior is widened
  static constexpr double kAimLearnLeadS = 0.12; //!< [s] before the catch: measured to 2-3 mm, fingers not yet near
  static constexpr double kAimLearnMaxM = 0.012; //!< [m] farther off the nominal catch: a failed release
  int64_t plans_ = 0, failures_ = 0, rejected_ = 0, segment_id_ = 1;
  std::deque<double> solve_ms_;
  std::string last_message_, pattern_;
  int expected_ball_ = -1, released_ball_ = -1, last_released_ = -1, attempted_ball_ = -1;
  double attempted_s_ = -1;
  double next_catch_s_ = 0, release_s_ = -1, release_end_s_ = INFINITY, replanned_for_ = -2;
  Eigen::Vector3d next_catch_p_ = Eigen::Vector3d::Zero();
  std::array<double, 3> margins_{1, 1, 1};
};

}  // namespace

void run_node(lcm::LCM& lcm, const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc,
              const NodeOptions& opt) {
  Node node(lcm, robot, cfg, pc, opt.lockstep_ack);
  // Checked subscriptions: a malformed message is counted and dropped, never decoded into the planner.
  juggler::bus::CheckedSubscriptions subs(lcm);
  subs.add<iiwa_status_t>("IIWA_STATUS", [&](const iiwa_status_t& m, const std::string& ch) { node.on_status(nullptr, ch, &m); }, 1);
  subs.add<schunk_wsg_status_t>("SCHUNK_WSG_STATUS", [&](const schunk_wsg_status_t& m, const std::string& ch) { node.on_wsg(nullptr, ch, &m); });
  subs.add<sim_event_t>("SIM_EVENT", [&](const sim_event_t& m, const std::string& ch) { node.on_event(nullptr, ch, &m); });
  subs.add<controller_status_t>("CONTROLLER_STATUS", [&](const controller_status_t& m, const std::string& ch) { node.on_controller(nullptr, ch, &m); });
  subs.add<fri_state_t>("IIWA_FRI_STATE", [&](const fri_state_t& m, const std::string& ch) { node.on_fri(nullptr, ch, &m); });
  if (pc.ball_source == "truth")
    subs.add<ball_truth_t>("BALL_TRUTH", [&](const ball_truth_t& m, const std::string& ch) { node.on_truth(nullptr, ch, &m); }, 2);
  else
    subs.add<ball_state_t>("BALL_STATE", [&](const ball_state_t& m, const std::string& ch) { node.on_state(nullptr, ch, &m); }, 2);
  spdlog::info("juggler-planner: {} {} profile, balls from {}", robot.model, pc.profile, pc.ball_source);
  const auto t0 = std::chrono::steady_clock::now();
  auto last_status = t0;
  while (true) {
    lcm.handleTimeout(10);
    const auto t = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(t - last_status).count() >= pc.status_period_s) {
      node.publish_status();
      last_status = t;
    }
    if (opt.duration_s > 0 && std::chrono::duration<double>(t - t0).count() > opt.duration_s) break;
  }
}

}  // namespace juggler::planner

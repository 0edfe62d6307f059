#include "tools/run/scorers.hpp"

#include <algorithm>
#include <cmath>

#include "daemon/common/physics.hpp"  // kGravity
#include "daemon/common/stats.hpp"    // percentile

namespace juggler::run {
namespace {
constexpr double kCatchSampleS =
    0.002;  //!< [s] a ground-truth sample this soon after a catch instant scores it
constexpr double kReleaseMatchS = 0.1;  //!< [s] a RELEASE this near the planned throw instant is that throw

double rms(double sum_sq, long n) { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }
}  // namespace

std::vector<long> RunTotals::add(const std::vector<long>& now) {
  if (last_.size() != now.size()) last_.assign(now.size(), 0), base_.assign(now.size(), 0);
  bool restarted = false;
  for (std::size_t i = 0; i < now.size(); ++i) restarted = restarted || now[i] < last_[i];
  if (restarted) {
    ++restarts_;
    for (std::size_t i = 0; i < now.size(); ++i) base_[i] += last_[i];
  }
  last_ = now;
  std::vector<long> total(now.size());
  for (std::size_t i = 0; i < now.size(); ++i) total[i] = base_[i] + now[i];
  return total;
}

void StillnessWindow::add(const juggler::iiwa_status_t& m, double* speed_max, double* drift_max) {
  JointVector q;
  for (int j = 0; j < kNumJoints; ++j) q(j) = m.joint_position_measured[j];
  if (!started_) {
    q0_ = q;
    started_ = true;
    *speed_max = *drift_max = 0;
  }
  for (int j = 0; j < kNumJoints; ++j)
    *speed_max = std::max(*speed_max, std::abs(m.joint_velocity_estimated[j]));
  *drift_max = std::max(*drift_max, (q - q0_).cwiseAbs().maxCoeff());
}

void ArmScorer::add(const juggler::iiwa_status_t& m, int64_t still_from, Summary& s) {
  const auto& vel = robot_.profile.velocity_rad_s;
  const auto& tau = robot_.profile.torque_nm;
  const auto lo = robot_.lower(), hi = robot_.upper();
  for (int j = 0; j < kNumJoints; ++j) {
    if (std::abs(m.joint_velocity_estimated[j]) > vel(j)) ++s.limit_violations["velocity"];
    if (std::abs(m.joint_torque_commanded[j]) > tau(j) * (1 + 1e-9)) ++s.limit_violations["torque"];
    if (m.joint_position_measured[j] < lo(j) || m.joint_position_measured[j] > hi(j))
      ++s.limit_violations["position"];
    s.ext_torque_max_nm(j) = std::max(s.ext_torque_max_nm(j), std::abs(m.joint_torque_external[j]));
  }
  if (still_from >= 0 && m.utime >= still_from)
    still_.add(m, &s.still_speed_max_rad_s, &s.still_drift_max_rad);
  if (s.brakes_utime >= 0 && m.utime >= s.brakes_utime + 200'000)
    braked_.add(m, &s.braked_speed_max_rad_s, &s.braked_drift_max_rad);
}

void CatchScorer::add_planner(const juggler::planner_status_t& m, long drops_seen, Summary& s) {
  planner_ = m;
  have_planner_ = true;
  // a ball the planner saw fall past the hand breaks the run of catches, also when the simulator then counts
  // a catch of it (it fell onto the palm and was thrown from there: not the catch that was planned)
  if (drops_seen > s.planner_drops) consecutive_ = 0;
  s.planner_drops = drops_seen;
}

void CatchScorer::add_truth(const juggler::ball_truth_t& m) {
  // catch position error: the planner's predicted catch point against the ball at that instant
  if (!have_planner_ || planner_.next_catch_utime <= 0 || planner_.next_catch_utime == scored_catch_utime_ ||
      m.utime < planner_.next_catch_utime)
    return;
  scored_catch_utime_ = planner_.next_catch_utime;
  // the first ground-truth sample at or after the catch instant, taken back to it along the ball's velocity;
  // a catch point the planner announced only after its instant (a late re-plan) is not scored
  const double dt_s = 1e-6 * static_cast<double>(m.utime - planner_.next_catch_utime);
  // The ball scored is the one nearest the point: the planner names balls by the ids of its source, and
  // perception's track ids are not the simulator's (matched by id, a perception run would score nothing).
  double best_d2 = -1;
  for (int b = 0; b < m.num_balls && dt_s <= kCatchSampleS; ++b) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += std::pow(m.position[b][k] - dt_s * m.velocity[b][k] - planner_.next_catch_position[k], 2);
    if (best_d2 < 0 || d2 < best_d2) best_d2 = d2;
  }
  if (best_d2 >= 0) {
    catch_err_sq_ += best_d2 * 1e6;
    ++catch_err_n_;
  }
}

void CatchScorer::score_release(const juggler::sim_event_t& m) {
  const double dt_s = 1e-6 * static_cast<double>(m.utime - planner_.next_release_utime);
  // Matched to the planned throw by its time alone (one hand lets go of one ball at a time; the ball ids of
  // perception are not the simulator's), and only within kReleaseMatchS of it: without that bound a
  // PLANNER_STATUS that still names the throw before (one beat earlier) makes a 1.7 m/s ball a 400 % error
  // and inflates the run's RMS (bench juggling, one_ball_max).
  if (!have_planner_ || planner_.next_release_ball < 0 || planner_.next_release_utime <= 0 ||
      std::abs(dt_s) >= kReleaseMatchS)
    return;
  // the planned throw velocity is the ball's at the throw instant; the simulator reports the release once the
  // ball has been off a finger for a while (sim events.release_ms): compare at that utime
  double d2 = 0, n2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double planned = planner_.next_release_velocity[k] - (k == 2 ? kGravity * dt_s : 0.0);
    d2 += std::pow(m.velocity[k] - planned, 2);
    n2 += std::pow(planner_.next_release_velocity[k], 2);
  }
  if (n2 > 1e-6) {
    release_err_sq_ += 1e4 * d2 / n2;
    ++release_err_n_;
    release_late_ms_.push_back(1e3 * dt_s);
  }
}

void CatchScorer::add_event(const juggler::sim_event_t& m, Summary& s, Counters& c) {
  switch (m.type) {
    case juggler::sim_event_t::TYPE_CATCH:
      ++s.catches;
      s.catch_utimes.push_back(m.utime);
      s.max_consecutive_catches = std::max(s.max_consecutive_catches, ++consecutive_);
      break;
    case juggler::sim_event_t::TYPE_RELEASE:
      ++s.releases;
      score_release(m);
      break;
    case juggler::sim_event_t::TYPE_DROP:
      ++s.drops;
      consecutive_ = 0;
      break;
    case juggler::sim_event_t::TYPE_BALL_CONTACT:
      ++s.ball_contacts;
      break;
    case juggler::sim_event_t::TYPE_ARM_COLLISION:
      ++s.arm_collisions;
      break;
    case juggler::sim_event_t::TYPE_LAUNCH:
      ++s.launches;
      break;
    case juggler::sim_event_t::TYPE_BRAKES:
      ++s.brakes_events;
      break;
    default:
      break;
  }
  c.catches = s.catches;
  c.drops = s.drops;
  c.releases = s.releases;
  c.launches = s.launches;
  c.brakes_events = static_cast<int>(s.brakes_events);
}

void CatchScorer::finish(Summary& s) const {
  s.catch_position_error_rms_mm = rms(catch_err_sq_, catch_err_n_);
  s.release_velocity_error_rms_pct = rms(release_err_sq_, release_err_n_);
  s.catches_scored = catch_err_n_;
  s.releases_scored = release_err_n_;
  s.release_timing = release_timing(release_late_ms_);
}

void CommandPeriodScorer::add(int64_t utime, int64_t logged_us) {
  if (last_utime_ >= 0 && utime > last_utime_) {
    const int64_t step = utime - last_utime_;
    if (period_us_ == 0 || step < period_us_) period_us_ = step;  // the status period: the smallest step seen
    if (step == period_us_) intervals_us_.push_back(static_cast<double>(logged_us - last_logged_us_));
  }
  if (utime > last_utime_) {
    last_utime_ = utime;
    last_logged_us_ = logged_us;
  }
}

void CommandPeriodScorer::finish(Summary& s) const {
  std::vector<double> v = intervals_us_;
  std::sort(v.begin(), v.end());
  s.period_us_samples = static_cast<long>(v.size());
  if (v.empty()) return;
  const auto at = [&v](double q) { return v[stats::percentile_rank(v.size(), q)]; };
  s.period_us_p50 = at(0.5);
  s.period_us_p99 = at(0.99);
  s.period_us_max = v.back();
}

void ControllerScorer::add(const juggler::controller_status_t& m, Summary& s, Counters& c) {
  const auto t = totals_.add({m.missed_cycles, m.faults, m.plans_rejected, m.messages_rejected,
                              m.plans_accepted, m.activations, m.backlog_statuses});
  s.missed_cycles = c.missed_cycles = t[0];
  s.controller_faults = c.controller_faults = t[1];
  s.plans_rejected = c.plans_rejected = t[2];
  s.controller_messages_rejected = c.messages_rejected = t[3];
  c.plans_accepted = t[4];
  c.activations = t[5];
  c.backlog_statuses = t[6];
  c.controller_restarts = totals_.restarts();
  ++c.controller_statuses;
  c.controller_utime = m.utime;
  c.lifecycle = m.lifecycle;
}

long PlannerScorer::add(const juggler::planner_status_t& m, Summary& s, Counters& c) {
  const auto t = totals_.add({m.failures, m.plans, m.ball_states_rejected, m.drops_seen});
  s.solve_ms_p50 = m.solve_ms_p50;
  s.solve_ms_p99 = m.solve_ms_p99;
  s.planner_failures = c.planner_failures = t[0];
  s.plans = c.planner_plans = t[1];
  c.ball_states_rejected = t[2];
  c.planner_restarts = totals_.restarts();
  ++c.planner_statuses;
  c.planner_utime = m.utime;
  return t[3];
}

void PerceptionScorer::add_status(const juggler::perception_status_t& m, Counters& c) {
  c.frames_rejected = totals_.add({m.frames_rejected})[0];
  c.perception_restarts = totals_.restarts();
  ++c.perception_statuses;
  c.perception_utime = m.utime;
}

void PerceptionScorer::add_state(const juggler::ball_state_t& m, int64_t logged_us, Counters& c) {
  if (m.source != "perception") return;
  ++c.ball_states;
  states_.add_state(m, logged_us);  // scored against BALL_TRUTH of the same utime
}

void PerceptionScorer::finish(Summary& s) {
  s.perception = states_.finish();
  s.perception_samples = s.perception.flight_matched;
  if (s.perception_samples) s.perception_position_rms_mm = s.perception.flight_rms_mm();
}

void SimScorer::add_status(const juggler::sim_status_t& m, Summary& s, Counters& c) {
  long r = 0;
  c.sim_rejected_by_channel.clear();
  for (int i = 0; i < m.num_rejected; ++i) {
    r += m.rejected_count[i];
    c.sim_rejected_by_channel[m.rejected_channel[i]] = m.rejected_count[i];
  }
  s.sim_rejected = r;
  s.commands_late = m.commands_late;
  c.sim_status_utime = m.utime;
  c.sim_rejected = r;
  c.statuses_dropped = m.statuses_dropped;
  c.commands_dropped = m.commands_dropped;
  c.commands_late = m.commands_late;
  c.releases_perturbed = m.releases_perturbed;
  c.lockstep_timeouts = m.lockstep_timeouts;
}

void SimScorer::add_fri(const juggler::fri_state_t& m, Summary& s, Counters& c) {
  c.fri_utime = m.utime;
  c.brakes_engaged = m.brakes_engaged;
  c.session_state = m.session_state;
  c.fri_fault = m.fault;
  c.fri_fault_detail = m.fault_detail;
  commanding_ = commanding_ || m.session_state == juggler::fri_state_t::SESSION_COMMANDING_ACTIVE;
  if (commanding_ && m.brakes_engaged && s.brakes_utime < 0) s.brakes_utime = m.utime;
}

ReleaseTiming release_timing(const std::vector<double>& late_ms) {
  ReleaseTiming r;
  if (late_ms.empty()) return r;
  double sum = 0, sum_sq = 0;
  for (double v : late_ms) sum += v;
  r.mean_ms = sum / static_cast<double>(late_ms.size());
  for (double v : late_ms) sum_sq += (v - r.mean_ms) * (v - r.mean_ms);
  r.sd_ms = std::sqrt(sum_sq / static_cast<double>(late_ms.size()));
  r.p95_ms = stats::percentile(late_ms, 0.95);
  r.max_ms = *std::max_element(late_ms.begin(), late_ms.end());
  return r;
}

}  // namespace juggler::run

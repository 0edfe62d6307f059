#include "summary.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>

#include "checked_subscriptions.hpp"  // daemon/bus: decode_checked
#include "lcm_check.hpp"              // tools/lcmtypes: counts and string lengths against the schema
#include "log_reader.hpp"             // tools/lcmtypes: lengths checked against the file
#include "iiwa_driver_limits.hpp"     // daemon/common: the driver's external-torque limits
#include "physics.hpp"                // daemon/common: kGravity
#include "sim_clock.hpp"              // tools/launch: decode_status_checked, StatusClock

namespace juggler::run {
namespace {
constexpr double kCatchSampleS = 0.002;  //!< [s] a ground-truth sample this soon after a catch instant scores it
constexpr double kReleaseMatchS = 0.1;  //!< [s] a RELEASE this near the planned throw instant is that throw

double rms(double sum_sq, long n) { return n ? std::sqrt(sum_sq / n) : 0.0; }

// Decodes a log event that may be injected garbage through bus::decode_checked: fingerprint, every count and
// string length walked against the msgs/*.lcm schema (LCM 1.3.1's generated decoders trust them), the whole
// buffer one message.
template <class T>
bool decode(const lcm::LogEvent* e, T& msg) {
  lcm::ReceiveBuffer rb{};
  rb.data = e->data;
  rb.data_size = static_cast<uint32_t>(e->datalen);
  rb.recv_utime = e->timestamp;
  return bus::decode_checked(&rb, msg).empty();
}

// Counts and string lengths of a message that is not decoded here (camera frames) fit its bytes.
bool lengths_fit(const lcm::LogEvent* e) {
  const auto* lengths = lcmtypes::project_length_checker();
  return lengths && lengths->check(e->data, static_cast<size_t>(e->datalen)).empty();
}

// The simulated clock of the log (the newest plausible IIWA_STATUS) and the plausibility of other utimes.
class Clock {
 public:
  int64_t now = -1;
  bool advance(int64_t utime) {
    if (!status_.advance(utime)) return false;
    now = status_.now();
    return true;
  }
  // A message of the channel with this utime: within 1 s of the clock, not older than the channel's last.
  bool plausible(const std::string& channel, int64_t utime) {
    if (utime < 0 || (now < 0 ? utime > 2'000'000 : std::llabs(utime - now) > 1'000'000)) return false;
    auto& last = last_[channel];
    if (utime < last) return false;
    last = utime;
    return true;
  }

 private:
  launch::StatusClock status_;
  std::map<std::string, int64_t> last_;
};

// How still the arm stays over a window of statuses: the largest |velocity estimate| and the largest distance
// from the window's first pose (both -1 until the window's first status).
struct StillnessWindow {
  bool started = false;
  JointVector q0 = JointVector::Zero();
  void add(const juggler::iiwa_status_t& m, double* speed_max, double* drift_max) {
    JointVector q;
    for (int j = 0; j < kNumJoints; ++j) q(j) = m.joint_position_measured[j];
    if (!started) {
      q0 = q;
      started = true;
      *speed_max = *drift_max = 0;
    }
    for (int j = 0; j < kNumJoints; ++j) *speed_max = std::max(*speed_max, std::abs(m.joint_velocity_estimated[j]));
    *drift_max = std::max(*drift_max, (q - q0).cwiseAbs().maxCoeff());
  }
};

// The counters of one status channel over the whole run. A restarted process counts from 0 again: when any of
// its counters goes down, what the process before it had counted is kept and the new counts add to it.
class RunTotals {
 public:
  std::vector<long> add(const std::vector<long>& now) {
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
  int restarts() const { return restarts_; }

 private:
  std::vector<long> last_, base_;
  int restarts_ = 0;
};

}  // namespace

Summary summarize_log(const std::string& path, const RobotDescription& robot, const std::vector<int64_t>& marks) {
  Summary s;
  // what every reader of a summary looks up, also when the log cannot be read at all
  for (const char* k : {"velocity", "torque", "position"}) s.limit_violations.emplace(k, 0);
  s.at_marks.resize(marks.size());
  std::unique_ptr<lcmtypes::LogReader> log;
  try {
    log = std::make_unique<lcmtypes::LogReader>(path);
  } catch (const lcmtypes::LogError& e) {
    s.log_error = e.what();
    return s;
  }
  Clock clock;
  Counters& c = s.end;
  // Marks in time order (the caller's order may differ); each takes the counters as of the events before it.
  std::vector<std::size_t> order(marks.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return marks[a] < marks[b]; });
  s.at_marks.resize(marks.size());
  std::size_t next_mark = 0;
  int64_t first_utime = -1;
  int consecutive = 0;
  double catch_err_sq = 0, release_err_sq = 0;
  long catch_err_n = 0, release_err_n = 0;
  int64_t scored_catch_utime = -1;
  juggler::planner_status_t planner{};
  bool have_planner = false, commanding = false;
  StillnessWindow braked, still;
  // the robot clock when the first mark passed, + 1 s (in lockstep the wall clock stops while a dead
  // participant is waited for)
  int64_t still_from = -1;
  RunTotals controller_totals, planner_totals, perception_totals;
  juggler::perception::StateScorer perception(juggler::perception::configured_cameras());
  const auto vel = robot.profile.velocity_rad_s, tau = robot.profile.torque_nm;
  const auto lo = robot.lower(), hi = robot.upper();
  const auto next_event = [&log, &s]() -> const lcm::LogEvent* {
    try {
      return log->next();
    } catch (const lcmtypes::LogError& e) {
      s.log_error = e.what();
      return nullptr;
    }
  };
  for (const lcm::LogEvent* e; (e = next_event()) != nullptr;) {
    ++s.events_read;
    for (; next_mark < order.size() && e->timestamp >= marks[order[next_mark]]; ++next_mark) {
      s.at_marks[order[next_mark]] = c;
      if (still_from < 0 && c.utime >= 0) still_from = c.utime + 1'000'000;
    }
    const std::string ch = e->channel;
    if (ch == "IIWA_STATUS") {
      juggler::iiwa_status_t m;
      if (!launch::decode_status_checked(e->data, static_cast<uint32_t>(e->datalen), m)) {
        ++s.malformed;
        continue;
      }
      if (!clock.advance(m.utime)) {
        ++s.implausible;
        continue;
      }
      if (first_utime < 0) first_utime = m.utime;
      c.utime = m.utime;
      for (int j = 0; j < kNumJoints; ++j) {
        if (std::abs(m.joint_velocity_estimated[j]) > vel(j)) ++s.limit_violations["velocity"];
        if (std::abs(m.joint_torque_commanded[j]) > tau(j) * (1 + 1e-9)) ++s.limit_violations["torque"];
        if (m.joint_position_measured[j] < lo(j) || m.joint_position_measured[j] > hi(j))
          ++s.limit_violations["position"];
        s.ext_torque_max_nm(j) = std::max(s.ext_torque_max_nm(j), std::abs(m.joint_torque_external[j]));
      }
      if (still_from >= 0 && m.utime >= still_from) still.add(m, &s.still_speed_max_rad_s, &s.still_drift_max_rad);
      if (s.brakes_utime >= 0 && m.utime >= s.brakes_utime + 200'000)
        braked.add(m, &s.braked_speed_max_rad_s, &s.braked_drift_max_rad);
      continue;
    }
    if (ch == "BALL_TRUTH") {
      juggler::ball_truth_t m;
      if (!decode(e, m)) {
        ++s.malformed;
      } else if (!clock.plausible(ch, m.utime)) {
        ++s.implausible;
      } else {
        perception.add_truth(m);
        // catch position error: the planner's predicted catch point against the ball at that instant
        if (have_planner && planner.next_catch_utime > 0 && planner.next_catch_utime != scored_catch_utime &&
            m.utime >= planner.next_catch_utime) {
          scored_catch_utime = planner.next_catch_utime;
          // the first ground-truth sample at or after the catch instant, taken back to it along the ball's
          // velocity; a catch point the planner announced only after its instant (a late re-plan) is not scored
          const double dt_s = 1e-6 * static_cast<double>(m.utime - planner.next_catch_utime);
          // The ball scored is the one nearest the point: the planner names balls by the ids of its source, and
          // perception's track ids are not the simulator's (with them nothing was scored, and 0 mm was printed).
          double best_d2 = -1;
          for (int b = 0; b < m.num_balls && dt_s <= kCatchSampleS; ++b) {
            double d2 = 0;
            for (int k = 0; k < 3; ++k)
              d2 += std::pow(m.position[b][k] - dt_s * m.velocity[b][k] - planner.next_catch_position[k], 2);
            if (best_d2 < 0 || d2 < best_d2) best_d2 = d2;
          }
          if (best_d2 >= 0) {
            catch_err_sq += best_d2 * 1e6;
            ++catch_err_n;
          }
        }
      }
      continue;
    }
    if (ch.rfind("CAMERA_", 0) == 0) {  // only the capture time (for the perception latency)
      int64_t utime = 0;
      if (!lengths_fit(e)) {  // the header's frame name may claim INT_MIN bytes
        ++s.malformed;
      } else if (juggler::perception::image_array_utime(e->data, e->datalen, utime) && clock.plausible(ch, utime)) {
        perception.add_frame(utime, e->timestamp);
      }
      continue;
    }
    // The other channels: decoded with every length checked, refused when off the clock.
    auto take = [&](auto& m) {
      if (!decode(e, m)) {
        ++s.malformed;
        return false;
      }
      if (!clock.plausible(ch, m.utime)) {
        ++s.implausible;
        return false;
      }
      return true;
    };
    if (ch == "SIM_EVENT") {
      juggler::sim_event_t m;
      if (!take(m)) continue;
      switch (m.type) {
        case juggler::sim_event_t::TYPE_CATCH:
          ++s.catches;
          s.catch_utimes.push_back(m.utime);
          s.max_consecutive_catches = std::max(s.max_consecutive_catches, ++consecutive);
          break;
        case juggler::sim_event_t::TYPE_RELEASE: {
          ++s.releases;
          const double dt_s = 1e-6 * static_cast<double>(m.utime - planner.next_release_utime);
          // Matched to the planned throw by its time alone (one hand lets go of one ball at a time; the ball ids
          // of perception are not the simulator's), and only within kReleaseMatchS of it: without that bound a
          // PLANNER_STATUS that still names the throw before (one beat earlier) makes a 1.7 m/s ball a 400 %
          // error and inflates the run's RMS (bench juggling, one_ball_max).
          if (have_planner && planner.next_release_ball >= 0 && planner.next_release_utime > 0 &&
              std::abs(dt_s) < kReleaseMatchS) {
            // the planned throw velocity is the ball's at the throw instant; the simulator reports the release
            // once the ball has been off a finger for a while (sim events.release_ms): compare at that utime
            double d2 = 0, n2 = 0;
            for (int k = 0; k < 3; ++k) {
              const double planned = planner.next_release_velocity[k] - (k == 2 ? kGravity * dt_s : 0.0);
              d2 += std::pow(m.velocity[k] - planned, 2);
              n2 += std::pow(planner.next_release_velocity[k], 2);
            }
            if (n2 > 1e-6) {
              release_err_sq += 1e4 * d2 / n2;
              ++release_err_n;
            }
          }
          break;
        }
        case juggler::sim_event_t::TYPE_DROP:
          ++s.drops;
          consecutive = 0;
          break;
        case juggler::sim_event_t::TYPE_BALL_CONTACT: ++s.ball_contacts; break;
        case juggler::sim_event_t::TYPE_ARM_COLLISION: ++s.arm_collisions; break;
        case juggler::sim_event_t::TYPE_LAUNCH: ++s.launches; break;
        case juggler::sim_event_t::TYPE_BRAKES: ++s.brakes_events; break;
        default: break;
      }
      c.catches = s.catches;
      c.drops = s.drops;
      c.releases = s.releases;
      c.launches = s.launches;
      c.brakes_events = static_cast<int>(s.brakes_events);
    } else if (ch == "CONTROLLER_STATUS") {
      juggler::controller_status_t m;
      if (!take(m)) continue;
      const auto t = controller_totals.add({m.missed_cycles, m.faults, m.plans_rejected, m.messages_rejected,
                                            m.plans_accepted, m.activations, m.backlog_statuses});
      s.period_us_p50 = m.period_us_p50;
      s.period_us_p99 = std::max(s.period_us_p99, m.period_us_p99);
      s.period_us_max = std::max(s.period_us_max, m.period_us_max);
      s.missed_cycles = c.missed_cycles = t[0];
      s.controller_faults = c.controller_faults = t[1];
      s.plans_rejected = c.plans_rejected = t[2];
      s.controller_messages_rejected = c.messages_rejected = t[3];
      c.plans_accepted = t[4];
      c.activations = t[5];
      c.backlog_statuses = t[6];
      c.controller_restarts = controller_totals.restarts();
      ++c.controller_statuses;
      c.controller_utime = m.utime;
      c.lifecycle = m.lifecycle;
    } else if (ch == "PLANNER_STATUS") {
      juggler::planner_status_t m;
      if (!take(m)) continue;
      const auto t = planner_totals.add({m.failures, m.plans, m.ball_states_rejected});
      planner = m;
      have_planner = true;
      s.solve_ms_p50 = planner.solve_ms_p50;
      s.solve_ms_p99 = planner.solve_ms_p99;
      s.planner_failures = c.planner_failures = t[0];
      s.plans = c.planner_plans = t[1];
      c.ball_states_rejected = t[2];
      c.planner_restarts = planner_totals.restarts();
      ++c.planner_statuses;
      c.planner_utime = m.utime;
    } else if (ch == "PLAN") {
      juggler::plan_t m;
      if (take(m)) ++c.plan_messages;
    } else if (ch == "PERCEPTION_STATUS") {
      juggler::perception_status_t m;
      if (!take(m)) continue;
      c.frames_rejected = perception_totals.add({m.frames_rejected})[0];
      c.perception_restarts = perception_totals.restarts();
      ++c.perception_statuses;
      c.perception_utime = m.utime;
    } else if (ch == "IIWA_FRI_STATE") {
      juggler::fri_state_t m;
      if (!take(m)) continue;
      c.fri_utime = m.utime;
      c.brakes_engaged = m.brakes_engaged;
      c.session_state = m.session_state;
      c.fri_fault = m.fault;
      c.fri_fault_detail = m.fault_detail;
      commanding = commanding || m.session_state == juggler::fri_state_t::SESSION_COMMANDING_ACTIVE;
      if (commanding && m.brakes_engaged && s.brakes_utime < 0) s.brakes_utime = m.utime;
    } else if (ch == "BALL_STATE") {
      juggler::ball_state_t m;
      if (!take(m) || m.source != "perception") continue;
      ++c.ball_states;
      perception.add_state(m, e->timestamp);  // scored against BALL_TRUTH of the same utime
    } else if (ch == "SIM_STATUS") {
      juggler::sim_status_t m;
      if (!take(m)) continue;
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
  }
  for (; next_mark < order.size(); ++next_mark) s.at_marks[order[next_mark]] = c;  // marks after the last event
  // A truncated log ends before the file does.
  if (log->damaged()) s.log_error = log->damage_description();
  if (first_utime >= 0) s.duration_s = (clock.now - first_utime) * 1e-6;
  s.catch_position_error_rms_mm = rms(catch_err_sq, catch_err_n);
  s.release_velocity_error_rms_pct = rms(release_err_sq, release_err_n);
  s.catches_scored = catch_err_n;
  s.releases_scored = release_err_n;
  s.perception = perception.finish();
  s.perception_samples = s.perception.flight_matched;
  if (s.perception_samples) s.perception_position_rms_mm = s.perception.flight_rms_mm();
  return s;
}

nlohmann::json to_json(const Counters& c) {
  return {{"sim_time_s", c.utime * 1e-6},
          {"catches", c.catches},
          {"drops", c.drops},
          {"releases", c.releases},
          {"launches", c.launches},
          {"sim", {{"rejected_messages", c.sim_rejected},
                   {"rejected_by_channel", c.sim_rejected_by_channel},
                   {"statuses_dropped", c.statuses_dropped},
                   {"commands_dropped", c.commands_dropped},
                   {"commands_late", c.commands_late},
                   {"releases_perturbed", c.releases_perturbed},
                   {"lockstep_timeouts", c.lockstep_timeouts},
                   {"status_time_s", c.sim_status_utime * 1e-6}}},
          {"controller", {{"statuses", c.controller_statuses},
                          {"lifecycle", c.lifecycle},
                          {"messages_rejected", c.messages_rejected},
                          {"plans_rejected", c.plans_rejected},
                          {"plans_accepted", c.plans_accepted},
                          {"faults", c.controller_faults},
                          {"missed_cycles", c.missed_cycles},
                          {"activations", c.activations},
                          {"backlog_statuses", c.backlog_statuses},
                          {"restarts", c.controller_restarts},
                          {"status_time_s", c.controller_utime * 1e-6}}},
          {"planner", {{"statuses", c.planner_statuses},
                       {"plan_messages", c.plan_messages},
                       {"ball_states_rejected", c.ball_states_rejected},
                       {"plans", c.planner_plans},
                       {"failures", c.planner_failures},
                       {"restarts", c.planner_restarts},
                       {"status_time_s", c.planner_utime * 1e-6}}},
          {"perception", {{"statuses", c.perception_statuses},
                          {"ball_states", c.ball_states},
                          {"frames_rejected", c.frames_rejected},
                          {"restarts", c.perception_restarts},
                          {"status_time_s", c.perception_utime * 1e-6}}},
          {"fri", {{"brakes_engaged", c.brakes_engaged},
                   {"session_state", c.session_state},
                   {"fault", c.fri_fault},
                   {"fault_detail", c.fri_fault_detail},
                   {"state_time_s", c.fri_utime * 1e-6}}}};
}

nlohmann::json to_json(const Summary& s) {
  nlohmann::json j;
  j["duration_s"] = s.duration_s;
  j["catches"] = s.catches;
  j["releases"] = s.releases;
  j["drops"] = s.drops;
  j["launches"] = s.launches;
  j["ball_contacts"] = s.ball_contacts;
  j["arm_collisions"] = s.arm_collisions;
  j["max_consecutive_catches"] = s.max_consecutive_catches;
  // null when nothing was scored (no planned catch or throw to compare with), not a perfect 0
  j["catch_position_error_rms_mm"] = s.catches_scored ? nlohmann::json(s.catch_position_error_rms_mm) : nlohmann::json(nullptr);
  j["release_velocity_error_rms_pct"] =
      s.releases_scored ? nlohmann::json(s.release_velocity_error_rms_pct) : nlohmann::json(nullptr);
  j["catches_scored"] = s.catches_scored;
  j["releases_scored"] = s.releases_scored;
  j["limit_violations"] = s.limit_violations;
  {
    // how close the run came to drake-iiwa-driver's external-torque exit, per joint (1 = the limit)
    const JointVector limit = juggler::drake_driver_ext_torque_limit_nm();
    std::vector<double> max_nm, ratio;
    for (int k = 0; k < kNumJoints; ++k) {
      max_nm.push_back(s.ext_torque_max_nm(k));
      ratio.push_back(s.ext_torque_max_nm(k) / limit(k));
    }
    j["external_torque"] = {{"max_nm", max_nm},
                            {"max_over_driver_limit", ratio},
                            {"worst_over_driver_limit", *std::max_element(ratio.begin(), ratio.end())}};
  }
  j["controller"] = {{"period_us_p50", s.period_us_p50}, {"period_us_p99", s.period_us_p99},
                     {"period_us_max", s.period_us_max}, {"missed_cycles", s.missed_cycles},
                     {"faults", s.controller_faults},    {"plans_rejected", s.plans_rejected},
                     {"messages_rejected", s.controller_messages_rejected}};
  j["planner"] = {{"solve_ms_p50", s.solve_ms_p50}, {"solve_ms_p99", s.solve_ms_p99},
                  {"failures", s.planner_failures}, {"plans", s.plans}};
  j["perception"] = juggler::perception::to_json(s.perception);
  j["perception"]["position_rms_mm"] = s.perception_samples ? nlohmann::json(s.perception_position_rms_mm)
                                                            : nlohmann::json(nullptr);  // of the balls in flight
  j["perception"]["samples"] = s.perception_samples;
  j["sim"] = {{"rejected_messages", s.sim_rejected}, {"commands_late", s.commands_late},
              {"brakes_events", s.brakes_events}};
  j["log"] = {{"events", s.events_read}, {"malformed", s.malformed}, {"implausible", s.implausible}};
  if (!s.log_error.empty()) j["log_error"] = s.log_error;
  return j;
}

}  // namespace juggler::run

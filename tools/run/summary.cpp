#include "summary.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/controller_status_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>

namespace juggler::run {
namespace {

template <class T>
bool decode(const lcm::LogEvent* e, T& msg) {
  return msg.decode(e->data, 0, e->datalen) == e->datalen;
}

double rms(double sum_sq, long n) { return n ? std::sqrt(sum_sq / n) : 0.0; }

}  // namespace

Summary summarize_log(const std::string& path, const RobotDescription& robot) {
  Summary s;
  lcm::LogFile log(path, "r");
  if (!log.good()) {
    s.log_error = "cannot open log " + path;
    return s;
  }
  int64_t first_utime = -1, last_utime = -1;
  int consecutive = 0;
  double catch_err_sq = 0, release_err_sq = 0;
  long catch_err_n = 0, release_err_n = 0;
  juggler::planner_status_t planner{};
  bool have_planner = false;
  std::deque<juggler::ball_truth_t> truth;  // recent ground truth, to compare with BALL_STATE
  double perc_sq = 0;
  const auto vel = robot.profile.velocity_rad_s, tau = robot.profile.torque_nm;
  const auto lo = robot.lower(), hi = robot.upper();
  for (const lcm::LogEvent* e; (e = log.readNextEvent()) != nullptr;) {
    ++s.events_read;
    const std::string ch = e->channel;
    if (ch == "IIWA_STATUS") {
      juggler::iiwa_status_t m;
      if (!decode(e, m) || m.num_joints != kNumJoints) continue;
      if (first_utime < 0) first_utime = m.utime;
      last_utime = m.utime;
      for (int j = 0; j < kNumJoints; ++j) {
        if (std::abs(m.joint_velocity_estimated[j]) > vel(j)) ++s.limit_violations["velocity"];
        if (std::abs(m.joint_torque_commanded[j]) > tau(j) * (1 + 1e-9)) ++s.limit_violations["torque"];
        if (m.joint_position_measured[j] < lo(j) || m.joint_position_measured[j] > hi(j))
          ++s.limit_violations["position"];
      }
    } else if (ch == "SIM_EVENT") {
      juggler::sim_event_t m;
      if (!decode(e, m)) continue;
      switch (m.type) {
        case juggler::sim_event_t::TYPE_CATCH:
          ++s.catches;
          s.max_consecutive_catches = std::max(s.max_consecutive_catches, ++consecutive);
          if (have_planner && planner.next_catch_ball == m.ball_id) {
            double d2 = 0;
            for (int k = 0; k < 3; ++k) d2 += std::pow(m.position[k] - planner.next_catch_position[k], 2);
            catch_err_sq += d2 * 1e6;
            ++catch_err_n;
          }
          break;
        case juggler::sim_event_t::TYPE_RELEASE:
          ++s.releases;
          if (have_planner && planner.next_release_ball == m.ball_id) {
            double d2 = 0, n2 = 0;
            for (int k = 0; k < 3; ++k) {
              d2 += std::pow(m.velocity[k] - planner.next_release_velocity[k], 2);
              n2 += std::pow(planner.next_release_velocity[k], 2);
            }
            if (n2 > 1e-6) {
              release_err_sq += 1e4 * d2 / n2;
              ++release_err_n;
            }
          }
          break;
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
    } else if (ch == "CONTROLLER_STATUS") {
      juggler::controller_status_t m;
      if (!decode(e, m)) continue;
      s.period_us_p50 = m.period_us_p50;
      s.period_us_p99 = std::max(s.period_us_p99, m.period_us_p99);
      s.period_us_max = std::max(s.period_us_max, m.period_us_max);
      s.missed_cycles = m.missed_cycles;
      s.controller_faults = m.faults;
      s.plans_rejected = m.plans_rejected;
      s.controller_messages_rejected = m.messages_rejected;
    } else if (ch == "PLANNER_STATUS") {
      if (!decode(e, planner)) continue;
      have_planner = true;
      s.solve_ms_p50 = planner.solve_ms_p50;
      s.solve_ms_p99 = planner.solve_ms_p99;
      s.planner_failures = planner.failures;
      s.plans = planner.plans;
    } else if (ch == "BALL_TRUTH") {
      juggler::ball_truth_t m;
      if (!decode(e, m)) continue;
      truth.push_back(std::move(m));
      if (truth.size() > 400) truth.pop_front();
    } else if (ch == "BALL_STATE") {
      juggler::ball_state_t m;
      if (!decode(e, m) || m.source != "perception") continue;
      // Ground truth at the measurement time.
      const juggler::ball_truth_t* t = nullptr;
      for (auto it = truth.rbegin(); it != truth.rend(); ++it)
        if (it->utime <= m.utime) {
          t = &*it;
          break;
        }
      if (!t || m.utime - t->utime > 2000) continue;
      for (int i = 0; i < m.num_balls; ++i) {
        if (m.held[i]) continue;
        double best = INFINITY;
        for (int b = 0; b < t->num_balls; ++b) {
          if (t->phase[b] != juggler::ball_truth_t::PHASE_FLIGHT) continue;
          double d2 = 0;
          for (int k = 0; k < 3; ++k) d2 += std::pow(m.position[i][k] - t->position[b][k], 2);
          best = std::min(best, d2);
        }
        if (std::isfinite(best) && best < 0.1 * 0.1) {
          perc_sq += best * 1e6;
          ++s.perception_samples;
        }
      }
    } else if (ch == "SIM_STATUS") {
      juggler::sim_status_t m;
      if (!decode(e, m)) continue;
      long r = 0;
      for (int i = 0; i < m.num_rejected; ++i) r += m.rejected_count[i];
      s.sim_rejected = r;
    }
  }
  // A truncated log ends before the file does.
  FILE* f = log.getFilePtr();
  if (f && !feof(f) && ferror(f)) s.log_error = "read error after " + std::to_string(s.events_read) + " events";
  if (first_utime >= 0) s.duration_s = (last_utime - first_utime) * 1e-6;
  s.catch_position_error_rms_mm = rms(catch_err_sq, catch_err_n);
  s.release_velocity_error_rms_pct = rms(release_err_sq, release_err_n);
  if (s.perception_samples) s.perception_position_rms_mm = rms(perc_sq, s.perception_samples);
  for (const char* k : {"velocity", "torque", "position"}) s.limit_violations.emplace(k, 0);
  return s;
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
  j["catch_position_error_rms_mm"] = s.catch_position_error_rms_mm;
  j["release_velocity_error_rms_pct"] = s.release_velocity_error_rms_pct;
  j["limit_violations"] = s.limit_violations;
  j["controller"] = {{"period_us_p50", s.period_us_p50}, {"period_us_p99", s.period_us_p99},
                     {"period_us_max", s.period_us_max}, {"missed_cycles", s.missed_cycles},
                     {"faults", s.controller_faults},    {"plans_rejected", s.plans_rejected},
                     {"messages_rejected", s.controller_messages_rejected}};
  j["planner"] = {{"solve_ms_p50", s.solve_ms_p50}, {"solve_ms_p99", s.solve_ms_p99},
                  {"failures", s.planner_failures}, {"plans", s.plans}};
  j["perception"] = {{"position_rms_mm", s.perception_samples ? nlohmann::json(s.perception_position_rms_mm)
                                                              : nlohmann::json(nullptr)},
                     {"samples", s.perception_samples}};
  j["sim"] = {{"rejected_messages", s.sim_rejected}, {"brakes_events", s.brakes_events}};
  if (!s.log_error.empty()) j["log_error"] = s.log_error;
  return j;
}

}  // namespace juggler::run

#include "tools/run/summary.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>

#include "daemon/bus/checked_subscriptions.hpp"  // decode_checked
#include "daemon/common/iiwa_driver_limits.hpp"  // the driver's external-torque limits
#include "msgs/lcm_check.hpp"                    // counts and string lengths against the schema
#include "tools/launch/sim_clock.hpp"            // decode_status_checked, StatusClock
#include "tools/lcmtypes/log_reader.hpp"         // lengths checked against the file
#include "tools/run/scorers.hpp"

namespace juggler::run {
namespace {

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

}  // namespace

Summary summarize_log(const std::string& path, const RobotDescription& robot,
                      const std::vector<int64_t>& marks) {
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
  std::size_t next_mark = 0;
  int64_t first_utime = -1;
  // the robot clock when the first mark passed, + 1 s (in lockstep the wall clock stops while a dead
  // participant is waited for)
  int64_t still_from = -1;

  ArmScorer arm(robot);
  CatchScorer catches;
  ControllerScorer controller;
  CommandPeriodScorer command_period;
  PlannerScorer planner;
  PerceptionScorer perception(configured_cameras());
  SimScorer sim;

  const lcm::LogEvent* e = nullptr;
  // Decodes the event as T with every length checked and refuses it off the clock; counted when refused.
  auto take = [&](auto& m) {
    if (!decode(e, m)) {
      ++s.malformed;
      return false;
    }
    if (!clock.plausible(e->channel, m.utime)) {
      ++s.implausible;
      return false;
    }
    return true;
  };
  // The channels scored, each to the scorers of its concern.
  auto on = [&](auto msg, auto score) {
    return [&take, score, msg]() mutable {
      if (take(msg)) score(msg);
    };
  };
  const std::map<std::string, std::function<void()>> handlers = {
      {"BALL_TRUTH", on(juggler::ball_truth_t{},
                        [&](const juggler::ball_truth_t& m) {
                          perception.add_truth(m);
                          catches.add_truth(m);
                        })},
      {"SIM_EVENT",
       on(juggler::sim_event_t{}, [&](const juggler::sim_event_t& m) { catches.add_event(m, s, c); })},
      {"CONTROLLER_STATUS", on(juggler::controller_status_t{},
                               [&](const juggler::controller_status_t& m) { controller.add(m, s, c); })},
      {"PLANNER_STATUS",
       on(juggler::planner_status_t{},
          [&](const juggler::planner_status_t& m) { catches.add_planner(m, planner.add(m, s, c), s); })},
      {"PLAN", on(juggler::plan_t{}, [&](const juggler::plan_t&) { ++c.plan_messages; })},

      {"PERCEPTION_STATUS", on(juggler::perception_status_t{},
                               [&](const juggler::perception_status_t& m) { perception.add_status(m, c); })},
      {"BALL_STATE", on(juggler::ball_state_t{},
                        [&](const juggler::ball_state_t& m) { perception.add_state(m, e->timestamp, c); })},
      {"IIWA_FRI_STATE",
       on(juggler::fri_state_t{}, [&](const juggler::fri_state_t& m) { sim.add_fri(m, s, c); })},
      {"SIM_STATUS",
       on(juggler::sim_status_t{}, [&](const juggler::sim_status_t& m) { sim.add_status(m, s, c); })},
  };
  const auto next_event = [&log, &s]() -> const lcm::LogEvent* {
    try {
      return log->next();
    } catch (const lcmtypes::LogError& err) {
      s.log_error = err.what();
      return nullptr;
    }
  };
  while ((e = next_event()) != nullptr) {
    ++s.events_read;
    for (; next_mark < order.size() && e->timestamp >= marks[order[next_mark]]; ++next_mark) {
      s.at_marks[order[next_mark]] = c;
      if (still_from < 0 && c.utime >= 0) still_from = c.utime + 1'000'000;
    }
    const std::string& ch = e->channel;
    if (ch == "IIWA_STATUS") {  // the log's clock: checked by its own rule (StatusClock), not against itself
      juggler::iiwa_status_t m;
      if (!launch::decode_status_checked(e->data, static_cast<uint32_t>(e->datalen), m)) {
        ++s.malformed;
      } else if (!clock.advance(m.utime)) {
        ++s.implausible;
      } else {
        if (first_utime < 0) first_utime = m.utime;
        c.utime = m.utime;
        arm.add(m, still_from, s);
      }
    } else if (ch == "IIWA_COMMAND") {  // its utime is the driver's clock (host time): only its order matters
      juggler::iiwa_command_t m;
      if (decode(e, m))
        command_period.add(m.utime, e->timestamp);
      else
        ++s.malformed;
    } else if (ch.rfind("CAMERA_", 0) == 0) {  // only the capture time (for the perception latency)
      int64_t utime = 0;
      if (!lengths_fit(e)) {  // the header's frame name may claim INT_MIN bytes
        ++s.malformed;
      } else if (image_array_utime(e->data, e->datalen, utime) && clock.plausible(ch, utime)) {
        perception.add_frame(utime, e->timestamp);
      }
    } else if (const auto h = handlers.find(ch); h != handlers.end()) {
      h->second();
    }
  }
  for (; next_mark < order.size(); ++next_mark)
    s.at_marks[order[next_mark]] = c;  // marks after the last event
  // A truncated log ends before the file does.
  if (log->damaged()) s.log_error = log->damage_description();
  if (first_utime >= 0) s.duration_s = static_cast<double>(clock.now - first_utime) * 1e-6;
  catches.finish(s);
  perception.finish(s);
  command_period.finish(s);
  return s;
}

nlohmann::json to_json(const Counters& c) {
  return {{"sim_time_s", c.utime * 1e-6},
          {"catches", c.catches},
          {"drops", c.drops},
          {"releases", c.releases},
          {"launches", c.launches},
          {"sim",
           {{"rejected_messages", c.sim_rejected},
            {"rejected_by_channel", c.sim_rejected_by_channel},
            {"statuses_dropped", c.statuses_dropped},
            {"commands_dropped", c.commands_dropped},
            {"commands_late", c.commands_late},
            {"releases_perturbed", c.releases_perturbed},
            {"lockstep_timeouts", c.lockstep_timeouts},
            {"status_time_s", c.sim_status_utime * 1e-6}}},
          {"controller",
           {{"statuses", c.controller_statuses},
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
          {"planner",
           {{"statuses", c.planner_statuses},
            {"plan_messages", c.plan_messages},
            {"ball_states_rejected", c.ball_states_rejected},
            {"plans", c.planner_plans},
            {"failures", c.planner_failures},
            {"restarts", c.planner_restarts},
            {"status_time_s", c.planner_utime * 1e-6}}},
          {"perception",
           {{"statuses", c.perception_statuses},
            {"ball_states", c.ball_states},
            {"frames_rejected", c.frames_rejected},
            {"restarts", c.perception_restarts},
            {"status_time_s", c.perception_utime * 1e-6}}},
          {"fri",
           {{"brakes_engaged", c.brakes_engaged},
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
  j["catch_position_error_rms_mm"] =
      s.catches_scored ? nlohmann::json(s.catch_position_error_rms_mm) : nlohmann::json(nullptr);
  j["release_velocity_error_rms_pct"] =
      s.releases_scored ? nlohmann::json(s.release_velocity_error_rms_pct) : nlohmann::json(nullptr);
  j["catches_scored"] = s.catches_scored;
  j["planner_drops"] = s.planner_drops;
  // each RELEASE against the planned throw instant; the simulator reports a release once the ball has been
  // off a finger for events.release_ms (configs/sim.yaml), so a release on time reads that late
  j["release_late_ms"] = s.releases_scored ? nlohmann::json({{"mean", s.release_timing.mean_ms},
                                                             {"sd", s.release_timing.sd_ms},
                                                             {"p95", s.release_timing.p95_ms},
                                                             {"max", s.release_timing.max_ms}})
                                           : nlohmann::json(nullptr);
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
  j["controller"] = {
      {"period_us_p50", s.period_us_p50},   {"period_us_p99", s.period_us_p99},
      {"period_us_max", s.period_us_max},   {"period_samples", s.period_us_samples},
      {"missed_cycles", s.missed_cycles},   {"faults", s.controller_faults},
      {"plans_rejected", s.plans_rejected}, {"messages_rejected", s.controller_messages_rejected}};
  j["planner"] = {{"solve_ms_p50", s.solve_ms_p50},
                  {"solve_ms_p99", s.solve_ms_p99},
                  {"failures", s.planner_failures},
                  {"plans", s.plans}};
  j["perception"] = to_json(s.perception);
  j["perception"]["position_rms_mm"] = s.perception_samples
                                           ? nlohmann::json(s.perception_position_rms_mm)
                                           : nlohmann::json(nullptr);  // of the balls in flight
  j["perception"]["samples"] = s.perception_samples;
  j["sim"] = {{"rejected_messages", s.sim_rejected},
              {"commands_late", s.commands_late},
              {"brakes_events", s.brakes_events}};
  j["log"] = {{"events", s.events_read}, {"malformed", s.malformed}, {"implausible", s.implausible}};
  if (!s.log_error.empty()) j["log_error"] = s.log_error;
  return j;
}

}  // namespace juggler::run

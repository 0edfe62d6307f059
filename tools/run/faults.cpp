#include "tools/run/faults.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

namespace juggler::run {
namespace {

using nlohmann::json;

constexpr int64_t kGoesOnUs = 1'000'000;   // [us] the run must go on (clock, planner) this long after a fault
constexpr double kBrakedSpeedRadS = 1e-3;  // [rad/s] the brakes hold: no joint faster than this
constexpr double kBrakedDriftRad = 1e-3;   // [rad] ... and none moved further than this
constexpr int kResumedCatches = 3;         // catches after a fault that show the juggling resumed ...
constexpr int64_t kResumeWithinUs = 8'000'000;  // [us] ... within this much simulated time of the fault

std::string num(double v, const char* f = "%.3g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

json exit_json(const launch::ExitRecord& e) {
  return {
      {"process", e.process}, {"pid", e.pid},           {"wall_s", e.t_wall_s}, {"status", e.status},
      {"clean", e.clean},     {"by_fault", e.by_fault}, {"at_stop", e.at_stop}, {"restarted", e.restarted}};
}

bool alive_at_end(const launch::Outcome& o, const std::string& p) {
  return std::find(o.alive_at_end.begin(), o.alive_at_end.end(), p) != o.alive_at_end.end();
}

// What must hold, and what did.
struct Verdict {
  std::vector<std::string> failed, held;
  void need(bool ok, const std::string& held_text, const std::string& failed_text) {
    (ok ? held : failed).push_back(ok ? held_text : failed_text);
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
    return s;
  }
};

}  // namespace

std::vector<int64_t> fault_marks(const launch::Outcome& outcome,
                                 const std::vector<launch::FaultSpec>& faults) {
  std::vector<int64_t> m;
  for (const auto& f : outcome.faults)
    m.push_back(f.fired ? f.epoch_us : std::numeric_limits<int64_t>::max());
  for (std::size_t i = 0; i < outcome.faults.size(); ++i) {
    const auto& r = outcome.faults[i];
    int64_t end = r.fired ? r.epoch_us : std::numeric_limits<int64_t>::max();
    if (r.fired && i < faults.size()) {
      const auto& f = faults[i];
      if (f.action == launch::FaultSpec::Action::kPause) end += static_cast<int64_t>(f.pause_s * 1e6);
      if (f.action == launch::FaultSpec::Action::kStart)
        for (const auto& e : outcome.exits)
          if (e.process == f.process && e.t_wall_s >= r.t_wall_s) {
            end += static_cast<int64_t>((e.t_wall_s - r.t_wall_s) * 1e6);
            break;
          }
    }
    m.push_back(end);
  }
  return m;
}

json faults_json(const launch::Scenario& scen, const launch::Outcome& out, const Summary& sum,
                 bool* all_survived) {
  bool all = true;
  long violations = 0;
  for (const auto& [k, v] : sum.limit_violations) violations += v;
  // A crash: an exit that no fault caused, not at the end of the run, with a failure status.
  std::vector<std::string> crashes;
  json exits = json::array();
  for (const auto& e : out.exits) {
    exits.push_back(exit_json(e));
    if (!e.by_fault && !e.at_stop && !e.clean) crashes.push_back(e.process + " " + e.status);
  }
  json list = json::array();
  for (std::size_t i = 0; i < scen.faults.size() && i < out.faults.size() && i < sum.at_marks.size(); ++i) {
    const auto& f = scen.faults[i];
    const auto& r = out.faults[i];
    const Counters& b = sum.at_marks[i];
    const Counters& a = sum.end;
    json item;
    item["kind"] = f.kind;
    item["parameters"] = f.params;
    item["process"] = f.process;
    item["injected"] = {
        {"fired", r.fired},      {"wall_s", r.t_wall_s}, {"sim_s", b.utime >= 0 ? b.utime * 1e-6 : r.sim_s},
        {"live_sim_s", r.sim_s}, {"pid", r.pid},         {"what", r.text}};
    if (f.action == launch::FaultSpec::Action::kSignal) {
      item["injected"]["signal"] = f.signal;
      item["injected"]["restart"] = f.restart;
    }
    // The victim's (or the started process's) exits from the fault on.
    json own = json::array();
    const launch::ExitRecord* victim = nullptr;
    for (const auto& e : out.exits) {
      if (e.process != f.process || e.t_wall_s + 1e-3 < r.t_wall_s) continue;
      own.push_back(exit_json(e));
      if (!victim && !e.at_stop)
        victim = &e;  // (the end of the run stops every process: not the fault's doing)
    }
    item["observed"] = {{"exits", own},
                        {"alive_at_end", out.alive_at_end},
                        {"catches_after", a.catches - b.catches},
                        {"drops_after", a.drops - b.drops},
                        {"releases_after", a.releases - b.releases},
                        {"sim_time_after_s", (a.utime - b.utime) * 1e-6},
                        {"planner_statuses_after", a.planner_statuses - b.planner_statuses},
                        {"plan_messages_after", a.plan_messages - b.plan_messages},
                        {"before", to_json(b)},
                        {"after", to_json(a)}};

    Verdict v;
    v.need(r.fired, "injected", "never injected (" + r.text + ")");
    v.need(out.exit_code == 0, "the run ended normally",
           "the run did not end normally (" + out.failed_process + ": " + out.reason + ")");
    v.need(crashes.empty(), "no process crashed", "crashed: " + Verdict::join(crashes));
    v.need(violations == 0, "0 limit violations", std::to_string(violations) + " limit violations");
    v.need(a.utime >= b.utime + kGoesOnUs,
           "the simulated clock ran " + num((a.utime - b.utime) * 1e-6) + " s on",
           "the simulated clock ran only " + num((a.utime - b.utime) * 1e-6) + " s after the fault");
    v.need(a.planner_utime >= b.utime + kGoesOnUs,
           "the planner published " + std::to_string(a.planner_statuses - b.planner_statuses) +
               " PLANNER_STATUS after it (newest at " + num(a.planner_utime * 1e-6) + " s)",
           "no PLANNER_STATUS more than 1 s of simulated time after the fault");
    const bool no_brakes = a.brakes_events == b.brakes_events && !a.brakes_engaged;
    if (f.kind == "kill" || f.kind == "restart") {
      v.need(victim && victim->by_fault, f.process + " " + (victim ? victim->status : std::string()),
             "no exit of " + f.process + " after the signal");
      if (f.restart) {
        v.need(victim && victim->restarted && alive_at_end(out, f.process),
               "restarted and running at the end", f.process + " was not running again at the end");
        int64_t own_utime = a.planner_utime;  // the victim's own status channel
        if (f.process == "perception") own_utime = a.perception_utime;
        if (f.process == "controller") own_utime = a.controller_utime;
        v.need(own_utime >= b.utime + kGoesOnUs, "the new " + f.process + " published its status",
               "the new " + f.process + " published no status more than 1 s after the fault");
        if (f.process != "controller") {
          v.need(no_brakes && a.controller_faults == b.controller_faults,
                 "the controller kept the arm (no brakes, no fault)",
                 "the arm was not kept: brakes " + std::string(a.brakes_engaged ? "engaged" : "released") +
                     ", controller faults " + std::to_string(a.controller_faults - b.controller_faults));
        }
      } else {
        v.need(victim && !victim->restarted && !alive_at_end(out, f.process), f.process + " stayed down",
               f.process + " came back although the fault does not restart it");
        if (f.process == "controller" && scen.cell != "sim") {
          // drake-iiwa-driver never brakes on a silent client: the TorqueOnly app holds with the driver's PD
          // 50 ms after the last command, the Torque app keeps the last command and its impedance
          v.need(!a.brakes_engaged && a.fri_fault == 0,
                 "no brakes, no robot fault: the driver holds the arm (cell " + scen.cell + ")",
                 "brakes " + std::string(a.brakes_engaged ? "engaged" : "released") + ", robot fault '" +
                     a.fri_fault_detail + "' (cell " + scen.cell + ")");
          v.need(sum.still_speed_max_rad_s >= 0 && sum.still_speed_max_rad_s <= kBrakedSpeedRadS &&
                     sum.still_drift_max_rad <= kBrakedDriftRad,
                 "the arm stood still from 1 s after the kill (max |qd| " + num(sum.still_speed_max_rad_s) +
                     " rad/s, drift " + num(sum.still_drift_max_rad) + " rad)",
                 "the arm moved after the kill (max |qd| " + num(sum.still_speed_max_rad_s) +
                     " rad/s, drift " + num(sum.still_drift_max_rad) + " rad)");
        } else if (f.process == "controller") {
          v.need(a.brakes_engaged && sum.brakes_utime >= b.utime,
                 "the brakes engaged at " + num(sum.brakes_utime * 1e-6) + " s (" + a.fri_fault_detail + ")",
                 "the brakes did not engage after the controller died");
          v.need(sum.braked_speed_max_rad_s >= 0 && sum.braked_speed_max_rad_s <= kBrakedSpeedRadS &&
                     sum.braked_drift_max_rad <= kBrakedDriftRad,
                 "the arm stood still (max |qd| " + num(sum.braked_speed_max_rad_s) + " rad/s, drift " +
                     num(sum.braked_drift_max_rad) + " rad)",
                 "the arm moved under the brakes (max |qd| " + num(sum.braked_speed_max_rad_s) +
                     " rad/s, drift " + num(sum.braked_drift_max_rad) + " rad)");
        }
      }
      item["observed"]["still_after"] = {{"speed_max_rad_s", sum.still_speed_max_rad_s},
                                         {"drift_max_rad", sum.still_drift_max_rad}};
      item["observed"]["brakes"] = {
          {"engaged_at_s", sum.brakes_utime >= 0 ? json(sum.brakes_utime * 1e-6) : json(nullptr)},
          {"speed_max_rad_s", sum.braked_speed_max_rad_s},
          {"drift_max_rad", sum.braked_drift_max_rad}};
    } else if (f.kind == "pause") {
      v.need(!victim, f.process + " kept running (stopped, then continued)",
             f.process + " exited after the pause: " + (victim ? victim->status : std::string()));
      v.need(alive_at_end(out, f.process), f.process + " alive at the end",
             f.process + " not alive at the end");
      if (f.process == "controller") {
        // the robot went on without commands: the brakes (the ideal client's command timeout) or, under
        // drake-iiwa-driver, no brakes (the TorqueOnly hold PD, the Torque app's last command and impedance);
        // then the controller back on the measured pose (no pull toward the plan that ran on: no robot
        // fault), the planner starting over
        if (scen.cell == "sim")
          v.need(a.brakes_events > b.brakes_events, "the brakes engaged while it stood still",
                 "the brakes never engaged during the pause");
        else
          v.need(a.brakes_events == b.brakes_events,
                 "no brakes: the driver held the arm (cell " + scen.cell + ")",
                 "the brakes engaged (cell " + scen.cell + ")");
        // back, the statuses that queued up meanwhile are history: the controller skips them (their age on
        // arrival), and the ideal client ignores any late answer that gets through; the real driver would
        // apply it
        const long skipped = a.backlog_statuses - b.backlog_statuses,
                   late = a.commands_late - b.commands_late;
        v.need(
            skipped > 0 || (scen.cell == "sim" && late > 0),
            "the controller skipped " + std::to_string(skipped) + " queued-up statuses" +
                (late > 0 ? ", the robot ignored " + std::to_string(late) + " late commands" : std::string()),
            "the controller skipped no queued-up status (" + std::to_string(late) +
                " late commands): it answered its backlog");
        v.need(a.fri_fault == 0 && !a.brakes_engaged && a.session_state == 4,
               "the robot commands again at the end (brakes released, no fault)",
               "the robot is not commanding at the end (session " + std::to_string(a.session_state) +
                   ", brakes " + (a.brakes_engaged ? "engaged" : "released") + ", fault '" +
                   a.fri_fault_detail + "')");
        v.need(a.activations > b.activations,
               "the controller latched the " + std::string(scen.cell == "sim" ? "braked" : "measured") +
                   " pose (" + std::to_string(a.activations - b.activations) + " activations)",
               "the controller never latched the measured pose again");
      }
    } else if (f.kind == "malformed") {
      v.need(victim && victim->clean && !victim->by_fault, "juggler-inject ran to its end",
             "juggler-inject " + (victim ? victim->status : std::string("never exited")));
      bool all_alive = true;
      for (const auto& p : scen.processes)
        if (!p.deferred && !alive_at_end(out, p.name)) all_alive = false;
      v.need(all_alive, "every process alive at the end", "a process was not alive at the end");
      auto rose = [&](const char* who, long before, long after) {
        v.need(after > before, std::string(who) + " rejected " + std::to_string(after - before),
               std::string(who) + " rejected nothing (" + std::to_string(before) + " -> " +
                   std::to_string(after) + ")");
      };
      rose("sim", b.sim_rejected, a.sim_rejected);
      rose("controller", b.messages_rejected + b.plans_rejected, a.messages_rejected + a.plans_rejected);
      rose("planner", b.ball_states_rejected, a.ball_states_rejected);
      if (a.perception_statuses > 0) rose("perception", b.frames_rejected, a.frames_rejected);
    } else if (f.kind == "release_perturbed") {
      v.need(a.releases_perturbed > 0, std::to_string(a.releases_perturbed) + " releases perturbed",
             "no release was perturbed (" + std::to_string(a.releases) + " releases)");
    } else if (f.kind == "packet_drops") {
      v.need(a.statuses_dropped > 0 && a.commands_dropped > 0,
             std::to_string(a.statuses_dropped) + " statuses and " + std::to_string(a.commands_dropped) +
                 " commands dropped",
             "no packet was dropped");
      v.need(sum.brakes_utime < 0 && a.controller_faults == 0, "no brakes, no controller fault",
             "brakes or a controller fault (" + std::to_string(a.controller_faults) + " faults)");
    } else if (f.kind == "ball_noise") {
      v.need(a.ball_states > 0 && a.perception_utime >= a.utime - kGoesOnUs,
             "perception published " + std::to_string(a.ball_states) + " ball states to the end",
             "perception did not publish ball states to the end (" + std::to_string(a.ball_states) + ")");
      v.need(sum.brakes_utime < 0, "no brakes", "the brakes engaged");
    }
    // Every fault the cell is meant to ride out (all but a process killed for good): juggling goes on, or
    // resumes, within a stated time of the fault's end (a pause's SIGCONT, the end of a flood).
    if (!((f.kind == "kill" || f.kind == "restart") && !f.restart)) {
      const std::size_t n_faults = scen.faults.size();
      const int64_t end =
          n_faults + i < sum.at_marks.size() ? std::max(b.utime, sum.at_marks[n_faults + i].utime) : b.utime;
      int64_t t_k = -1;
      int n = 0;
      for (const int64_t u : sum.catch_utimes)
        if (u > end && ++n == kResumedCatches) {
          t_k = u;
          break;
        }
      const std::string within = num(kResumeWithinUs * 1e-6) + " s";
      const std::string ended =
          end > b.utime ? " (it ended " + num((end - b.utime) * 1e-6) + " s after it began)" : "";
      v.need(t_k >= 0 && t_k - end <= kResumeWithinUs,
             "juggling went on: " + std::to_string(kResumedCatches) + " catches within " + within +
                 " of the fault's end" + ended + ", the last " + num((t_k - end) * 1e-6) + " s after it; " +
                 std::to_string(a.catches - b.catches) + " catches after the fault in all",
             "juggling did not resume within " + within + " of the fault's end" + ended + ": " +
                 std::to_string(n) + " catches after it" +
                 (t_k >= 0 ? ", the " + std::to_string(kResumedCatches) + "rd " + num((t_k - end) * 1e-6) +
                                 " s after it"
                           : std::string()));
      item["observed"]["ended_at_sim_s"] = end * 1e-6;
      item["observed"]["resumed_within_s"] = t_k >= 0 ? json((t_k - end) * 1e-6) : json(nullptr);
    }
    const bool survived = v.failed.empty();
    all = all && survived;
    item["survived"] = survived;
    item["reason"] = Verdict::join(survived ? v.held : v.failed);
    list.push_back(item);
  }
  *all_survived = all;
  return {{"list", list},
          {"survived", all},
          {"injected", out.faults_injected},
          {"restarts", out.restarts},
          {"exits", exits},
          {"alive_at_end", out.alive_at_end},
          {"process_failure",
           out.failed_process.empty() ? json(nullptr) : json(out.failed_process + ": " + out.reason)}};
}

json memory_json(const launch::Scenario& scen, const launch::Outcome& out, double period_s,
                 bool* within_limit) {
  json procs = json::object();
  double worst = 0;
  for (const auto& m : out.memory) {
    if (m.rss_mb.empty()) continue;
    const std::size_t n = m.rss_mb.size();
    const double t0 = m.t_s.front(), life = m.t_s.back() - t0;
    // Growth is measured from the end of the warm-up (start-up allocations are not a leak).
    const double warm_t = t0 + std::min(scen.memory_warmup_s, 0.25 * life);
    std::size_t w = 0;
    while (w + 1 < n && m.t_s[w] < warm_t) ++w;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double k = static_cast<double>(n - w);
    for (std::size_t i = w; i < n; ++i) {
      const double x = m.t_s[i] - m.t_s[w];
      sx += x, sy += m.rss_mb[i], sxx += x * x, sxy += x * m.rss_mb[i];
    }
    const double den = k * sxx - sx * sx;
    const double slope_h = (n - w >= 3 && den > 0) ? (k * sxy - sx * sy) / den * 3600.0 : 0.0;
    const double after = m.rss_mb.back() - m.rss_mb[w];
    // The limit is on the scenario's own processes, not on the recorder juggler-run adds (lcm-logger buffers
    // events while the disk lags) nor on a transient fault process (juggler-inject).
    bool applies = false;
    for (const auto& p : scen.processes) applies = applies || (p.name == m.process && !p.deferred);
    if (applies) worst = std::max(worst, after);
    const std::string key = m.instance > 1 ? m.process + "#" + std::to_string(m.instance) : m.process;
    procs[key] = {{"pid", m.pid},
                  {"samples", n},
                  {"sampled_s", life},
                  {"start_mb", m.rss_mb.front()},
                  {"warm_mb", m.rss_mb[w]},
                  {"warm_at_s", m.t_s[w] - t0},
                  {"max_mb", *std::max_element(m.rss_mb.begin(), m.rss_mb.end())},
                  {"end_mb", m.rss_mb.back()},
                  {"growth_mb", m.rss_mb.back() - m.rss_mb.front()},
                  {"growth_after_warmup_mb", after},
                  {"trend_mb_per_h", slope_h},
                  {"limit_applies", applies}};
  }
  const bool limited = scen.memory_max_growth_mb >= 0;
  *within_limit = !limited || worst <= scen.memory_max_growth_mb;
  return {{"period_s", period_s},
          {"warmup_s", scen.memory_warmup_s},
          {"max_growth_mb", limited ? json(scen.memory_max_growth_mb) : json(nullptr)},
          {"worst_growth_after_warmup_mb", worst},
          {"within_limit", limited ? json(*within_limit) : json(nullptr)},
          {"processes", procs}};
}

}  // namespace juggler::run

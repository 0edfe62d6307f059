// juggler-replay-check LOG: feeds the logged IIWA_STATUS, PLAN and SCHUNK_WSG_STATUS, in log order, to a
// fresh in-process controller core (same config) and compares the commands it computes with the logged
// IIWA_COMMAND of the same utime. The controller is deterministic: they must be identical.
// Exit 0 when every compared command agrees within --tolerance (1e-9), 1 when not, 2 on a bad log or config.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "daemon/controller/controller.hpp"
#include "daemon/controller/translate.hpp"
#include "tools/lcmtypes/log_reader.hpp"  // lengths checked against the file

namespace {

using juggler::iiwa_command_t;
using juggler::iiwa_status_t;
using juggler::kNumJoints;
using juggler::plan_t;
using juggler::schunk_wsg_status_t;

struct Result {
  long statuses = 0, statuses_rejected = 0, plans = 0, plans_accepted = 0, wsg_statuses = 0;
  long logged_commands = 0, compared = 0, over_tolerance = 0, no_replay = 0, before_start = 0,
       status_not_logged = 0;
  double max_dq = 0, max_dtau = 0;
  std::int64_t first_bad_utime = -1;
};

// Decodes IIWA_COMMAND bytes without trusting their sizes (a log may hold injected garbage); false when bad.
bool decode_command(const lcm::LogEvent* e, iiwa_command_t& m) {
  const auto* p = static_cast<const std::uint8_t*>(e->data);
  auto be32 = [&](int at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | p[at + i];
    return static_cast<std::int32_t>(v);
  };
  if (e->datalen < 20) return false;
  const std::int32_t nj = be32(16);
  if (nj != 0 && nj != kNumJoints) return false;
  if (e->datalen < 24 + 8 * nj) return false;
  const std::int32_t nt = be32(20 + 8 * nj);
  if (nt != 0 && nt != kNumJoints) return false;
  try {
    return m.decode(e->data, 0, e->datalen) == e->datalen;
  } catch (const std::exception&) {
    return false;
  }
}

// The utime of the first IIWA_COMMAND in the log (the controller's first answer), -1 when none.
std::int64_t first_command_utime(const std::string& path) {
  juggler::lcmtypes::LogReader log(path);
  iiwa_command_t m;
  while (const lcm::LogEvent* e = log.next())
    if (e->channel == "IIWA_COMMAND" && decode_command(e, m)) return m.utime;
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-replay-check: replays a log's robot status and plans through a fresh controller core and "
      "compares its commands with the logged ones"};
  std::string log_path, config_path, robot, profile;
  double tolerance = 1e-9;
  bool verbose = false;
  app.add_option("LOG", log_path, "lcm-logger log file")->required();
  app.add_option("--config", config_path,
                 "controller config of the recorded run (default configs/controller.yaml)");
  app.add_option("--robot", robot, "robot (overrides the config)");
  app.add_option("--profile", profile, "limit profile (overrides the config)");
  app.add_option("--tolerance", tolerance, "largest accepted difference in positions [rad] and torques [Nm]");
  app.add_flag("--verbose", verbose, "print every command over the tolerance");
  CLI11_PARSE(app, argc, argv);

  std::unique_ptr<juggler::controller::Controller> ctl;
  juggler::controller::ControllerConfig config;
  juggler::RobotDescription description;
  try {
    config = juggler::controller::load_controller_config_file(config_path);
    if (!robot.empty()) config.robot = robot;
    if (!profile.empty()) config.profile = profile;
    description = juggler::load_robot(config.robot, config.profile);
    ctl = std::make_unique<juggler::controller::Controller>(config, description);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-replay-check: %s\n", e.what());
    return 2;
  }
  std::unique_ptr<juggler::lcmtypes::LogReader> reader;
  std::int64_t start_utime = -1;
  try {
    reader = std::make_unique<juggler::lcmtypes::LogReader>(log_path);
    start_utime = first_command_utime(log_path);
  } catch (const juggler::lcmtypes::LogError& e) {
    std::fprintf(stderr, "juggler-replay-check: %s\n", e.what());
    return 2;
  }
  auto& log = *reader;
  if (start_utime < 0) {
    std::fprintf(stderr, "juggler-replay-check: no IIWA_COMMAND in '%s'\n", log_path.c_str());
    return 2;
  }

  Result r;
  bool started = false;
  std::int64_t last_status_ts = 0;
  std::vector<juggler::controller::PreparedPlan*>
      pending;  // read, spliced after the next answered status (as the node does)
  std::map<std::int64_t, juggler::controller::Command> replayed;  // utime -> the replay's command
  std::set<std::int64_t> fed;  // utimes of the statuses fed (the logger may miss some)
  iiwa_status_t status_msg;
  iiwa_command_t command_msg;
  schunk_wsg_status_t wsg_msg;
  char why[juggler::controller::kReasonLength];
  auto retire = [&] {
    juggler::controller::PreparedPlan* p = nullptr;
    while (ctl->take_retired(p)) delete p;
  };

  while (const lcm::LogEvent* e = log.next()) {
    if (e->channel == "IIWA_STATUS") {
      ++r.statuses;
      juggler::controller::RobotState s;
      if (!juggler::controller::check_status_bytes(e->data, e->datalen, why, sizeof why) ||
          status_msg.decode(e->data, 0, e->datalen) < 0 ||
          !juggler::controller::from_lcm(status_msg, s, why, sizeof why)) {
        ++r.statuses_rejected;
        continue;
      }
      if (!started && s.utime != start_utime) continue;  // before the controller was listening
      started = true;
      // The node's wall-clock watchdog, from the logger's receive times.
      if (last_status_ts) ctl->watchdog(e->timestamp, last_status_ts);
      last_status_ts = e->timestamp;
      fed.insert(s.utime);
      if (fed.size() > 20000) fed.erase(fed.begin());
      juggler::controller::Command c;
      if (!ctl->update(s, c)) continue;
      replayed[c.utime] = c;
      if (replayed.size() > 20000) replayed.erase(replayed.begin());
      for (auto* p : pending) {
        if (ctl->submit(p))
          ++r.plans_accepted;
        else
          delete p;
      }
      pending.clear();
      retire();
    } else if (e->channel == "PLAN") {
      ++r.plans;
      auto prepared = std::make_unique<juggler::controller::PreparedPlan>();
      plan_t msg;
      prepared->rejection = juggler::controller::check_plan_bytes(e->data, e->datalen);
      if (prepared->rejection.empty()) {
        int n = -1;
        try {
          n = msg.decode(e->data, 0, e->datalen);
        } catch (const std::exception&) {
        }
        juggler::controller::PlanInput in;
        if (n < 0)
          prepared->rejection = "PLAN: cannot decode";
        else if (auto w = juggler::controller::from_lcm(msg, in); !w.empty())
          prepared->rejection = w;
        else
          prepared = juggler::controller::prepare_plan(in, config, description);
      }
      if (started) pending.push_back(prepared.release());
    } else if (e->channel == "SCHUNK_WSG_STATUS") {
      if (wsg_msg.decode(e->data, 0, e->datalen) == e->datalen) ++r.wsg_statuses;  // the core does not use it
    } else if (e->channel == "IIWA_COMMAND") {
      if (!decode_command(e, command_msg)) continue;
      ++r.logged_commands;
      if (!started) {
        ++r.before_start;
        continue;
      }
      const auto it = replayed.find(command_msg.utime);
      if (it == replayed.end() && !fed.count(command_msg.utime)) {
        ++r.status_not_logged;  // the logger did not record its status (UDP): nothing to replay, not compared
        continue;
      }
      if (it == replayed.end()) {
        ++r.no_replay;
        if (r.first_bad_utime < 0) r.first_bad_utime = command_msg.utime;
        continue;
      }
      ++r.compared;
      double dq = 0, dtau = 0;
      if (command_msg.num_joints != kNumJoints || command_msg.num_torques != kNumJoints) {
        dq = dtau = INFINITY;
      } else {
        for (int j = 0; j < kNumJoints; ++j) {
          dq = std::fmax(dq, std::fabs(command_msg.joint_position[j] - it->second.q_rad(j)));
          dtau = std::fmax(dtau, std::fabs(command_msg.joint_torque[j] - it->second.tau_nm(j)));
        }
        if (std::isnan(dq)) dq = INFINITY;
        if (std::isnan(dtau)) dtau = INFINITY;
      }
      r.max_dq = std::fmax(r.max_dq, dq);
      r.max_dtau = std::fmax(r.max_dtau, dtau);
      if (dq > tolerance || dtau > tolerance) {
        ++r.over_tolerance;
        if (r.first_bad_utime < 0) r.first_bad_utime = command_msg.utime;
        if (verbose)
          std::printf("  utime %lld: position differs by %.3g rad, torque by %.3g Nm\n",
                      static_cast<long long>(command_msg.utime), dq, dtau);
      }
    }
  }
  for (auto* p : pending) delete p;
  retire();

  const bool ok = r.compared > 0 && r.over_tolerance == 0 && r.no_replay == 0;
  std::printf("juggler-replay-check: %s\n", log_path.c_str());
  std::printf("  fed: %ld IIWA_STATUS (%ld rejected), %ld PLAN (%ld accepted), %ld SCHUNK_WSG_STATUS\n",
              r.statuses, r.statuses_rejected, r.plans, r.plans_accepted, r.wsg_statuses);
  std::printf(
      "  compared %ld of %ld logged IIWA_COMMAND (%ld before the first status, %ld whose status is not in "
      "the "
      "log, %ld with no replayed command)\n",
      r.compared, r.logged_commands, r.before_start, r.status_not_logged, r.no_replay);
  std::printf("  max difference: position %.3g rad, torque %.3g Nm (tolerance %.3g)\n", r.max_dq, r.max_dtau,
              tolerance);
  if (log.damaged())
    std::printf("  the log is damaged (compared up to the damage): %s\n", log.damage_description().c_str());
  if (ok) {
    std::printf("  identical: OK\n");
  } else {
    std::printf("  DIFFERENT: %ld commands over the tolerance, %ld unmatched; first at utime %lld\n",
                r.over_tolerance, r.no_replay, static_cast<long long>(r.first_bad_utime));
  }
  return ok ? 0 : 1;
}

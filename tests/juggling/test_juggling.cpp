// One ball juggled in closed loop: juggler-run on configs/scenarios/one_ball_max.yaml (iiwa 7, manufacturer
// profile, lockstep, ground-truth ball states) for a short simulated time; summary.json must show the
// catches in a row, zero limit violations and no process failure. The same with perception in the loop
// (configs/scenarios/perception_one_ball.yaml: depth cameras -> juggler-perception -> BALL_STATE, default
// noise): at least 30 catches in a row.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/common/subprocess.hpp"
#include "tools/launch/bus_guard.hpp"
#include "tools/lcmtypes/log_reader.hpp"

namespace {
// one ball caught at least 50 times in a row (beat 1.0 s, the first catch at ~1.7 s; longer runs keep going
// without a drop: docs/planner.md "Closed loop")
constexpr int kMinCatchesInARow = 50;
constexpr double kSimulatedS = 56;

// juggler-run SCENARIO for `seconds` (lockstep) into JUGGLER_TEST_OUT/SCENARIO; its summary.json (empty when
// none) and the exit status. `extra` are further arguments.
nlohmann::json run_scenario(const std::string& scenario, double seconds, int min_catches,
                            const std::vector<std::string>& extra, int* rc, std::string* out) {
  *out = std::string(JUGGLER_TEST_OUT) + "/" + scenario;
  std::error_code ec;
  std::filesystem::remove_all(*out, ec);
  std::filesystem::create_directories(JUGGLER_TEST_OUT, ec);
  std::vector<std::string> cmd = {JUGGLER_RUN_BIN,
                                  scenario,
                                  "--lockstep",
                                  "--seconds",
                                  std::to_string(seconds),
                                  "--no-plot",
                                  "--min-catches",
                                  std::to_string(min_catches),
                                  "--out",
                                  *out};
  cmd.insert(cmd.end(), extra.begin(), extra.end());
  *rc = juggler::proc::run(cmd, {*out + ".log"}, {}, true);
  std::ifstream in(*out + "/summary.json");
  nlohmann::json j;
  if (in.good()) in >> j;
  return j;
}

// zero limit violations, no process failure, the run's own verdict ok and exit status 0
void expect_clean_run(const nlohmann::json& j, int rc, const std::string& out) {
  long violations = 0;
  for (const auto& [kind, n] : j.at("limit_violations").items()) violations += n.get<long>();
  EXPECT_EQ(violations, 0) << j.at("limit_violations").dump();
  EXPECT_TRUE(j.at("faults").at("process_failure").is_null()) << j.at("faults").dump();
  EXPECT_TRUE(j.at("ok").get<bool>()) << j.dump(2);
  EXPECT_EQ(rc, 0) << "see " << out << ".log";
}
}  // namespace

TEST(Juggling, OneBallLockstepCatchesInARow) {
  // LCM's default group (juggler-controller does not read LCM_DEFAULT_URL): ctest RESOURCE_LOCK
  // juggling_lockstep
  int rc = 0;
  std::string out;
  const auto j = run_scenario("one_ball_max", kSimulatedS, kMinCatchesInARow, {}, &rc, &out);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << out << ".log";
  EXPECT_EQ(j.at("scenario"), "one_ball_max");
  EXPECT_EQ(j.at("mode"), "lockstep");
  EXPECT_GE(j.at("max_consecutive_catches").get<int>(), kMinCatchesInARow) << j.dump(2);
  EXPECT_GE(j.at("catches").get<int>(), kMinCatchesInARow);
  // a dropped ball is launched again once the arm has stopped (all but a drop at the very end)
  EXPECT_GE(j.at("launches").get<int>(), j.at("drops").get<int>()) << j.dump(2);
  expect_clean_run(j, rc, out);
  // the recorded run scored again from its logs (juggler-run --score) gives the figures the run gave
  ASSERT_EQ(juggler::proc::run({JUGGLER_RUN_BIN, "--score", out}, {out + "/rescored.json"}, {}, true), 0);
  std::ifstream in(out + "/rescored.json");
  const auto again = nlohmann::json::parse(in);
  for (const char* k :
       {"catches", "max_consecutive_catches", "planner_drops", "releases", "drops", "limit_violations",
        "release_late_ms", "catch_position_error_rms_mm", "controller", "planner", "scenario"})
    EXPECT_EQ(again.at(k), j.at(k)) << k;
}

// Perception in the loop, lockstep, on its own udpm group (a port from the pid; the 4 MB receive buffer keeps
// the recorder from dropping camera frames). The first catch comes at about 3.4 s, then one every 0.84 s: 40
// s hold about 43 catches (the simulator's CATCH events, which summary.json counts, flag a catch by a
// squeezed ball's mean speed against the grasp point, not its vibrating instantaneous one). About 1.5-2 min
// of wall time on the 2-core machine.
namespace {
void expect_perception_run(const std::string& scenario, double seconds, int target, int balls) {
  const std::string url =
      "udpm://239.255.76.68:" + std::to_string(30000 + getpid() % 20000) + "?ttl=0&recv_buf_size=4194304";
  int rc = 0;
  std::string out;
  const auto j = run_scenario(scenario, seconds, target, {"--lcm-url", url}, &rc, &out);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << out << ".log";
  EXPECT_EQ(j.at("scenario"), scenario);
  EXPECT_EQ(j.at("balls"), balls);
  EXPECT_EQ(j.at("mode"), "lockstep");
  EXPECT_EQ(j.at("ball_source"), "perception");
  EXPECT_GE(j.at("max_consecutive_catches").get<int>(), target) << j.dump(2);
  // perception did publish (one BALL_STATE per frame set, 60 per simulated s) and tracked the ball in flight
  const auto& p = j.at("perception");
  EXPECT_GE(p.at("ball_states_per_s").get<double>(), 55.0) << p.dump(2);
  EXPECT_GT(p.at("flight").at("matched").get<int>(), 0) << p.dump(2);
  expect_clean_run(j, rc, out);
  // The images rode the robot bus's camera port, and nothing else did: its log holds CAMERA_* alone (all
  // three cameras, 60 frames a simulated second), the robot bus's log none.
  std::map<std::string, long> robot_bus, camera_port;
  for (auto [path, seen] :
       {std::pair{out + "/run.lcmlog", &robot_bus},
        std::pair{juggler::lcmtypes::camera_log_path(out + "/run.lcmlog"), &camera_port}}) {
    juggler::lcmtypes::LogFileReader log(path);
    while (const auto* e = log.next())
      if (e->channel != "LCM_SELF_TEST") ++(*seen)[e->channel];
  }
  for (const auto& [channel, n] : robot_bus)
    EXPECT_NE(channel.rfind("CAMERA_", 0), 0u) << channel << " x" << n << " on the robot bus's own port";
  EXPECT_EQ(camera_port.size(), 3u);
  for (const auto& [channel, n] : camera_port) {
    EXPECT_EQ(channel.rfind("CAMERA_", 0), 0u) << channel << " x" << n << " on the camera port";
    EXPECT_GE(n, static_cast<long>(59 * seconds)) << channel;
  }
  // the camera log is 2 GB: kept only when the test fails
  if (!::testing::Test::HasFailure())
    std::remove(juggler::lcmtypes::camera_log_path(out + "/run.lcmlog").c_str());
}
}  // namespace

TEST(Juggling, PerceptionOneBallLockstepThirtyCatchesInARow) {
  expect_perception_run("perception_one_ball", 40, 30, 1);  // at least 30 in a row
}

// Two balls with perception in the loop (seed profile, configs/scenarios/perception_two_balls.yaml), 25 s
// simulated: the pattern running (>= 20 in a row), about 85 s of wall time.
TEST(Juggling, PerceptionTwoBallsLockstepTwentyCatchesInARow) {
  expect_perception_run("perception_two_balls", 25, 20, 2);
}

// Two balls under the seed profile (configs/scenarios/two_balls.yaml): the pattern started one ball at a time
// (the second fed onto the pattern's flight), both balls caught and thrown again, within every limit;
// at least 20 in a row (docs/planner.md "Two balls").
TEST(Juggling, TwoBallsLockstepRun) {
  const std::string url = "udpm://239.255.76.69:" + std::to_string(30000 + getpid() % 20000) + "?ttl=0";
  int rc = 0;
  std::string out;
  const auto j = run_scenario("two_balls", 30, 20, {"--lcm-url", url}, &rc, &out);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << out << ".log";
  EXPECT_EQ(j.at("balls"), 2);
  EXPECT_EQ(j.at("profile"), "seed");
  EXPECT_GE(j.at("catches").get<int>(), 40) << j.dump(2);
  EXPECT_GE(j.at("max_consecutive_catches").get<int>(), 20) << j.dump(2);
  // both balls launched again after each drop (all but the last pair, which may fall at the very end)
  EXPECT_GE(j.at("launches").get<int>() + 2, j.at("drops").get<int>()) << j.dump(2);
  expect_clean_run(j, rc, out);
}

// The TorqueOnly cell (configs/scenarios/cell_torque_only.yaml): the simulator emulates drake-iiwa-driver
// --torque_only (start guard that exits, no brakes on a stale command, host-clock utime -1 at first, filtered
// velocity), the controller runs on configs/cells/torque_only.yaml. One ball juggles within every limit, the
// driver never exits (an early command or an external torque over its limits would end it, and the run), and
// the robot-side processes subscribe to no channel that only the simulated lab has.
TEST(Juggling, TorqueOnlyCellCatchesInARowAndTheRobotSideHearsNoLabChannel) {
  const std::string url = "udpm://239.255.76.70:" + std::to_string(30000 + getpid() % 20000) + "?ttl=0";
  int rc = 0;
  std::string out;
  const auto j = run_scenario("cell_torque_only", 30, 25, {"--lcm-url", url}, &rc, &out);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << out << ".log";
  EXPECT_EQ(j.at("scenario"), "cell_torque_only");
  EXPECT_GE(j.at("max_consecutive_catches").get<int>(), 25) << j.dump(2);
  expect_clean_run(j, rc, out);
  std::ifstream in(out + ".log");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string line;
  int robot_side = 0;
  while (std::getline(ss, line)) {
    if (line.find(" subscribes") == std::string::npos) continue;
    if (line.rfind("[controller]", 0) != 0 && line.rfind("[planner]", 0) != 0) continue;
    ++robot_side;
    for (const char* lab : {"SIM_STATUS", "SIM_EVENT", "SIM_CONTROL", "BALL_TRUTH", "IIWA_FRI_STATE",
                            "LOCKSTEP_ACK", "BALL_FEED_REQUEST", "IIWA_STATUS_TELEMETRY"})
      EXPECT_EQ(line.find(lab), std::string::npos) << lab << " in: " << line;
  }
  EXPECT_GE(robot_side, 2) << "the controller and the planner each print the channels they subscribe to; see "
                           << out << ".log";
  EXPECT_EQ(ss.str().find("iiwa driver exited"), std::string::npos) << "see " << out << ".log";
  // Two buses: the robot bus's log holds no lab channel, the lab bus's (its own URL) holds the simulation's.
  const std::string lab_url = j.at("lab_lcm_url");
  EXPECT_NE(lab_url, url);
  std::map<std::string, long> robot_bus, lab_bus;
  for (auto [path, seen] :
       {std::pair{out + "/run.lcmlog", &robot_bus}, std::pair{out + "/run.lab.lcmlog", &lab_bus}}) {
    juggler::lcmtypes::LogFileReader log(path);
    while (const auto* e = log.next())
      if (e->channel != "LCM_SELF_TEST") ++(*seen)[e->channel];  // liblcm's own, on every bus
  }
  for (const auto& [channel, n] : robot_bus)
    EXPECT_FALSE(juggler::launch::is_lab_channel(channel)) << channel << " x" << n << " on the robot bus";
  for (const auto& [channel, n] : lab_bus)
    EXPECT_TRUE(juggler::launch::is_lab_channel(channel)) << channel << " x" << n << " on the lab bus";
  for (const char* ch :
       {"IIWA_STATUS", "IIWA_COMMAND", "SCHUNK_WSG_STATUS", "PLAN", "BALL_STATE", "CONTROLLER_STATUS"})
    EXPECT_GT(robot_bus[ch], 0) << ch << " not on the robot bus";
  for (const char* ch : {"SIM_STATUS", "SIM_EVENT", "BALL_TRUTH", "LOCKSTEP_ACK"})
    EXPECT_GT(lab_bus[ch], 0) << ch << " not on the lab bus";
  // and the robot-side processes were given the robot bus, the lab bus only for their lockstep answers
  nlohmann::json cmds;
  std::ifstream(out + "/commands.json") >> cmds;
  for (const char* p : {"controller", "planner"}) {
    const auto argv = cmds.at(p).get<std::vector<std::string>>();
    for (std::size_t i = 0; i + 1 < argv.size(); ++i) {
      if (argv[i + 1] == lab_url) {
        EXPECT_EQ(argv[i], "--lockstep-lcm-url") << p;
      }
    }
  }
}

// Lockstep is reproducible: the same scenario run twice gives the same messages, byte for byte, on every
// channel a decision rides on (the simulator's statuses and truth, the planner's plans and ball feeds,
// perception's ball states, the controller's commands). Channels on the wall clock (CONTROLLER_STATUS's
// timing figures, PLANNER_STATUS, PERCEPTION_STATUS, SIM_STATUS) are left out, and so is a message sent again
// unchanged. Ground truth with two balls,
// and perception in the loop (its images on a port of their own: they and the statuses arrive in either
// order).
namespace {
std::map<std::string, std::vector<std::vector<uint8_t>>> decisions(const std::string& out) {
  std::map<std::string, std::vector<std::vector<uint8_t>>> by_channel;
  juggler::lcmtypes::LogReader log(out + "/run.lcmlog");
  while (const auto* e = log.next())
    for (const char* ch : {"IIWA_STATUS", "IIWA_COMMAND", "SCHUNK_WSG_STATUS", "SCHUNK_WSG_COMMAND", "PLAN",
                           "BALL_STATE", "BALL_FEED_REQUEST", "BALL_TRUTH", "SIM_EVENT"})
      if (e->channel == ch) {
        const auto* d = static_cast<const uint8_t*>(e->data);
        auto& msgs = by_channel[ch];
        std::vector<uint8_t> m(d, d + e->datalen);
        // (while a participant is joining, the simulator sends the first instant's messages again)
        if (msgs.empty() || msgs.back() != m) msgs.push_back(std::move(m));
      }
  return by_channel;
}

void expect_same_twice(const std::string& scenario, double seconds, const std::vector<const char*>& must) {
  std::map<std::string, std::vector<std::vector<uint8_t>>> first;
  for (int k = 0; k < 2; ++k) {
    int rc = 0;
    std::string out;
    const auto j = run_scenario(scenario, seconds, 0, {}, &rc, &out);
    ASSERT_FALSE(j.is_null()) << "no summary.json; see " << out << ".log";
    expect_clean_run(j, rc, out);
    const auto now = decisions(out);
    std::remove(juggler::lcmtypes::camera_log_path(out + "/run.lcmlog").c_str());  // images: not compared
    for (const char* ch : must) EXPECT_GT(now.count(ch) ? now.at(ch).size() : 0u, 0u) << ch << " in " << out;
    if (k == 0) {
      first = now;
      continue;
    }
    for (const auto& [ch, msgs] : first) {
      const auto& again = now.count(ch) ? now.at(ch) : std::vector<std::vector<uint8_t>>{};
      EXPECT_EQ(again.size(), msgs.size()) << ch;
      for (std::size_t i = 0; i < std::min(msgs.size(), again.size()); ++i)
        if (msgs[i] != again[i]) {
          ADD_FAILURE() << ch << ": message " << i << " of " << msgs.size() << " differs between the runs";
          break;
        }
    }
  }
}
}  // namespace

TEST(Juggling, LockstepRunsRepeatMessageForMessage) {
  expect_same_twice("two_balls", 12,
                    {"IIWA_STATUS", "PLAN", "SCHUNK_WSG_COMMAND", "BALL_STATE", "BALL_TRUTH"});
  expect_same_twice("perception_one_ball", 7, {"IIWA_STATUS", "PLAN", "BALL_STATE", "BALL_FEED_REQUEST"});
}

// A run's planner inputs replayed through a fresh planner (juggler-replay-planner) give the run's plans byte
// for byte: the planner is a deterministic function of what it hears on the bus, and it hears only what a
// real cell's bus carries (the replay feeds it IIWA_STATUS, CONTROLLER_STATUS and BALL_STATE alone). The real
// process graph records the run (two balls, lockstep); the replay runs the same planner code in-process on
// memq://.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "daemon/common/subprocess.hpp"

namespace fs = std::filesystem;

namespace {
//! The "identical N of M logged plans" of a --compare, as {N, M} ({-1, -1}: no such line).
std::pair<int, int> identical(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(R"(identical ([0-9]+) of ([0-9]+) logged plans)")))
    return {-1, -1};
  return {std::stoi(m[1]), std::stoi(m[2])};
}
}  // namespace

TEST(RunReplay, APlannerReplayOfATwoBallRunGivesItsPlansByteForByte) {
  const fs::path out = fs::path(JUGGLER_TEST_OUT) / "replay_two_balls";
  fs::remove_all(out);
  int status = -1;
  const auto run = juggler::proc::capture(
      {JUGGLER_RUN_BIN, "two_balls", "--seconds", "12", "--no-plot", "--out", out.string()}, &status, true);
  ASSERT_EQ(status, 0) << run;
  ASSERT_TRUE(fs::exists(out / "commands.json"));

  const auto same =
      juggler::proc::capture({JUGGLER_REPLAY_PLANNER_BIN, "--run", out.string(), "--compare"}, &status, true);
  EXPECT_EQ(status, 0) << same;
  const auto [n, m] = identical(same);
  EXPECT_GE(m, 15) << "a 12 s two-ball run re-plans after every throw: " << same;
  EXPECT_EQ(n, m) << same;
  // the planner hears what a real cell's bus carries (the plans above came from those channels alone), none
  // of the simulator's own channels
  EXPECT_NE(same.find("planner subscribes: IIWA_STATUS"), std::string::npos) << same;
  for (const char* lab :
       {"SIM_STATUS", "SIM_EVENT", "SIM_CONTROL", "BALL_TRUTH", "IIWA_FRI_STATE", "LOCKSTEP_ACK"})
    EXPECT_EQ(same.find(lab), std::string::npos) << lab << " in: " << same;

  // the comparison can fail: the same inputs through a planner told another apex give other plans
  const auto other = juggler::proc::capture(
      {JUGGLER_REPLAY_PLANNER_BIN, (out / "run.lcmlog").string(), "--robot", "iiwa7", "--profile", "seed",
       "--balls", "2", "--apex", "0.45", "--launch", "--lockstep-ack", "--compare"},
      &status, true);
  EXPECT_EQ(status, 1) << other;
  EXPECT_LT(identical(other).first, m) << other;

  // a folder that is no run is refused by name
  const auto bad =
      juggler::proc::capture({JUGGLER_REPLAY_PLANNER_BIN, "--run", "/nonexistent"}, &status, true);
  EXPECT_EQ(status, 2);
  EXPECT_NE(bad.find("commands.json"), std::string::npos) << bad;
}

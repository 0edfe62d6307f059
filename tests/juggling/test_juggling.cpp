// One ball juggled in closed loop: juggler-run on configs/scenarios/one_ball_max.yaml (iiwa 7, manufacturer
// profile, lockstep, ground-truth ball states) for a short simulated time; summary.json must show the
// catches in a row, zero limit violations and no process failure.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {
constexpr int kMinCatchesInARow = 3;  // reached in every run (3 to 27 seen) (docs/planner.md "Closed loop")
constexpr double kSimulatedS = 10;
}  // namespace

TEST(Juggling, OneBallLockstepCatchesInARow) {
  const std::string out = std::string(JUGGLER_TEST_OUT) + "/one_ball_max";
  // LCM's default group (juggler-controller does not read LCM_DEFAULT_URL): ctest RESOURCE_LOCK juggling_lockstep
  const std::string cmd = std::string("rm -rf '") + out + "' && '" + JUGGLER_RUN_BIN + "' one_ball_max --lockstep --seconds " +
                          std::to_string(kSimulatedS) + " --no-plot --min-catches " + std::to_string(kMinCatchesInARow) +
                          " --out '" + out + "' > '" + out + ".log' 2>&1";
  ASSERT_EQ(std::system(("mkdir -p '" + std::string(JUGGLER_TEST_OUT) + "'").c_str()), 0);
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out + "/summary.json");
  ASSERT_TRUE(in.good()) << "no summary.json; see " << out << ".log";
  nlohmann::json j;
  in >> j;
  EXPECT_EQ(j.at("scenario"), "one_ball_max");
  EXPECT_EQ(j.at("mode"), "lockstep");
  EXPECT_GE(j.at("max_consecutive_catches").get<int>(), kMinCatchesInARow) << j.dump(2);
  EXPECT_GE(j.at("catches").get<int>(), kMinCatchesInARow);
  // a dropped ball is launched again once the arm has stopped (all but a drop at the very end)
  EXPECT_GE(j.at("launches").get<int>(), j.at("drops").get<int>()) << j.dump(2);
  long violations = 0;
  for (const auto& [kind, n] : j.at("limit_violations").items()) violations += n.get<long>();
  EXPECT_EQ(violations, 0) << j.at("limit_violations").dump();
  EXPECT_TRUE(j.at("faults").at("process_failure").is_null()) << j.at("faults").dump();
  EXPECT_TRUE(j.at("ok").get<bool>()) << j.dump(2);
  EXPECT_EQ(rc, 0) << "see " << out << ".log";
}

// The first command waits for the driver: its clock synced and first_command_after_s of statuses seen.
#include <gtest/gtest.h>

#include "daemon/controller/command_gate.hpp"

namespace juggler::controller {
namespace {

TEST(CommandGate, OpensAfterTheHoldOffCountedAtThePeriodOnceTheClockIsSynced) {
  CommandGate g(0.5, 1000);
  EXPECT_EQ(g.statuses_needed(), 500);
  int answered = 0, first = -1;
  for (int k = 0; k < 1000; ++k) {
    // the driver's first 199 statuses carry utime -1
    const std::int64_t utime = k < 199 ? CommandGate::kUnsynced : 1000 * k;
    if (g.on_status(utime)) {
      ++answered;
      if (first < 0) first = k;
    }
  }
  EXPECT_EQ(first, 500);  // 0.5 s after the first status, past the driver's 0.25 s guard
  EXPECT_EQ(answered, 500);
  EXPECT_EQ(g.held(), 500);
}

TEST(CommandGate, StaysClosedWhileTheClockIsUnsyncedHoweverLong) {
  CommandGate g(0.5, 5000);  // the 5 ms apps: 200 statuses of -1 are a whole second
  EXPECT_EQ(g.statuses_needed(), 100);
  for (int k = 0; k < 199; ++k) EXPECT_FALSE(g.on_status(CommandGate::kUnsynced));
  EXPECT_TRUE(g.on_status(995000));
}

TEST(CommandGate, ARestartedDriverClosesItAgain) {
  CommandGate g(0.3, 1000);
  for (int k = 0; k < 400; ++k) g.on_status(1000 * k);
  ASSERT_TRUE(g.open());
  EXPECT_FALSE(g.on_status(CommandGate::kUnsynced));
  EXPECT_EQ(g.restarts(), 1);
  int k = 0;
  while (!g.on_status(10'000'000 + 1000 * k)) ++k;
  EXPECT_EQ(k, 299);  // counted from the restart: 300 statuses in all, the -1 among them
}

TEST(CommandGate, TheSameStatusRepublishedIsNotAnotherPeriod) {
  CommandGate g(0.3, 1000);
  for (int k = 0; k < 1000; ++k) EXPECT_FALSE(g.on_status(0));  // lockstep re-publishing the status of t = 0
  EXPECT_FALSE(g.open());
}

}  // namespace
}  // namespace juggler::controller

// Each safety function on its own, then its effect through the controller.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "helpers.hpp"
#include "safety.hpp"

using namespace juggler;
using namespace juggler::test;

TEST(Safety, StatusIsStale) {
  EXPECT_FALSE(status_is_stale(1'050'000, 1'000'000, 50'000));
  EXPECT_TRUE(status_is_stale(1'050'001, 1'000'000, 50'000));
}

TEST(Safety, PlanIsStale) {
  EXPECT_FALSE(plan_is_stale(20'000'000, 0, 0));  // disabled
  EXPECT_FALSE(plan_is_stale(10'000'000, 0, 10'000'000));
  EXPECT_TRUE(plan_is_stale(10'000'001, 0, 10'000'000));
}

TEST(Safety, FindNonFinite) {
  JointVector v = JointVector::Ones();
  EXPECT_FALSE(find_non_finite(v));
  v(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(find_non_finite(v).joint, 4);
  v(4) = 0;
  v(6) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(find_non_finite(v).joint, 6);
}

TEST(Safety, ClampPositionToRange) {
  const JointVector lo = JointVector::Constant(-1), hi = JointVector::Constant(1);
  JointVector q = JointVector::Zero();
  EXPECT_FALSE(clamp_position_to_range(q, lo, hi, 0.1));
  q(2) = 0.95;
  q(5) = -2;
  const auto v = clamp_position_to_range(q, lo, hi, 0.1);
  EXPECT_EQ(v.joint, 2);
  EXPECT_DOUBLE_EQ(v.value, 0.95);
  EXPECT_DOUBLE_EQ(q(2), 0.9);
  EXPECT_DOUBLE_EQ(q(5), -0.9);
}

TEST(Safety, CheckSpeed) {
  const JointVector lim = JointVector::Constant(2);
  JointVector qd = JointVector::Constant(2.03);
  EXPECT_FALSE(check_speed(qd, lim, 0.02));
  qd(3) = -2.05;
  const auto v = check_speed(qd, lim, 0.02);
  EXPECT_EQ(v.joint, 3);
  EXPECT_DOUBLE_EQ(v.limit, 2);
}

TEST(Safety, ClampTorque) {
  const JointVector lim = JointVector::Constant(40);
  JointVector tau = JointVector::Constant(10);
  EXPECT_FALSE(clamp_torque(tau, lim));
  tau(1) = -55;
  tau(6) = 41;
  const auto v = clamp_torque(tau, lim);
  EXPECT_EQ(v.joint, 1);
  EXPECT_DOUBLE_EQ(tau(1), -40);
  EXPECT_DOUBLE_EQ(tau(6), 40);
}

// --- through the controller -----------------------------------------------------------------------

TEST(Lifecycle, InactiveUntilFirstStatusThenLatchesMeasuredPose) {
  Controller c(config(), robot7());
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kInactive);
  Command cmd;
  const JointVector q = home();
  ASSERT_TRUE(c.update(state(1000, q), cmd));
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kActive);
  EXPECT_EQ(c.status().mode, Mode::kHold);
  EXPECT_EQ(c.status().activations, 1);
  EXPECT_EQ(cmd.utime, 1000);
  EXPECT_LT((cmd.q_rad - q).norm(), 1e-15);
  // The arm drifts a little: the command stays on the latched pose, PD pulls back.
  JointVector drifted = q;
  drifted(1) += 0.01;
  ASSERT_TRUE(c.update(state(2000, drifted), cmd));
  EXPECT_LT((cmd.q_rad - q).norm(), 1e-15);
  EXPECT_LT(cmd.tau_nm(1), -1.0);
}

// In lockstep a status comes only once every participant has answered: a slow one is no lost robot.
TEST(Lifecycle, LockstepHasNoWallClockStaleStatus) {
  auto cfg = config();
  cfg.lockstep = true;
  Controller c(cfg, robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  EXPECT_FALSE(c.watchdog(5'000'000, 0));  // 5 s of wall time without a status
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kActive);
}

TEST(Lifecycle, StaleStatusStopsCommandingAndRelatchesOnReturn) {
  Controller c(config(), robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  EXPECT_FALSE(c.watchdog(40'000, 0));  // 40 ms < 50 ms
  EXPECT_TRUE(c.watchdog(60'000, 0));
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kInactive);
  EXPECT_EQ(c.status().mode, Mode::kStaleStatus);
  // Back again somewhere else: the new pose is latched, not the old one.
  JointVector moved = home();
  moved(0) += 0.3;
  ASSERT_TRUE(c.update(state(500'000, moved), cmd));
  EXPECT_EQ(c.status().activations, 2);
  EXPECT_LT((cmd.q_rad - moved).norm(), 1e-15);
}

TEST(Lifecycle, ClockGoingBackwardsRelatches) {
  Controller c(config(), robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(5'000'000, home()), cmd));
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  EXPECT_EQ(c.status().activations, 2);
}

TEST(Safety, NonFiniteStatusIsRejectedWithoutCommand) {
  Controller c(config(), robot7());
  Command cmd;
  JointVector q = home();
  q(3) = std::nan("");
  EXPECT_FALSE(c.update(state(1000, q), cmd));
  EXPECT_EQ(c.status().messages_rejected, 1);
  EXPECT_NE(std::string(c.status().last_rejection).find("joint 4"), std::string::npos);
}

TEST(Safety, TorqueBeyondProfileIsClampedAndRaisesFaultWithDump) {
  auto cfg = config();
  cfg.kp = JointVector::Constant(1e5);  // a huge gain makes a small error exceed the torque limits
  cfg.fault_dump_dir = ::testing::TempDir();
  Controller c(cfg, robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  JointVector off = home();
  off(0) += 0.1;
  ASSERT_TRUE(c.update(state(2000, off), cmd));
  const auto lim = robot7().profile.torque_nm;
  EXPECT_NEAR(std::abs(cmd.tau_nm(0)), lim(0), 1e-9);
  EXPECT_EQ(c.status().faults, 1);
  EXPECT_NE(std::string(c.status().last_fault).find("torque"), std::string::npos);
  ASSERT_TRUE(c.fault_recorder().pending());
  const auto path = c.fault_recorder().write_pending(cfg.fault_dump_dir);
  ASSERT_FALSE(path.empty());
  std::ifstream f(path);
  std::string line;
  int lines = 0;
  while (std::getline(f, line)) ++lines;
  EXPECT_EQ(lines, 3 + 2);  // two comment lines, header, two cycles
  std::remove(path.c_str());
}

TEST(Safety, PositionBeyondRangeIsClampedAndHeld) {
  Controller c(config(), robot7());
  Command cmd;
  JointVector q = home();
  q(1) = robot7().upper()(1) + 0.05;  // latched beyond the hard range (sensor glitch)
  ASSERT_TRUE(c.update(state(1000, q), cmd));
  EXPECT_NEAR(cmd.q_rad(1), robot7().upper()(1), 1e-12);
  EXPECT_EQ(c.status().faults, 1);
  EXPECT_NE(std::string(c.status().last_fault).find("joint 2 position"), std::string::npos);
}

TEST(Safety, FaultRecorderKeepsTheLastNCycles) {
  FaultRecorder r(5);
  for (int i = 0; i < 12; ++i) {
    CycleRecord c;
    c.utime = i;
    r.record(c);
  }
  ASSERT_TRUE(r.freeze("test"));
  EXPECT_FALSE(r.freeze("second while pending"));
  const auto path = r.write_pending(::testing::TempDir());
  std::ifstream f(path);
  std::string line, last;
  int n = 0;
  std::getline(f, line);
  std::getline(f, line);
  std::getline(f, line);
  std::getline(f, line);
  EXPECT_EQ(line.substr(0, 2), "7,");  // oldest kept
  while (std::getline(f, last)) ++n;
  EXPECT_EQ(n, 4);
  std::remove(path.c_str());
}

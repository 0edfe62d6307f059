// Each safety function on its own, then its effect through the controller.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "daemon/controller/safety.hpp"
#include "tests/controller/helpers.hpp"

using namespace juggler;
using namespace juggler::controller;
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

namespace {
// After a stale status: INACTIVE, mode STALE_STATUS, and the next status (at t, pose q) latches q.
void expect_stale_then_latched(Controller& c, std::int64_t t, const JointVector& q) {
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kInactive);
  EXPECT_EQ(c.status().mode, Mode::kStaleStatus);
  Command cmd;
  ASSERT_TRUE(c.update(state(t, q), cmd));
  EXPECT_EQ(c.status().activations, 2);
  EXPECT_LT((cmd.q_rad - q).norm(), 1e-15);
}
}  // namespace

// In lockstep a status comes only once every participant has answered: a slow one is no lost robot, but a
// jump of the robot clock is: the simulator went on without this process (it stalled past the lockstep
// timeouts) and the robot braked; the controller re-latches where the arm is.
TEST(Lifecycle, LockstepStaleOnlyFromTheRobotClock) {
  auto cfg = config();
  cfg.lockstep = true;
  Controller c(cfg, robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  EXPECT_FALSE(c.watchdog(5'000'000, 0));  // 5 s of wall time without a status
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kActive);
  EXPECT_FALSE(c.robot_clock_gap(2000, 1000));                                 // the next period
  EXPECT_FALSE(c.robot_clock_gap(1000 + cfg.status_timeout_ms * 1000, 1000));  // exactly the timeout
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kActive);
  EXPECT_TRUE(c.robot_clock_gap(900'000, 1000));
  JointVector braked = home();
  braked(5) += 0.2;
  expect_stale_then_latched(c, 900'000, braked);
}

// The robot braked (its status without an interpolator position: brakes, a fault, no commanding state) while
// a plan ran: the controller lets the plan go, latches the braked pose, and takes no plan until the robot
// commands again.
TEST(Lifecycle, RobotStoppedDropsThePlanAndHoldsTheBrakedPose) {
  const auto cfg = config();
  Controller c(cfg, robot7());
  Command cmd;
  c.set_robot_commanding(false);  // at start-up the robot is not commanding yet: nothing to drop
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  EXPECT_EQ(c.status().activations, 1);
  c.set_robot_commanding(true);
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kActive);
  JointVector target = home();
  target(0) += 0.5;
  // accepted plans belong to the controller, retired ones to the caller (deleted at the end)
  PreparedPlan* plan =
      prepare_plan(one_segment_plan(1, rest_to_rest(1, 2000, home(), target, 1.0)), cfg, robot7()).release();
  ASSERT_TRUE(c.submit(plan));
  for (std::int64_t t = 2000; t <= 300'000; t += 1000) ASSERT_TRUE(c.update(state(t, c.desired().q), cmd));
  EXPECT_EQ(c.status().mode, Mode::kTracking);
  const JointVector braked = c.desired().q;
  c.set_robot_commanding(true);  // commanding, as all along
  EXPECT_EQ(c.status().mode, Mode::kTracking);
  c.set_robot_commanding(false);
  EXPECT_EQ(c.status().lifecycle, Lifecycle::kInactive);
  EXPECT_EQ(c.status().mode, Mode::kRobotStopped);
  // statuses go on (the brakes hold the arm) while the plan's time runs on: the command holds the braked pose
  for (std::int64_t t = 301'000; t <= 800'000; t += 1000) ASSERT_TRUE(c.update(state(t, braked), cmd));
  EXPECT_EQ(c.status().mode, Mode::kHold);
  EXPECT_LT((cmd.q_rad - braked).norm(), 1e-15);
  PreparedPlan* next =
      prepare_plan(one_segment_plan(2, rest_to_rest(2, 801'000, braked, home(), 1.0)), cfg, robot7())
          .release();
  EXPECT_FALSE(c.submit(next));
  EXPECT_NE(std::string(c.status().last_rejection).find("not commanding"), std::string::npos)
      << c.status().last_rejection;
  EXPECT_EQ(c.status().rejected_plan_id, 2);
  EXPECT_EQ(c.status().rejection_reason, RejectReason::kNotReady);
  c.set_robot_commanding(true);  // brakes released: plans are taken again, from the pose held
  ASSERT_TRUE(c.update(state(801'000, braked), cmd));
  const bool taken = c.submit(next);
  EXPECT_TRUE(taken) << c.status().last_rejection;
  if (!taken) delete next;
  c.deactivate(Mode::kHold);
  PreparedPlan* r;
  while (c.take_retired(r)) delete r;
}

TEST(Lifecycle, StaleStatusStopsCommandingAndRelatchesOnReturn) {
  Controller c(config(), robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  EXPECT_FALSE(c.watchdog(40'000, 0));  // 40 ms < 50 ms
  EXPECT_TRUE(c.watchdog(60'000, 0));
  // Back again somewhere else: the new pose is latched, not the old one.
  JointVector moved = home();
  moved(0) += 0.3;
  expect_stale_then_latched(c, 500'000, moved);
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
  EXPECT_NE(std::string(c.status().last_message_rejection).find("joint 4"), std::string::npos);
  EXPECT_EQ(c.status().plans_rejected, 0);  // a bad status is a rejected message, not a rejected plan
  EXPECT_EQ(c.status().rejected_plan_id, -1);
}

TEST(Safety, OneStatusLeapingAheadIsIgnoredTwoConfirmTheLeap) {
  Controller c(config(), robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  // a forged status 1 s ahead between two real ones: ignored, counted, and the real clock goes on
  EXPECT_TRUE(c.unconfirmed_leap(1'001'000, 1000));
  EXPECT_EQ(c.status().messages_rejected, 1);
  EXPECT_NE(std::string(c.status().last_message_rejection).find("1000.0 ms ahead"), std::string::npos)
      << c.status().last_message_rejection;
  EXPECT_FALSE(c.unconfirmed_leap(2000, 1000));
  ASSERT_TRUE(c.update(state(2000, home()), cmd));
  EXPECT_EQ(c.status().activations, 1);  // not re-latched
  // the robot clock really leaps (statuses lost): the second status after the leap confirms it
  EXPECT_TRUE(c.unconfirmed_leap(500'000, 2000));
  EXPECT_FALSE(c.unconfirmed_leap(501'000, 2000));
  // steps of a period never count as leaps
  for (std::int64_t t = 3000; t < 100'000; t += 1000) EXPECT_FALSE(c.unconfirmed_leap(t, t - 1000));
  EXPECT_EQ(c.status().messages_rejected, 2);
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

// A fault repeated every cycle (the torque clamped while the robot ignores the commands) is one episode: one
// dump, then the next only after faults.dump_interval_s of robot time; every fault is still counted.
TEST(Safety, RepeatedFaultWritesOneDumpPerInterval) {
  auto cfg = config();
  cfg.kp = JointVector::Constant(1e5);
  cfg.fault_dump_dir = ::testing::TempDir();
  cfg.fault_dump_interval_s = 1.0;
  Controller c(cfg, robot7());
  Command cmd;
  ASSERT_TRUE(c.update(state(1000, home()), cmd));
  JointVector off = home();
  off(0) += 0.1;  // the arm does not follow: the torque stays clamped every cycle
  int dumps = 0;
  for (std::int64_t t = 2000; t <= 2'501'000; t += 1000) {
    ASSERT_TRUE(c.update(state(t, off), cmd));
    const auto path = c.fault_recorder().write_pending(cfg.fault_dump_dir);  // as the node's writer does
    if (!path.empty()) {
      ++dumps;
      std::remove(path.c_str());
    }
  }
  EXPECT_EQ(c.status().faults, 2500);
  EXPECT_EQ(dumps, 3);  // at 2 ms, 1.002 s and 2.002 s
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

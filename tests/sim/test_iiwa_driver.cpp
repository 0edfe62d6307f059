// drake-iiwa-driver emulated: the driver alone (guard, expiry hold, clock, velocity filter, external torque,
// re-entry) and inside the engine (the session goes active without LCM, no brakes on a stale command, an
// early command ends the driver and brakes the arm).
#include <cmath>

#include "tests/sim/sim_test_util.hpp"

namespace juggler::sim::test {
namespace {

JointVector limits(double v) { return JointVector::Constant(v); }

IiwaDriverConfig drake_config() {
  IiwaDriverConfig c;
  c.model = DriverModel::kDrake;
  c.app = KukaApp::kTorqueOnly;
  return c;
}

ArmCommand torque_command(int64_t utime, const JointVector& q, double tau) {
  ArmCommand c;
  c.utime = utime;
  c.has_positions = c.has_torques = true;
  c.q_rad = q;
  c.tau_nm = JointVector::Constant(tau);
  return c;
}

// Feeds statuses every 1 ms from t = 0 up to (excluding) `until_us`, the arm at rest at q.
void feed(IiwaDriver& d, int64_t from_us, int64_t until_us, const JointVector& q) {
  for (int64_t t = from_us; t < until_us; t += 1000) ASSERT_TRUE(d.on_robot_state(t, q, JointVector::Zero()));
}

TEST(IiwaDriver, ACommandWithinTheStartGuardEndsTheDriver) {
  IiwaDriver d(drake_config(), limits(-3), limits(3));
  const JointVector q = JointVector::Zero();
  feed(d, 0, 249000, q);
  EXPECT_FALSE(d.on_command(249000, torque_command(1, q, 0)));
  EXPECT_FALSE(d.running());
  EXPECT_NE(d.exit_reason().find("guard"), std::string::npos) << d.exit_reason();
  EXPECT_FALSE(d.on_robot_state(250000, q, JointVector::Zero()));  // an exited driver publishes nothing
  d.restart();
  EXPECT_TRUE(d.running());
  feed(d, 300000, 551000, q);
  EXPECT_TRUE(d.on_command(551000, torque_command(1, q, 0)));  // 0.251 s after the new first status
}

TEST(IiwaDriver, StatusUtimeIsMinusOneUntilTheClockFilterSettlesThenTheHostClock) {
  auto cfg = drake_config();
  cfg.host_clock_offset_us = 1'700'000'000'000'000;
  IiwaDriver d(cfg, limits(-3), limits(3));
  int unsynced = 0;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(d.on_robot_state(1000 * k, JointVector::Zero(), JointVector::Zero()));
    if (d.status_utime() == -1)
      ++unsynced;
    else
      EXPECT_EQ(d.status_utime(), 1000 * k + cfg.host_clock_offset_us);
  }
  EXPECT_EQ(unsynced, cfg.clock_sync_samples - 1);
  EXPECT_EQ(d.robot_utime(), 299000);
  EXPECT_EQ(d.host_utime(), 299000 + cfg.host_clock_offset_us);
  EXPECT_EQ(d.estimated_offset_us(), cfg.host_clock_offset_us);
}

TEST(IiwaDriver, VelocityIsTheLowPassedDifferenceDesignedForFiveMilliseconds) {
  IiwaDriver d(drake_config(), limits(-3), limits(3));
  // A step to 1 rad/s: the first sample after it is (1 - alpha) of the raw 1 rad/s, alpha = 1 - dt/(dt + RC)
  // with dt 5 ms and RC = 1/(2 pi 40 Hz), whatever the 1 ms period.
  const double rc = 1 / (2 * M_PI * 40), alpha = 1 - 0.005 / (0.005 + rc);
  JointVector q = JointVector::Zero();
  ASSERT_TRUE(d.on_robot_state(0, q, JointVector::Zero()));
  EXPECT_DOUBLE_EQ(d.velocity()(0), 0.0);
  q(0) = 0.001;
  ASSERT_TRUE(d.on_robot_state(1000, q, JointVector::Zero()));
  EXPECT_NEAR(d.velocity()(0), 1 - alpha, 1e-12);
  q(0) = 0.002;
  ASSERT_TRUE(d.on_robot_state(2000, q, JointVector::Zero()));
  EXPECT_NEAR(d.velocity()(0), alpha * (1 - alpha) + (1 - alpha), 1e-12);
  EXPECT_LT(d.velocity()(0), 1.0);  // lags the true 1 rad/s
}

TEST(IiwaDriver, AnExternalTorqueOverItsJointLimitEndsTheDriver) {
  IiwaDriver d(drake_config(), limits(-3), limits(3));
  JointVector ext = JointVector::Zero();
  ext(6) = 5.9;  // joint 7's limit is 60 x 0.1 = 6 Nm
  EXPECT_TRUE(d.on_robot_state(0, JointVector::Zero(), ext));
  ext(6) = -6.1;
  EXPECT_FALSE(d.on_robot_state(1000, JointVector::Zero(), ext));
  EXPECT_NE(d.exit_reason().find("joint 7"), std::string::npos) << d.exit_reason();
}

TEST(IiwaDriver, TorqueOnlyHoldsWithItsPdOnceTheCommandIsOlderThanTheExpiry) {
  IiwaDriver d(drake_config(), limits(-3), limits(3));
  const JointVector q0 = JointVector::Constant(0.1);
  feed(d, 0, 300000, q0);
  d.on_commanding_entered(q0);
  // No command yet: the PD around the entry pose.
  JointVector q = q0;
  q(1) = 0.11;
  auto c = d.command(300000, q);
  EXPECT_EQ(c.source, DriverCommand::Source::kExpiredHold);
  EXPECT_NEAR(c.tau_nm(1), d.config().hold_kp(1) * (0.1 - 0.11), 1e-9);
  ASSERT_TRUE(d.on_command(300000, torque_command(300000, q0, 2.5)));
  c = d.command(340000, q0);
  EXPECT_EQ(c.source, DriverCommand::Source::kLcm);
  EXPECT_DOUBLE_EQ(c.tau_nm(3), 2.5);
  c = d.command(350000, q0);  // exactly 50 ms old: still live
  EXPECT_EQ(c.source, DriverCommand::Source::kLcm);
  JointVector moved = q0;
  moved(0) = 0.2;
  c = d.command(351000, moved);  // expired: hold where the arm was when it expired
  EXPECT_EQ(c.source, DriverCommand::Source::kExpiredHold);
  EXPECT_NEAR(c.tau_nm(0), 0.0, 1e-12);
  c = d.command(352000, q0);
  EXPECT_NEAR(c.tau_nm(0), d.config().hold_kp(0) * (0.2 - 0.1), 1e-9);
}

TEST(IiwaDriver, TheTorqueAppKeepsTheNewestCommandForEverAndClampsItsPositions) {
  auto cfg = drake_config();
  cfg.app = KukaApp::kTorque;
  IiwaDriver d(cfg, limits(-1), limits(1));
  const JointVector q0 = JointVector::Zero();
  feed(d, 0, 300000, q0);
  d.on_commanding_entered(q0);
  EXPECT_EQ(d.command(300000, q0).source, DriverCommand::Source::kEntryHold);
  ASSERT_TRUE(d.on_command(300000, torque_command(300000, JointVector::Constant(1.5), 3.0)));
  const auto c = d.command(300000 + 60'000'000, q0);  // a minute later: still that command
  EXPECT_EQ(c.source, DriverCommand::Source::kLcm);
  EXPECT_DOUBLE_EQ(c.tau_nm(0), 3.0);
  EXPECT_NEAR(c.q_rad(0), 1 - M_PI / 180, 1e-12);  // 1 deg inside the range
}

TEST(IiwaDriver, ReenteringCommandingHoldsAndIgnoresLcmUnlessRestartFri) {
  for (bool restart_fri : {false, true}) {
    auto cfg = drake_config();
    cfg.app = KukaApp::kTorque;
    cfg.restart_fri = restart_fri;
    IiwaDriver d(cfg, limits(-3), limits(3));
    const JointVector q0 = JointVector::Zero(), q1 = JointVector::Constant(0.3);
    feed(d, 0, 300000, q0);
    d.on_commanding_entered(q0);
    ASSERT_TRUE(d.on_command(300000, torque_command(300000, q0, 1.0)));
    d.on_commanding_entered(q1);  // the session left commanding and came back
    const auto c = d.command(301000, q1);
    EXPECT_EQ(d.inhibited(), !restart_fri);
    EXPECT_EQ(c.source, restart_fri ? DriverCommand::Source::kLcm : DriverCommand::Source::kEntryHold);
    EXPECT_DOUBLE_EQ(c.tau_nm(0), restart_fri ? 1.0 : 0.0);
  }
}

SimConfig drake_engine_config() {
  SimConfig cfg = default_config();  // configs/sim.yaml's driver section (hold gains for the simulated arm)
  cfg.driver.model = DriverModel::kDrake;
  cfg.driver.app = KukaApp::kTorqueOnly;
  finish_sim_config(cfg);
  return cfg;
}

TEST(IiwaDriverEngine, TheSessionGoesActiveWithoutACommandAndTheArmHolds) {
  Engine e(drake_engine_config());
  const JointVector q0 = e.arm_status().q_rad;
  EXPECT_EQ(e.arm_status().utime, -1);
  for (int k = 0; k < 1000; ++k) e.step_period();  // 1 s, no LCM command at all
  EXPECT_EQ(e.fri_state().session, Session::kCommandingActive);
  EXPECT_FALSE(e.fri_state().brakes);
  EXPECT_TRUE(e.publishes_status());
  EXPECT_EQ(e.arm_status().utime, e.utime());                          // synced (offset 0)
  EXPECT_LT((e.arm_status().q_rad - q0).cwiseAbs().maxCoeff(), 0.01);  // the driver's hold PD keeps the pose
}

TEST(IiwaDriverEngine, AnEarlyCommandEndsTheDriverAndBrakesTheArm) {
  Engine e(drake_engine_config());
  for (int k = 0; k < 100; ++k) e.step_period();
  const std::string why = e.submit_arm_command(hold(e, e.arm_status().q_rad));
  EXPECT_NE(why.find("exited"), std::string::npos) << why;
  EXPECT_FALSE(e.driver().running());
  e.step_period();
  EXPECT_TRUE(e.fri_state().brakes);
  EXPECT_EQ(e.fri_state().fault, Fault::kDriverExited);
  EXPECT_FALSE(e.publishes_status());
  EXPECT_EQ(count(e.take_events(), EventType::kFault), 1);
}

TEST(IiwaDriverEngine, AStaleCommandIsAppliedOnWithoutBrakesInTheTorqueApp) {
  SimConfig cfg = drake_engine_config();
  cfg.driver.app = KukaApp::kTorque;
  cfg.clock.period_us = 5000;
  finish_sim_config(cfg);
  Engine e(cfg);
  for (int k = 0; k < 100; ++k) e.step_period();  // 0.5 s: past the guard
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_TRUE(e.submit_arm_command(hold(e, q0)).empty());
  for (int k = 0; k < 200; ++k) e.step_period();  // 1 s without another command
  EXPECT_FALSE(e.fri_state().brakes);
  EXPECT_EQ(e.fri_state().session, Session::kCommandingActive);
  EXPECT_LT((e.arm_status().q_rad - q0).cwiseAbs().maxCoeff(),
            0.01);  // the app's impedance holds the set-point
}

TEST(IiwaDriverEngine, TheAppSetsThePeriod) {
  SimConfig cfg = drake_engine_config();
  cfg.driver.app = KukaApp::kTorque;  // 5 ms app on a 1 ms clock
  EXPECT_THROW(finish_sim_config(cfg), ConfigError);
}

}  // namespace
}  // namespace juggler::sim::test

// WsgDriver, the emulated drake-schunk-driver: loop rate, command pick-up, status conventions, the resend
// rule, the caps, homing at start.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "sim/engine/wsg_driver.hpp"

namespace juggler::sim::test {
namespace {

//! No homing, the gripper's state seen fresh every step: the loop rules alone.
WsgDriverConfig bare() {
  WsgDriverConfig c;
  c.home_at_start = false;
  c.gripper_update_period_us = 0;
  c.speed_from_pushes = false;
  c.speed_resolution_mm_s = 0;
  return c;
}

GripperState at(double gap_mm, double force_n = 0, double speed_mm_s = 0) {
  return {gap_mm, force_n, speed_mm_s};
}

WsgCommand cmd(double target_mm, double force_n, int64_t utime = 0) {
  return WsgCommand{utime, target_mm, force_n};
}

//! Steps every dt_us over [t0, t1) with a fixed gripper state; returns the times of the passes.
std::vector<int64_t> pass_times(WsgDriver& d, int64_t t0, int64_t t1, int64_t dt_us, const GripperState& g) {
  std::vector<int64_t> t;
  for (int64_t now = t0; now < t1; now += dt_us)
    if (d.step(now, g).ran) t.push_back(now);
  return t;
}

//! Runs steps at 1 ms up to (not including) the next pass; returns that pass.
WsgDriver::Pass next_pass(WsgDriver& d, int64_t* now, const GripperState& g) {
  for (int k = 0; k < 1000000; ++k) {
    const auto p = d.step(*now, g);
    *now += 1000;
    if (p.ran) return p;
  }
  ADD_FAILURE() << "no pass";
  return {};
}

TEST(WsgDriver, PassesEveryLoopPeriod) {
  WsgDriver d(bare());
  const auto t = pass_times(d, 0, 1000000, 1000, at(103));
  ASSERT_EQ(t.size(), 20u);  // 20 Hz
  for (size_t k = 0; k < t.size(); ++k) EXPECT_EQ(t[k], 50000 * static_cast<int64_t>(k));
}

TEST(WsgDriver, LoopPeriodIsASetting) {
  WsgDriverConfig c = bare();
  c.loop_period_us = 5000;
  WsgDriver fast(c), stock(bare());
  const auto tf = pass_times(fast, 0, 1000000, 1000, at(103));
  const auto ts = pass_times(stock, 0, 1000000, 1000, at(103));
  EXPECT_EQ(tf.size(), 200u);
  EXPECT_EQ(tf.size(), 10 * ts.size());
  EXPECT_EQ(tf[1] - tf[0], 5000);
}

TEST(WsgDriver, SleepStartsAfterThePassSoPassesDriftOnACoarseClock) {
  // Steps every 3 ms: a pass runs at the first step at or after last pass + 50 ms, and the next sleep
  // starts there (0, 51, 102, 153, 204 ms), not on a fixed 50 ms grid (0, 51, 102, 150, 201 ms).
  WsgDriver d(bare());
  const auto t = pass_times(d, 0, 220000, 3000, at(103));
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0], 0);
  EXPECT_EQ(t[1], 51000);
  EXPECT_EQ(t[3], 153000);
  EXPECT_EQ(t[4], 204000);
}

TEST(WsgDriver, CommandIsPickedUpAtTheNextPass) {
  WsgDriver d(bare());
  const GripperState free = at(103);
  ASSERT_TRUE(d.step(0, free).ran);
  // Just after a pass: it waits for the next one, 49 ms later.
  ASSERT_TRUE(d.on_command(cmd(40, 40)));
  for (int64_t now = 1000; now < 50000; now += 1000) EXPECT_FALSE(d.step(now, free).moved) << now;
  auto p = d.step(50000, free);
  ASSERT_TRUE(p.ran);
  ASSERT_TRUE(p.moved);
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, 33);
  // Just before a pass: picked up at once.
  for (int64_t now = 51000; now < 100000; now += 1000) d.step(now, free);
  ASSERT_TRUE(d.on_command(cmd(90, 40)));
  p = d.step(100000, free);
  ASSERT_TRUE(p.ran && p.moved);
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, 83);
}

TEST(WsgDriver, NewestArrivalWinsWhateverItsUtime) {
  WsgDriver d(bare());
  ASSERT_TRUE(d.step(0, at(103)).ran);
  d.on_command(cmd(40, 40, 2000));
  d.on_command(cmd(60, 40, 1000));  // older utime, later arrival
  int64_t now = 1000;
  const auto p = next_pass(d, &now, at(103));
  ASSERT_TRUE(p.moved);
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, 53);
  EXPECT_DOUBLE_EQ(d.executing_target_mm(), 60);
}

TEST(WsgDriver, PositionIsReportedAndCommandedAsBaseSeparation) {
  WsgDriver d(bare());
  d.on_command(cmd(60, 40));
  const auto p = d.step(0, at(50, 0, 0));
  ASSERT_TRUE(p.ran && p.moved);
  EXPECT_DOUBLE_EQ(p.status.position_mm, 57);  // gap + 7 mm
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, 53);  // commanded base separation - 7 mm
  EXPECT_DOUBLE_EQ(p.move.speed_mm_s, 420);    // always at full speed
  WsgDriverConfig c = bare();
  c.base_offset_mm = 0;
  WsgDriver flush(c);
  EXPECT_DOUBLE_EQ(flush.step(0, at(50)).status.position_mm, 50);
}

TEST(WsgDriver, ForceIsNegativeUnlessTheFingersOpen) {
  for (double v : {0.0, -10.0, -0.001, 0.001, 10.0}) {
    WsgDriver d(bare());
    const auto p = d.step(0, at(30, 25, v));
    ASSERT_TRUE(p.ran);
    EXPECT_DOUBLE_EQ(p.status.force_n, v > 0 ? 25 : -25) << "speed " << v;
    EXPECT_DOUBLE_EQ(p.status.speed_mm_s, v);
  }
}

TEST(WsgDriver, TheGrippersSpeedIsRoundedSoFingersAtRestOnABallReadANegativeForce) {
  WsgDriverConfig c = bare();
  c.speed_resolution_mm_s = 0.1;
  for (double v : {1e-9, -1e-9, 0.04}) {  // a squeezed ball's creep: at rest for the WSG
    WsgDriver d(c);
    const auto p = d.step(0, at(40, 10, v));
    EXPECT_EQ(p.status.speed_mm_s, 0.0) << v;
    EXPECT_DOUBLE_EQ(p.status.force_n, -10) << v;
  }
  WsgDriver d(c);
  const auto p = d.step(0, at(40, 10, 0.26));
  EXPECT_NEAR(p.status.speed_mm_s, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(p.status.force_n, 10);
}

TEST(WsgDriver, TheGrippersSpeedIsItsOpeningsChangeBetweenPushes) {
  WsgDriverConfig c = bare();
  c.gripper_update_period_us = 20000;
  c.loop_period_us = 20000;  // a pass at every push
  c.speed_from_pushes = true;
  c.speed_resolution_mm_s = 0.1;
  WsgDriver d(c);
  // fingers on a ball, vibrating: +-150 mm/s at every instant, the opening within half a micrometre
  int passes = 0;
  for (int64_t now = 0; now <= 100000; now += 1000) {
    const bool odd = (now / 1000) % 2;
    const auto p = d.step(now, at(40 - (odd ? 0 : 0.5e-3), 10, odd ? 150.0 : -150.0));
    if (!p.ran || now == 0) continue;  // the first push has no previous one: the rate at that instant
    ++passes;
    EXPECT_EQ(p.status.speed_mm_s, 0.0) << "t = " << now;      // at rest for the WSG ...
    EXPECT_DOUBLE_EQ(p.status.force_n, -10) << "t = " << now;  // ... so the force reads negative
  }
  EXPECT_EQ(passes, 5);
  // opening 10 mm over one 20 ms push interval: 500 mm/s, whatever the rate at that instant
  for (int64_t now = 101000; now < 120000; now += 1000) d.step(now, at(40, 0, 0));
  const auto p = d.step(120000, at(50, 0, 3));
  ASSERT_TRUE(p.ran);
  EXPECT_NEAR(p.status.speed_mm_s, 500, 1e-9);
}

TEST(WsgDriver, CommandedForceIsAbsoluteAndCappedAndPositionCappedAtTheStroke) {
  struct Case {
    double target, force, gap, force_sent;
  };
  for (const Case& k : {Case{50, -30, 43, 30}, Case{50, 200, 43, 120}, Case{150, 40, 103, 40},
                        Case{-20, 40, -27, 40}}) {  // no lower bound on the position
    WsgDriver d(bare());
    d.on_command(cmd(k.target, k.force));
    const auto p = d.step(0, at(60));
    ASSERT_TRUE(p.moved) << k.target << " " << k.force;
    EXPECT_DOUBLE_EQ(p.move.target_gap_mm, k.gap) << k.target;
    EXPECT_DOUBLE_EQ(p.move.force_n, k.force_sent) << k.force;
  }
}

//! A driver that has sent a close to 20 mm at 40 N and now holds an object: 37 mm base, 40 N measured.
WsgDriver holding(int64_t* now) {
  WsgDriver d(bare());
  d.on_command(cmd(20, 40));
  EXPECT_TRUE(d.step(0, at(96)).moved);  // 40 N against 0 N measured
  EXPECT_DOUBLE_EQ(d.executing_target_mm(), 20);
  *now = 50000;
  return d;
}

TEST(WsgDriver, ForceDeadbandIsAgainstTheMeasuredForce) {
  int64_t now = 0;
  WsgDriver d = holding(&now);
  const GripperState held = at(30, 40, 0);
  EXPECT_FALSE(next_pass(d, &now, held).moved);  // same command, measured = commanded
  for (double f : {45.0, 35.0, 44.9}) {          // within 5 N of the measured 40 N: not sent
    d.on_command(cmd(20, f));
    EXPECT_FALSE(next_pass(d, &now, held).moved) << f;
  }
  for (double f : {45.5, 34.5, -46.0}) {  // more than 5 N off: sent
    d.on_command(cmd(20, f));
    const auto p = next_pass(d, &now, held);
    ASSERT_TRUE(p.moved) << f;
    EXPECT_DOUBLE_EQ(p.move.force_n, std::abs(f));
  }
  // Not a change rule: an unchanged 40 N command is re-sent on every pass while the fingers move freely.
  d.on_command(cmd(20, 40));
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(next_pass(d, &now, at(60, 0, -400)).moved) << k;
}

TEST(WsgDriver, OnlyADirectionReversalResendsAPosition) {
  int64_t now = 0;
  WsgDriver d = holding(&now);
  const GripperState held = at(30, 40, 0);  // base 37, executing 20: closing
  for (double t : {10.0, 30.0, 36.9}) {     // still below the current position: not sent
    d.on_command(cmd(t, 40));
    EXPECT_FALSE(next_pass(d, &now, held).moved) << t;
    EXPECT_DOUBLE_EQ(d.executing_target_mm(), 20);
  }
  d.on_command(cmd(80, 40));  // above: reversal
  auto p = next_pass(d, &now, held);
  ASSERT_TRUE(p.moved);
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, 73);
  EXPECT_DOUBLE_EQ(d.executing_target_mm(), 80);
  const GripperState opening = at(43, 40, 100);  // base 50, executing 80: opening (force kept equal)
  d.on_command(cmd(100, 40));
  EXPECT_FALSE(next_pass(d, &now, opening).moved);
  d.on_command(cmd(40, 40));
  p = next_pass(d, &now, opening);
  ASSERT_TRUE(p.moved);
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, 33);
}

TEST(WsgDriver, AtRestOnTheExecutingTargetANewTargetIsNotSent) {
  // Strict inequalities: with the fingers exactly at the executing target, no side is "opposite".
  int64_t now = 0;
  WsgDriver d = holding(&now);
  const GripperState on_target = at(13, 40, 0);  // base 20 = executing
  for (double t : {5.0, 60.0}) {
    d.on_command(cmd(t, 40));
    EXPECT_FALSE(next_pass(d, &now, on_target).moved) << t;
  }
}

TEST(WsgDriver, BeforeAnyCommandItActsOnAZeroedOne) {
  // 0 mm at 0 N, executing target believed 0 mm: open fingers at 0 N measured stay put ...
  WsgDriver d(bare());
  int64_t now = 0;
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(next_pass(d, &now, at(103)).moved);
  EXPECT_DOUBLE_EQ(d.command().target_mm, 0);
  // ... and a gentle close (within 5 N of the measured 0 N) is never sent: same side as the believed 0 mm.
  d.on_command(cmd(50, 3));
  EXPECT_FALSE(next_pass(d, &now, at(103)).moved);
  // More than 5 N measured makes the zeroed command a move: close fully at 0 N.
  WsgDriver e(bare());
  const auto p = e.step(0, at(103, 8, 0));
  ASSERT_TRUE(p.moved);
  EXPECT_DOUBLE_EQ(p.move.target_gap_mm, -7);
  EXPECT_DOUBLE_EQ(p.move.force_n, 0);
}

TEST(WsgDriver, StatusShowsTheGrippersLastUpdateAndTheHostClock) {
  WsgDriverConfig c = bare();
  c.gripper_update_period_us = 20000;  // stock: updates at 0, 20, 40 ... ms
  c.host_clock_offset_us = 1700000000000000;
  WsgDriver d(c);
  std::vector<WsgStatus> s;
  for (int64_t now = 0; now <= 150000; now += 1000) {
    const auto p = d.step(now, at(1e-3 * now));  // the gap in mm equals the time in ms
    if (p.ran) s.push_back(p.status);
  }
  ASSERT_EQ(s.size(), 4u);
  EXPECT_DOUBLE_EQ(s[1].position_mm, 40 + 7);   // pass at 50 ms, last update at 40 ms
  EXPECT_DOUBLE_EQ(s[2].position_mm, 100 + 7);  // an update at the pass itself
  EXPECT_DOUBLE_EQ(s[3].position_mm, 140 + 7);
  EXPECT_EQ(s[3].utime, 150000 + c.host_clock_offset_us);
}

//! A gripper that runs at 420 mm/s to its target, gap clamped to 0..110 mm.
struct Fingers {
  double gap = 103, target = 103;
  GripperState step(double dt_s, const WsgDriver::Pass& p) {
    if (p.moved) target = std::clamp(p.move.target_gap_mm, 0.0, 110.0);
    const double dx = std::clamp(target - gap, -420 * dt_s, 420 * dt_s);
    gap += dx;
    return at(gap, 0, dx / dt_s);
  }
};

TEST(WsgDriver, HomesClosedThenOpenBeforeListening) {
  WsgDriver d{WsgDriverConfig()};
  Fingers f;
  GripperState g = at(f.gap);
  std::vector<WsgMove> legs;
  int64_t first_status = -1, first_listen = -1;
  for (int64_t now = 0; now < 2000000 && first_status < 0; now += 1000) {
    const bool kept = d.on_command(cmd(30, 40));  // lost while homing
    if (kept && first_listen < 0) first_listen = now;
    const auto p = d.step(now, g);
    if (p.homing) {
      EXPECT_FALSE(p.ran) << now;
    }
    if (p.homing && p.moved) legs.push_back(p.move);
    if (p.ran) {
      first_status = now;
      EXPECT_FALSE(p.moved);  // the commands sent while homing never arrived: the zeroed one moves nothing
      EXPECT_NEAR(p.status.position_mm, 110, 1e-9);
    }
    g = f.step(1e-3, p);
  }
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_DOUBLE_EQ(legs[0].target_gap_mm, -7);   // base 0: closed against the fingers' block
  EXPECT_DOUBLE_EQ(legs[1].target_gap_mm, 103);  // base 110
  // 103 mm closing and opening at 420 mm/s (0.25 s each) plus 0.1 s rest after each.
  EXPECT_GT(first_status, 650000);
  EXPECT_LT(first_status, 750000);
  EXPECT_FALSE(d.homing());
  EXPECT_EQ(first_listen, -1);  // the last offer came before the step that finished homing
  EXPECT_TRUE(d.on_command(cmd(30, 40)));
  // A fresh process homes again.
  d.restart();
  EXPECT_TRUE(d.step(3000000, g).homing);
  EXPECT_FALSE(d.on_command(cmd(30, 40)));
}

TEST(WsgDriver, EachHomingLegGivesUpAfterTheReplyTimeout) {
  WsgDriver d{WsgDriverConfig()};
  int64_t open_leg = -1, first_status = -1;
  for (int64_t now = 0; now < 9000000 && first_status < 0; now += 1000) {
    const auto p = d.step(now, at(50, 0, 10));  // never at rest
    if (now > 0 && p.moved && open_leg < 0) open_leg = now;
    if (p.ran) first_status = now;
  }
  EXPECT_EQ(open_leg, 4000000);
  EXPECT_EQ(first_status, 8000000);
}

}  // namespace
}  // namespace juggler::sim::test

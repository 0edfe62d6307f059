// The gripper profiles: the reference path the simulator's finger servo follows and the timing the planner
// takes from it.
#include <gtest/gtest.h>

#include <cmath>

#include "daemon/common/config.hpp"
#include "daemon/common/finger_motion.hpp"
#include "daemon/common/robot_description.hpp"

using namespace juggler;

namespace {
constexpr double kFingerKg = 0.05;  // each finger of the WSG 50 description
}

TEST(FingerMotion, TheDataSheetProfileIsTheTrapezoidFromRest) {
  const FingerMotion m = load_robot("iiwa7").gripper.motion;
  EXPECT_EQ(m.name, "wsg50");
  ASSERT_EQ(m.reference, FingerReference::kTrapezoid);
  // 10 mm at 5000 mm/s^2 stays below 420 mm/s: t = sqrt(2 d / a)
  EXPECT_NEAR(m.travel_time_s(50, 40, 34, 10, kFingerKg), std::sqrt(2 * 10.0 / 5000), 1e-12);
  // 60 mm: accelerate to 420 mm/s over 17.6 mm, then cruise
  const double s_acc = 420.0 * 420 / (2 * 5000);
  EXPECT_NEAR(m.travel_time_s(90, 30, 30, 10, kFingerKg), 420.0 / 5000 + (60 - s_acc) / 420, 1e-12);
  EXPECT_NEAR(m.speed_at_mm_s(34, 46, 90, 10, kFingerKg), std::sqrt(2 * 5000 * 12.0), 1e-9);
  EXPECT_DOUBLE_EQ(m.speed_at_mm_s(0, 100, 110, 10, kFingerKg), 420);
}

TEST(FingerMotion, TheSeedProfileIsAPdWithoutSpeedCap) {
  const FingerMotion m = load_robot("iiwa7", "seed", "seed").gripper.motion;
  EXPECT_EQ(m.name, "seed");
  ASSERT_EQ(m.reference, FingerReference::kStep);
  EXPECT_DOUBLE_EQ(m.force_max_n, 40);
  const double t = m.travel_time_s(50, 40, 34, 10, kFingerKg);
  // the PD's step response: 5 mm per finger toward a target 8 mm away (kp 400, kd 10, 50 g); faster than the
  // data sheet's trapezoid, slower than 5 ms
  EXPECT_GT(t, 0.005);
  EXPECT_LT(t, load_robot("iiwa7").gripper.motion.travel_time_s(50, 40, 34, 10, kFingerKg));
  // an undamped-free estimate: over the first 5 mm the PD force is at most kp * 8 mm = 3.2 N per finger
  EXPECT_GT(t, std::sqrt(2 * 0.005 / (400 * 0.008 / kFingerKg)));
  // a softer grip force limit slows it: at 1 N the force is capped below the PD's
  EXPECT_GT(m.travel_time_s(50, 40, 34, 1, kFingerKg), t);
  // heavier fingers are slower
  EXPECT_GT(m.travel_time_s(50, 40, 34, 10, 4 * kFingerKg), t);
  // a step reference reaches the target itself to 0.5 mm, in finite time
  EXPECT_TRUE(std::isfinite(m.travel_time_s(90, 50, 50, 10, kFingerKg)));
  EXPECT_GT(m.speed_at_mm_s(34, 46, 90, 10, kFingerKg), 0);
}

TEST(FingerMotion, TheIdealProfileClosesACatchWithinFiveMilliseconds) {
  const FingerMotion m = load_robot("iiwa7", "seed", "ideal").gripper.motion;
  EXPECT_LE(m.travel_time_s(50, 40, 34, 10, kFingerKg), 0.005);
  EXPECT_GT(m.drive_force_n, 0);
}

TEST(FingerPath, TheTrapezoidReachesTheTargetAndStops) {
  const FingerMotion m;  // the data sheet's
  FingerPath p{0.025, 0, false};
  int steps = 0;
  while (steps < 1000) {
    p.step(m, 0.017, 420, 1e-3);
    ++steps;
    EXPECT_LE(std::abs(p.vel_mps), 0.5e-3 * 420 + 1e-12);
    if (!p.moving) break;
  }
  EXPECT_DOUBLE_EQ(p.half_m, 0.017);
  EXPECT_EQ(p.vel_mps, 0);
  // 8 mm per finger at 2500 mm/s^2 (below 210 mm/s throughout): 2 sqrt(d / a) = 113 ms for the continuous
  // bang-bang path; the stepped path brakes on sqrt(2 a err) and snaps to the target when it gets there
  EXPECT_GT(steps, 95);
  EXPECT_LE(steps, 113);
}

TEST(FingerPath, TheDriveForceHoldsWhileMovingAndTheGripForceOnceArrived) {
  FingerMotion m;
  m.drive_force_n = 80;
  FingerPath p{0.02, -0.1, true};
  // far behind the path (5000 N/m x 30 mm): the drive's 80 N, not the 10 N grip force
  EXPECT_DOUBLE_EQ(p.force(m, 0.05, 0, 10), -80);
  EXPECT_NEAR(p.force(m, 0.021, 0, 10), -5000 * 0.001 - 30 * 0.1, 1e-9);  // within both: the PD itself
  p.moving = false;
  EXPECT_DOUBLE_EQ(p.force(m, 0.05, 0, 10), -10);
  m.drive_force_n = 0;  // no drive force: the commanded force throughout
  p.moving = true;
  EXPECT_DOUBLE_EQ(p.force(m, 0.05, 0, 10), -10);
}

TEST(FingerMotion, BadGripperProfilesNameTheKey) {
  try {
    load_robot("iiwa7", "manufacturer", "fastest");
    FAIL() << "an unknown gripper profile was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown gripper profile 'fastest'"), std::string::npos) << what;
    EXPECT_NE(what.find("wsg50, seed, ideal"), std::string::npos) << what;
  }
}

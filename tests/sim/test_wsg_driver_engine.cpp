// The engine with drake-schunk-driver emulated in front of the WSG (wsg_driver.model drake_schunk_driver):
// homing before it listens, status at its loop in base separation with the force's sign, commands picked up
// at its next pass, the fingers servoed to its moves; the ideal WSG as it was; the section's config checks.
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "tests/sim/sim_test_util.hpp"

namespace juggler::sim::test {
namespace {

SimConfig wsg_driver_config(double loop_ms = 50) {
  SimConfig cfg = default_config();  // configs/sim.yaml's wsg_driver section
  cfg.wsg_driver.model = WsgDriverModel::kDrake;
  cfg.wsg_driver.loop_period_us = std::llround(loop_ms * 1e3);
  finish_sim_config(cfg);
  return cfg;
}

double gap_mm(Engine& e) {
  return 1e3 * (e.data()->qpos[e.index().finger_qpos[0]] + e.data()->qpos[e.index().finger_qpos[1]]);
}

//! Steps (holding the arm braked: no arm command) until the driver has homed; returns the smallest gap seen.
double home(Engine& e) {
  double min_gap = 1e9;
  for (int k = 0; k < 5000 && e.wsg_driver().homing(); ++k) {
    EXPECT_FALSE(e.wsg_status_due()) << "a status while homing, t = " << e.utime();
    e.step_period();
    min_gap = std::min(min_gap, gap_mm(e));
  }
  EXPECT_FALSE(e.wsg_driver().homing());
  return min_gap;
}

//! Steps to the next instant the driver publishes; returns its utime.
int64_t next_pass(Engine& e) {
  for (int k = 0; k < 2000; ++k) {
    e.step_period();
    if (e.wsg_status_due()) return e.utime();
  }
  ADD_FAILURE() << "no pass in 2 s";
  return -1;
}

TEST(WsgDriverEngine, HomesClosedThenOpenAndHearsNothingMeanwhile) {
  const SimConfig cfg = wsg_driver_config();
  Engine e(cfg);
  EXPECT_TRUE(e.emulates_wsg_driver());
  EXPECT_TRUE(e.wsg_driver().homing());
  EXPECT_EQ(e.submit_wsg_command({0, 50.0, 20.0}),
            "");  // not refused: lost, the driver is not subscribed yet
  EXPECT_EQ(e.wsg_commands_lost(), 1);
  EXPECT_LT(home(e), 0.5);          // closed ...
  EXPECT_TRUE(e.wsg_status_due());  // ... then open, and its first pass at once
  const double open_gap = cfg.robot.gripper.stroke_max_mm - cfg.wsg_driver.base_offset_mm;
  EXPECT_NEAR(gap_mm(e), open_gap, 0.5);
  EXPECT_NEAR(e.wsg_status().position_mm, cfg.robot.gripper.stroke_max_mm, 0.5);  // base separation
  EXPECT_GT(e.utime(), 500000);  // two strokes at 420 mm/s and a settle each: most of a second
  EXPECT_LT(e.utime(), 1500000);
  // The lost command never acts: the zeroed command of a fresh driver sends nothing, the fingers stay open.
  for (int k = 0; k < 300; ++k) e.step_period();
  EXPECT_NEAR(gap_mm(e), open_gap, 0.5);
}

TEST(WsgDriverEngine, StatusComesAtTheDriversLoopStampedWithItsPass) {
  for (double loop_ms : {50.0, 20.0, 5.0}) {
    Engine e(wsg_driver_config(loop_ms));
    home(e);
    int64_t prev = e.utime();
    int passes = 0;
    for (int k = 0; k < 500; ++k) {
      e.step_period();
      if (!e.wsg_status_due()) continue;
      EXPECT_EQ(e.utime() - prev, std::llround(loop_ms * 1e3)) << loop_ms;
      EXPECT_EQ(e.wsg_status().utime, e.utime());  // host clock = sim time (no offset configured)
      prev = e.utime();
      ++passes;
    }
    EXPECT_EQ(passes, static_cast<int>(500 / loop_ms)) << loop_ms;
  }
}

TEST(WsgDriverEngine, ACommandMovesTheFingersFromTheNextPassOn) {
  const SimConfig cfg = wsg_driver_config(20);
  Engine e(cfg);
  home(e);
  const int64_t pass = next_pass(e);
  const double open_gap = gap_mm(e);
  e.step_period();  // 1 ms after the pass
  // Close to 60 mm of finger gap: the driver takes base separation.
  ASSERT_EQ(e.submit_wsg_command({e.utime(), 60.0 + cfg.wsg_driver.base_offset_mm, 20.0}), "");
  int64_t moved_at = -1;
  for (int k = 0; k < 500 && moved_at < 0; ++k) {
    e.step_period();
    if (gap_mm(e) < open_gap - 0.01) moved_at = e.utime();
  }
  ASSERT_GT(moved_at, 0);
  EXPECT_GT(moved_at, pass + 20000);         // nothing before the next pass, 19 ms after the command ...
  EXPECT_LE(moved_at, pass + 20000 + 6000);  // ... then at once (5000 mm/s^2 from rest)
  for (int k = 0; k < 400; ++k) e.step_period();
  EXPECT_NEAR(gap_mm(e), 60.0, 0.5);
  EXPECT_NEAR(e.wsg_status().position_mm, 60.0 + cfg.wsg_driver.base_offset_mm, 0.5);
}

TEST(WsgDriverEngine, AHeldBallReadsAsBaseSeparationWithANegativeForce) {
  const SimConfig cfg = wsg_driver_config();
  Engine e(cfg);
  home(e);
  ControlRequest drop;
  drop.type = ControlType::kLaunch;
  drop.ball_id = 0;
  drop.pos = e.grasp_point() + Eigen::Vector3d(0, 0, 0.15);
  ASSERT_EQ(e.control(drop), "");
  for (int k = 0; k < 600; ++k)
    e.step_period();  // the arm is braked (no arm command): it settles on the palm
  ASSERT_EQ(e.submit_wsg_command({e.utime(), cfg.wsg_driver.base_offset_mm, 40.0}), "");  // close to 0 mm gap
  bool closing_seen = false;
  for (int k = 0; k < 600; ++k) {
    e.step_period();
    if (!e.wsg_status_due()) continue;
    // the WSG's force has no sign: the driver negates it unless the fingers open
    if (e.wsg_status().speed_mm_s <= 0) {
      EXPECT_LE(e.wsg_status().force_n, 0.0) << "t = " << e.utime();
    }
    closing_seen = closing_seen || e.wsg_status().speed_mm_s < -1;
  }
  EXPECT_TRUE(closing_seen);
  EXPECT_EQ(e.balls()[0].phase, BallPhase::kHeld);
  EXPECT_EQ(count(e.take_events(), EventType::kCatch), 1);
  EXPECT_NEAR(e.wsg_status().position_mm, 40.0 + cfg.wsg_driver.base_offset_mm,
              2.0);                           // the 40 mm ball + 7 mm
  EXPECT_EQ(e.wsg_status().speed_mm_s, 0.0);  // at rest on the ball, as the WSG reports it
  EXPECT_NEAR(e.wsg_status().force_n, -40.0, 1.0);
  // Opening (a reversal: the driver sends it although the force is unchanged) lets the ball go.
  ASSERT_EQ(e.submit_wsg_command({e.utime(), 110.0, 40.0}), "");
  for (int k = 0; k < 400; ++k) e.step_period();
  EXPECT_EQ(count(e.take_events(), EventType::kRelease), 1);
  EXPECT_NEAR(gap_mm(e), 110.0 - cfg.wsg_driver.base_offset_mm, 0.5);
}

TEST(WsgDriverEngine, NonFiniteCommandsAreRefusedOthersPassOnAsTheDriverTakesThem) {
  Engine e(wsg_driver_config());
  home(e);
  EXPECT_NE(e.submit_wsg_command({0, NAN, 20.0}), "");
  EXPECT_NE(e.submit_wsg_command({0, 50.0, INFINITY}), "");
  // the driver takes |force| and caps the target at the stroke: nothing for the simulator to refuse
  EXPECT_EQ(e.submit_wsg_command({0, 500.0, -20.0}), "");
  EXPECT_EQ(e.wsg_driver().command().target_mm, 500.0);
}

TEST(WsgDriverEngine, TheIdealWsgTakesCommandsAtOnceAndReportsTheGap) {
  SimConfig cfg = default_config();
  ASSERT_EQ(cfg.wsg_driver.model, WsgDriverModel::kIdeal);
  Engine e(cfg);
  EXPECT_FALSE(e.emulates_wsg_driver());
  int due = 0;
  for (int k = 0; k < 100; ++k) {
    e.step_period();
    due += e.wsg_status_due();
  }
  EXPECT_EQ(due, static_cast<int>(100000 / cfg.clock.wsg_status_period_us));
  ASSERT_EQ(e.submit_wsg_command({e.utime(), 60.0, 20.0}), "");
  e.step_period();
  e.step_period();
  EXPECT_LT(gap_mm(e), cfg.wsg.initial_opening_mm - 0.001);  // moving within the period it came
  for (int k = 0; k < 400; ++k) e.step_period();
  EXPECT_NEAR(e.wsg_status().position_mm, 60.0, 0.5);  // the finger gap
  EXPECT_GE(e.wsg_status().force_n, 0.0);
}

TEST(WsgDriverEngine, BadSectionNamesTheKey) {
  YAML::Node base = YAML::LoadFile(config_dir() + "/sim.yaml");
  auto expect_error = [&](const char* key, const YAML::Node& value, const std::string& what) {
    YAML::Node n = YAML::Clone(base);
    n["wsg_driver"][key] = value;
    YAML::Emitter out;
    out << n;
    try {
      load_sim_config(ConfigNode::parse(out.c_str(), "test.yaml"));
      ADD_FAILURE() << "no error for " << key;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("model", YAML::Node("schunk"), "wsg_driver.model: expected 'ideal' or 'drake_schunk_driver'");
  expect_error("loop_ms", YAML::Node(0), "wsg_driver.loop_ms: must be in");
  expect_error("force_deadband_n", YAML::Node(-1), "wsg_driver.force_deadband_n");
  expect_error("base_offset_mm", YAML::Node(-7), "wsg_driver.base_offset_mm");
  expect_error("loop_period_ms", YAML::Node(50), "loop_period_ms");
  // a pass runs at most once per simulator period: a loop shorter than the Torque app's 5 ms is refused
  SimConfig cfg = wsg_driver_config(2);
  cfg.driver.model = DriverModel::kDrake;
  cfg.driver.app = KukaApp::kTorque;
  cfg.clock.period_us = 5000;
  EXPECT_THROW(finish_sim_config(cfg), ConfigError);
}

}  // namespace
}  // namespace juggler::sim::test

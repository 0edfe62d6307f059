// configs/controller.yaml loads; bad configs fail at start naming the key.
#include <gtest/gtest.h>

#include <fstream>

#include "daemon/controller/controller_config.hpp"

using namespace juggler;
using namespace juggler::controller;

namespace {
std::string error_of(const std::string& yaml) {
  try {
    load_controller_config(ConfigNode::parse(yaml, "test.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ControllerConfig, ShippedConfigLoads) {
  const auto c = load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/controller.yaml");
  EXPECT_EQ(c.robot, "iiwa7");
  EXPECT_TRUE(c.robot_compensates_gravity);
  EXPECT_GT(c.kp(0), 0);
  EXPECT_GT(c.robot_damping(0), 0);
}

TEST(ControllerConfig, BadConfigsNameTheKey) {
  EXPECT_NE(error_of("gains: {kp_nm_per_rad: [1, 2, 3]}").find("gains.kp_nm_per_rad"), std::string::npos)
      << error_of("gains: {kp_nm_per_rad: [1, 2, 3]}");
  EXPECT_NE(error_of("timeouts: {status_msec: 5}").find("status_msec"), std::string::npos);
  EXPECT_NE(error_of("dynamics: {evaluate_at: sometimes}").find("dynamics.evaluate_at"), std::string::npos);
  EXPECT_NE(error_of("timeouts: {status_ms: -1}").find("timeouts.status_ms"), std::string::npos);
  EXPECT_NE(error_of("realtime: {priority: 120}").find("realtime.priority"), std::string::npos);
  EXPECT_NE(error_of("robots: iiwa7").find("robots"), std::string::npos);
  EXPECT_EQ(error_of("robot: iiwa14"), "");
}

TEST(ControllerConfig, SafetyKnobsHaveUpperBoundsAndTheFileMustBeComplete) {
  const std::string e = error_of("tolerances: {limit_tolerance: 100}");
  EXPECT_NE(e.find("tolerances.limit_tolerance: must be in [0, 0.1]"), std::string::npos) << e;
  EXPECT_EQ(error_of("tolerances: {limit_tolerance: 0.05}"), "");
  // from a file, every key is required: a truncated file fails naming what it lost
  const std::string cut = ::testing::TempDir() + "/cut_controller.yaml";
  std::ofstream(cut) << "robot: iiwa7\nprofile: manufacturer\n";
  try {
    load_controller_config_file(cut);
    ADD_FAILURE() << "a truncated controller config was accepted";
  } catch (const ConfigError& x) {
    EXPECT_NE(std::string(x.what()).find("missing required key"), std::string::npos) << x.what();
  }
}

TEST(ControllerConfig, TheCellsLoadAndTheDriverKnobsAreChecked) {
  for (const char* cell : {"torque_only", "torque"}) {
    const auto c =
        load_controller_config_file(std::string(JUGGLER_SOURCE_DIR "/configs/cells/") + cell + ".yaml");
    EXPECT_GE(c.first_command_after_s, 0.3) << cell;
    EXPECT_GT(c.tracking_error_fault_rad, 0) << cell;
  }
  EXPECT_EQ(load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/cells/torque.yaml").period_us, 5000);
  // the cells' drake-schunk-driver speaks base separation; the simulator's ideal WSG the finger gap
  for (const char* cell : {"torque_only", "torque"})
    EXPECT_EQ(load_controller_config_file(std::string(JUGGLER_SOURCE_DIR "/configs/cells/") + cell + ".yaml")
                  .gripper.base_offset_mm,
              7)
        << cell;
  EXPECT_EQ(load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/controller.yaml").gripper.base_offset_mm,
            0);
  EXPECT_NE(error_of("gripper: {base_offset_mm: -1}").find("gripper.base_offset_mm: must be in [0, 50] mm"),
            std::string::npos);
  EXPECT_NE(error_of("gripper: {offset_mm: 7}").find("offset_mm"), std::string::npos);
  // the driver's start guard is 0.25 s: a first command sooner makes it exit
  EXPECT_NE(error_of("timeouts: {first_command_after_s: 0.1}").find("timeouts.first_command_after_s"),
            std::string::npos);
  EXPECT_NE(error_of("tolerances: {tracking_error_fault_rad: 1}").find("tolerances.tracking_error_fault_rad"),
            std::string::npos);
  EXPECT_NE(error_of("dynamics: {robot_damping_ratio: 1}").find("robot_stiffness_nm_per_rad"),
            std::string::npos);
  EXPECT_NE(error_of("dynamics: {robot_damping_ratio: 3, robot_stiffness_nm_per_rad: [1, 1, 1, 1, 1, 1, 1]}")
                .find("dynamics.robot_damping_ratio"),
            std::string::npos);
}

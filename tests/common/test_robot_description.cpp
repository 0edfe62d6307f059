#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "daemon/common/config.hpp"
#include "daemon/common/robot_description.hpp"
#include "daemon/common/robot_kdl.hpp"

using namespace juggler;

TEST(RobotDescription, LoadsBothArmsAndProfiles) {
  for (const char* name : {"iiwa7", "iiwa14"}) {
    const auto r = load_robot(name, "manufacturer");
    EXPECT_EQ(r.name, name);
    EXPECT_NEAR(r.upper()(0), 170 * M_PI / 180, 1e-12);
    EXPECT_NEAR(r.upper()(6), 175 * M_PI / 180, 1e-12);
    EXPECT_GT(r.profile.velocity_rad_s.minCoeff(), 1.0);
    EXPECT_LT(r.profile.velocity_rad_s.maxCoeff(), 3.2);
    const auto s = load_robot(name, "seed");
    EXPECT_DOUBLE_EQ(s.profile.velocity_rad_s(3), 10.0);
    EXPECT_DOUBLE_EQ(s.profile.torque_nm(6), 300.0);
  }
  EXPECT_DOUBLE_EQ(load_robot("iiwa7").profile.torque_nm(0), 176.0);
  EXPECT_DOUBLE_EQ(load_robot("iiwa14").profile.torque_nm(0), 320.0);
}

TEST(RobotDescription, ManufacturerLinkOffsets) {
  // Straight up at q = 0: base->A2, A2->A4, A4->A6, A6->flange (FACTS.md).
  for (auto [name, a2, a4, a6] :
       {std::tuple{"iiwa7", 0.34, 0.74, 1.14}, std::tuple{"iiwa14", 0.36, 0.78, 1.18}}) {
    const auto r = load_robot(name);
    double z = 0;
    std::array<double, 7> zj{};
    for (int i = 0; i < 7; ++i) zj[i] = (z += r.joints[i].origin.z());
    EXPECT_NEAR(zj[1], a2, 1e-12) << name;
    EXPECT_NEAR(zj[3], a4, 1e-12) << name;
    EXPECT_NEAR(zj[5], a6, 1e-12) << name;
    EXPECT_NEAR(zj[6] + r.flange.z() - zj[5], 0.126, 1e-12) << name;
  }
}

TEST(RobotDescription, BadConfigNamesKeyAndReason) {
  EXPECT_THROW(load_robot("no_such_robot"), ConfigError);
  try {
    load_robot("iiwa7", "fastest");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("profiles"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("fastest"), std::string::npos);
  }
  const std::string bad = "/tmp/juggler_bad_robot.yaml";
  {
    std::ifstream in(robot_file("iiwa7"));
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("mass: 2.7025"), 12, "mass: heavy ");
    std::ofstream(bad) << text;
  }
  try {
    load_robot(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("joints[0].mass"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected a number"), std::string::npos) << e.what();
  }
  {  // a limit far beyond any arm (a typo, or a limit loosened) fails at start
    std::ifstream in(robot_file("iiwa7"));
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("torque_nm: [176,"), 16, "torque_nm: [1e300,");
    std::ofstream(bad) << text;
  }
  try {
    load_robot(bad, "manufacturer");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("torque_nm[0]: a limit must be at most 1000"), std::string::npos)
        << e.what();
  }
}

TEST(RobotKinematics, StraightUpGraspPoint) {
  const auto r = load_robot("iiwa7");
  RobotKinematics k(r);
  const auto T = k.grasp_pose(JointVector::Zero());
  EXPECT_NEAR(T.translation().z(), 1.266 + r.gripper.grasp_point.z(), 1e-12);
  EXPECT_NEAR(T.translation().head<2>().norm(), 0, 1e-12);
  // Gravity torque vanishes straight up for the joints whose axes are vertical.
  const auto g = k.gravity(JointVector::Zero());
  EXPECT_NEAR(g(0), 0, 1e-9);
  // Inverse dynamics at rest equals gravity.
  EXPECT_LT((k.inverse_dynamics(JointVector::Constant(0.3), JointVector::Zero(), JointVector::Zero()) -
             k.gravity(JointVector::Constant(0.3)))
                .norm(),
            1e-9);
}

// The envelope: under the seed profile and the seed's contact model the seed's one-ball heights
// 0.2, 0.75 and 2 m are feasible.
#include <gtest/gtest.h>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/planner/feasibility.hpp"
#include "daemon/planner/planner_config.hpp"

using namespace juggler;
using namespace juggler::planner;

TEST(Feasibility, SeedProfileReproducesTheSeedHeights) {
  PlannerConfig cfg;
  load_planner_config(default_planner_config(), &cfg, nullptr, "seed");
  set_contact_model(&cfg, ContactModel::Instant);
  cfg.traj.nlopt_max_time_s = 1.0;
  Planner pl(load_robot("iiwa7", "seed"), cfg);
  EnvelopeOptions eo;
  eo.dwell_step_s = 0.05;
  for (double h : {0.2, 0.75, 2.0}) {
    double D = 0;
    std::string why;
    EXPECT_TRUE(feasible_apex(pl, 1, h, eo, &D, &why)) << h << " m: " << why;
    ASSERT_EQ(pl.set_pattern({1, h, D}), "");
    EXPECT_TRUE(pl.nominal().cycle_check.ok());
  }
}

TEST(Feasibility, ManufacturerEnvelopeIsBelowTheSeeds) {
  PlannerConfig cfg;
  load_planner_config(default_planner_config(), &cfg, nullptr, "manufacturer");
  cfg.traj.nlopt_max_time_s = 1.0;
  Planner pl(load_robot("iiwa7", "manufacturer"), cfg);
  double D = 0;
  std::string why;
  EXPECT_FALSE(feasible_apex(pl, 1, 2.0, EnvelopeOptions{}, &D, &why));
  EXPECT_FALSE(why.empty());
}

// The hand meets the ball's velocity at the throw and at the catch, so over the empty phase its mean vertical
// acceleration is the closed form's (g for one ball).
TEST(Feasibility, EmptyPhaseAccelerationMatchesTheNominalTail) {
  PlannerConfig cfg;
  load_planner_config(default_planner_config(), &cfg, nullptr, "manufacturer");
  Planner pl(load_robot("iiwa7", "manufacturer"), cfg);
  ASSERT_EQ(pl.set_pattern(cfg.pattern), "");
  const auto& n = pl.nominal();
  const double E = n.empty_s;
  const Eigen::Vector3d a = pl.arm().jacobian_v(n.tail.sample(0, 1).q) * n.tail.sample(0, 1).qd;
  const Eigen::Vector3d b = pl.arm().jacobian_v(n.tail.sample(E, 1).q) * n.tail.sample(E, 1).qd;
  const double mean_az = (a.z() - b.z()) / E;
  EXPECT_NEAR(mean_az, empty_phase_accel_mps2(1, n.flight_s, n.spec.dwell_s), 0.02 * kGravity);
  EXPECT_NEAR(empty_phase_accel_mps2(1, 0.35, 0.5), kGravity, 1e-12);
  for (int balls = 2; balls <= 4; ++balls)
    for (double D : {0.05, 0.2}) EXPECT_GE(empty_phase_accel_mps2(balls, 0.8, D), balls * kGravity);
}

// Every joint at its acceleration limit in the helpful direction gives a catching hand (gripper within 30 deg
// of up) less than 2 g vertically under the manufacturer profile: no two-ball one-hand pattern; the seed's 50
// rad/s^2 give several g.
TEST(Feasibility, ManufacturerAccelerationsCannotTurnTwoBallsAround) {
  for (const char* profile : {"manufacturer", "seed"}) {
    PlannerConfig cfg;
    load_planner_config(default_planner_config(), &cfg, nullptr, profile);
    Planner pl(load_robot("iiwa7", profile), cfg);
    const auto cap = vertical_accel_capacity(pl.arm(), pl.limits(), 30 * M_PI / 180, 20000);
    EXPECT_GT(cap.samples, 5000);
    EXPECT_LE(cap.gripper_up_mps2, cap.any_mps2);
    if (std::string(profile) == "manufacturer") {
      EXPECT_GT(cap.gripper_up_mps2, kGravity);  // one ball: possible
      EXPECT_LT(cap.gripper_up_mps2, 2 * kGravity) << profile;
    } else {
      EXPECT_GT(cap.gripper_up_mps2, 4 * kGravity) << profile;
    }
  }
}

// The datasheet profile's accelerations are what its torques give each joint on its own inertia (the robot
// files carry the figures juggler-feasibility --acceleration-bound prints); under it the joints' speeds, not
// their accelerations, bound the one-ball pattern of the configured posture.
TEST(Feasibility, TheDatasheetProfileIsBoundByTorqueAndSpeedAlone) {
  for (const char* robot : {"iiwa7", "iiwa14"}) {
    SCOPED_TRACE(robot);
    const RobotDescription ds = load_robot(robot, "datasheet"), mf = load_robot(robot, "manufacturer");
    EXPECT_EQ(ds.profile.torque_nm, mf.profile.torque_nm);
    EXPECT_EQ(ds.profile.velocity_rad_s, mf.profile.velocity_rad_s);
    const JointVector bound = torque_acceleration_bound(ds, 200000);
    for (int i = 0; i < kNumJoints; ++i) {
      EXPECT_NEAR(ds.profile.acceleration_rad_s2(i), bound(i), 0.01 * bound(i)) << "joint " << i + 1;
      // never below what the torque alone gives in the stretched-out posture (q = 0)
      RobotKinematics kin(ds);
      EXPECT_GE(bound(i), ds.profile.torque_nm(i) / kin.mass_matrix(JointVector::Zero())(i, i));
    }
  }
  PlannerConfig cfg;
  load_planner_config(default_planner_config(), &cfg, nullptr, "datasheet");
  cfg.traj.nlopt_max_time_s = 1.0;
  Planner pl(load_robot("iiwa7", "datasheet"), cfg);
  const EnvelopeEntry e = search_pattern(pl, 1);
  ASSERT_TRUE(e.exists) << e.blocked_by;
  EXPECT_NE(e.blocked_by.find("velocity limit"), std::string::npos) << e.blocked_by;
}

// Holds the KDL model (daemon/common/robot_kdl) against the MuJoCo model generated from the same robot
// description (sim/model): forward kinematics, Jacobian and inverse dynamics at random states of both arms.
#include <gtest/gtest.h>

#include <random>

#include "daemon/common/robot_kdl.hpp"
#include "sim/model/sim_model.hpp"

namespace juggler {
namespace {

struct Fixture {
  RobotDescription robot;
  sim::ModelPtr m;
  sim::DataPtr d;
  sim::ModelIndex ix;
};

Fixture make(const std::string& name) {
  Fixture f;
  f.robot = load_robot(name);
  sim::ModelOptions o;
  o.balls.count = 1;  // a free ball must not change the arm's dynamics
  f.m = sim::build_model(f.robot, o);
  f.d.reset(mj_makeData(f.m.get()));
  f.ix = sim::index_model(f.m.get(), 1);
  return f;
}

JointVector random_in(std::mt19937& rng, const JointVector& lo, const JointVector& hi) {
  JointVector v;
  for (int i = 0; i < kNumJoints; ++i) v(i) = std::uniform_real_distribution<double>(lo(i), hi(i))(rng);
  return v;
}

void set_state(Fixture& f, const JointVector& q, const JointVector& qd, const JointVector& qdd) {
  mj_resetData(f.m.get(), f.d.get());
  const double half_open = 0.5e-3 * f.robot.gripper.nominal_opening_mm;
  for (int i = 0; i < kNumJoints; ++i) {
    f.d->qpos[f.ix.arm_qpos[i]] = q(i);
    f.d->qvel[f.ix.arm_dof[i]] = qd(i);
    f.d->qacc[f.ix.arm_dof[i]] = qdd(i);
  }
  for (int k = 0; k < 2; ++k) f.d->qpos[f.ix.finger_qpos[k]] = half_open;
  mj_kinematics(f.m.get(), f.d.get());
  mj_comPos(f.m.get(), f.d.get());
  mj_comVel(f.m.get(), f.d.get());
}

class RobotModel : public ::testing::TestWithParam<std::string> {};

TEST_P(RobotModel, KdlAgreesWithMujoco) {
  Fixture f = make(GetParam());
  RobotKinematics kin(f.robot);
  std::mt19937 rng(42);
  const JointVector lo = f.robot.lower(), hi = f.robot.upper();
  const JointVector vmax = f.robot.profile.velocity_rad_s, amax = f.robot.profile.acceleration_rad_s2;
  std::vector<mjtNum> jacp(3 * f.m->nv), jacr(3 * f.m->nv), tau(f.m->nv);
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = random_in(rng, lo, hi), qd = random_in(rng, -vmax, vmax),
                      qdd = random_in(rng, -amax, amax);
    set_state(f, q, qd, qdd);

    const Eigen::Isometry3d T = kin.grasp_pose(q);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(f.d->site_xpos[3 * f.ix.grasp_site + r], T.translation()(r), 1e-6) << "trial " << trial;
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(f.d->site_xmat[9 * f.ix.grasp_site + 3 * r + c], T.linear()(r, c), 1e-6)
            << "trial " << trial;
    }

    mj_jacSite(f.m.get(), f.d.get(), jacp.data(), jacr.data(), f.ix.grasp_site);
    const auto J = kin.jacobian(q);
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < kNumJoints; ++i) {
        EXPECT_NEAR(jacp[r * f.m->nv + f.ix.arm_dof[i]], J(r, i), 1e-6) << "trial " << trial;
        EXPECT_NEAR(jacr[r * f.m->nv + f.ix.arm_dof[i]], J(3 + r, i), 1e-6) << "trial " << trial;
      }

    mj_rne(f.m.get(), f.d.get(), 1, tau.data());
    const JointVector tk = kin.inverse_dynamics(q, qd, qdd);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[f.ix.arm_dof[i]], tk(i), 1e-6) << "trial " << trial;

    // Gravity alone (zero velocity and acceleration).
    set_state(f, q, JointVector::Zero(), JointVector::Zero());
    mj_rne(f.m.get(), f.d.get(), 0, tau.data());
    const JointVector g = kin.gravity(q);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[f.ix.arm_dof[i]], g(i), 1e-6) << "trial " << trial;
    if (HasFailure()) break;
  }
}

INSTANTIATE_TEST_SUITE_P(BothArms, RobotModel, ::testing::Values("iiwa7", "iiwa14"));

TEST(SimModel, RejectsBadOptions) {
  const auto robot = load_robot("iiwa7");
  sim::ModelOptions o;
  o.timestep_s = 0.002;
  EXPECT_THROW(sim::make_mjcf(robot, o), std::invalid_argument);
  o = sim::ModelOptions();
  o.balls.restitution = 0;
  EXPECT_THROW(sim::make_mjcf(robot, o), std::invalid_argument);
}

TEST(SimModel, CamerasAndOffscreenSize) {
  const auto robot = load_robot("iiwa7");
  sim::ModelOptions o;
  o.cameras.push_back({"cam_a", {2, 0, 1}, {0, 0, 1}, 50, 800, 600});
  o.cameras.push_back({"cam_b", {0, 2, 1}, {0, 0, 1}, 40, 320, 900});
  auto m = sim::build_model(robot, o);
  auto ix = sim::index_model(m.get(), o.balls.count, o.cameras);
  ASSERT_EQ(ix.cameras.size(), 2u);
  EXPECT_EQ(m->vis.global.offwidth, 800);
  EXPECT_EQ(m->vis.global.offheight, 900);  // the largest of each
  EXPECT_NEAR(m->cam_fovy[ix.cameras[0]], 50, 1e-12);
  EXPECT_EQ(m->nbody, 1 + 7 + 3 + 3);  // world, links, wsg body + 2 fingers, 3 balls
}

}  // namespace
}  // namespace juggler

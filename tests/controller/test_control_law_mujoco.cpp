// The control law's feed-forward against MuJoCo's inverse dynamics (mj_rne) of the simulator's model,
// generated from the same robot description, with and without gravity (the robot-side compensation case).
#include <gtest/gtest.h>

#include <random>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/controller/control_law.hpp"
#include "sim/model/sim_model.hpp"
#include "tests/controller/helpers.hpp"

using namespace juggler;
using namespace juggler::controller;
using namespace juggler::test;

TEST(ControlLawMujoco, FeedforwardMatchesMjRne) {
  const auto rob = robot7();
  sim::ModelOptions o;
  o.balls.count = 0;
  auto m = sim::build_model(rob, o);
  sim::DataPtr d(mj_makeData(m.get()));
  const auto ix = sim::index_model(m.get(), 0);
  std::mt19937 rng(11);
  std::vector<mjtNum> tau(m->nv);
  for (bool robot_gravity : {false, true}) {
    auto cfg = config();
    cfg.robot_compensates_gravity = robot_gravity;
    ControlLaw law(rob, cfg);
    m->opt.gravity[2] = robot_gravity ? 0.0 : -kGravity;
    for (int trial = 0; trial < 50; ++trial) {
      JointVector q, qd, qdd;
      for (int i = 0; i < kNumJoints; ++i) {
        q(i) = std::uniform_real_distribution<double>(rob.lower()(i), rob.upper()(i))(rng);
        qd(i) = std::uniform_real_distribution<double>(-1, 1)(rng) * rob.profile.velocity_rad_s(i);
        qdd(i) = std::uniform_real_distribution<double>(-1, 1)(rng) * rob.profile.acceleration_rad_s2(i);
      }
      mj_resetData(m.get(), d.get());
      for (int i = 0; i < kNumJoints; ++i) {
        d->qpos[ix.arm_qpos[i]] = q(i);
        d->qvel[ix.arm_dof[i]] = qd(i);
        d->qacc[ix.arm_dof[i]] = qdd(i);
      }
      for (int k = 0; k < 2; ++k) d->qpos[ix.finger_qpos[k]] = 0.5e-3 * rob.gripper.nominal_opening_mm;
      mj_kinematics(m.get(), d.get());
      mj_comPos(m.get(), d.get());
      mj_comVel(m.get(), d.get());
      mj_rne(m.get(), d.get(), 1, tau.data());
      const JointVector ff = law.feedforward(q, qd, qdd, false);
      for (int i = 0; i < kNumJoints; ++i)
        EXPECT_NEAR(ff(i), tau[ix.arm_dof[i]], 1e-6)
            << "joint " << i + 1 << " trial " << trial << " gravity in overlay " << !robot_gravity;
      if (HasFailure()) return;
    }
  }
}

// Control law: spline derivatives against numerical ones; inverse dynamics against the KDL model's
// M(q) qdd + C(q, qd) qd + g(q) assembled from mass matrix, Coriolis and gravity (independent solver),
// and against known values (gravity compensated by the robot: zero overlay at rest; held ball mass).
#include <gtest/gtest.h>

#include <kdl/chaindynparam.hpp>
#include <random>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/controller/control_law.hpp"
#include "tests/controller/helpers.hpp"

using namespace juggler;
using namespace juggler::controller;
using namespace juggler::test;

namespace {

JointVector coriolis(const RobotDescription& rob, double held, const JointVector& q, const JointVector& qd) {
  const KDL::Chain chain = build_chain(rob, held);
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -kGravity));
  KDL::JntArray kq(kNumJoints), kqd(kNumJoints), c(kNumJoints);
  kq.data = q;
  kqd.data = qd;
  dyn.JntToCoriolis(kq, kqd, c);
  return c.data;
}

}  // namespace

TEST(ControlLaw, SegmentDerivativesMatchNumericalOnes) {
  const auto in = rest_to_rest(1, 1'000'000, home(), home() + JointVector::Constant(0.4), 2.0);
  const auto plan = prepare_plan(one_segment_plan(1, in), config(), robot7());
  ASSERT_EQ(plan->rejection, "");
  const auto& seg = plan->segments[0];
  for (std::int64_t t = 1'050'000; t < 2'950'000; t += 97'000) {
    const auto a = seg.sample(t, 3);
    const auto p = seg.sample(t + 10, 3), m = seg.sample(t - 10, 3);  // +-10 us
    EXPECT_LT((a.qd - (p.q - m.q) / 2e-5).norm(), 1e-5);
    EXPECT_LT((a.qdd - (p.qd - m.qd) / 2e-5).norm(), 1e-4);
  }
}

TEST(ControlLaw, FeedforwardIsMassMatrixCoriolisGravity) {
  const auto rob = robot7();
  auto cfg = config();
  cfg.robot_compensates_gravity = false;
  ControlLaw law(rob, cfg);
  RobotKinematics kin(rob);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 20; ++k) {
    JointVector q, qd, qdd;
    for (int j = 0; j < kNumJoints; ++j) {
      q(j) = u(rng) * 1.5;
      qd(j) = u(rng) * 1.5;
      qdd(j) = u(rng) * 5;
    }
    const JointVector expected = kin.mass_matrix(q) * qdd + coriolis(rob, 0, q, qd) + kin.gravity(q);
    const JointVector got = law.feedforward(q, qd, qdd, false);
    EXPECT_LT((got - expected).norm(), 1e-9 * (1 + expected.norm())) << k;
  }
}

TEST(ControlLaw, FeedforwardMatchesNumericalDerivativeOfMomentum) {
  // d/dt (M(q) qd) - 1/2 qd^T dM/dq qd + g = tau (Lagrange): check along a spline, numerically.
  const auto rob = robot7();
  auto cfg = config();
  cfg.robot_compensates_gravity = false;
  ControlLaw law(rob, cfg);
  RobotKinematics kin(rob);
  const auto plan = prepare_plan(
      one_segment_plan(1, rest_to_rest(1, 0, home(), home() + JointVector::Constant(0.5), 2.0)), cfg, rob);
  ASSERT_EQ(plan->rejection, "");
  const auto& seg = plan->segments[0];
  const double h = 1e-5;
  for (std::int64_t t = 300'000; t < 1'800'000; t += 250'000) {
    const auto s = seg.sample(t);
    const double ts = t * 1e-6;
    auto at = [&](double tt) { return seg.spline.evaluate(tt, 2); };
    const auto sp = at(ts + h), sm = at(ts - h);
    const JointVector dp = (kin.mass_matrix(sp.q) * sp.qd - kin.mass_matrix(sm.q) * sm.qd) / (2 * h);
    JointVector dTdq;
    for (int j = 0; j < kNumJoints; ++j) {
      JointVector e = JointVector::Zero();
      e(j) = h;
      dTdq(j) = 0.5 * s.qd.dot((kin.mass_matrix(s.q + e) - kin.mass_matrix(s.q - e)) * s.qd) / (2 * h);
    }
    const JointVector expected = dp - dTdq + kin.gravity(s.q);
    EXPECT_LT((law.feedforward(s.q, s.qd, s.qdd, false) - expected).norm(), 1e-5 * (1 + expected.norm()));
  }
}

TEST(ControlLaw, RobotSideGravityGivesZeroOverlayAtRest) {
  const auto rob = robot7();
  ControlLaw law(rob, config());  // robot_compensates_gravity: true
  JointSample des;
  des.q = home();
  EXPECT_LT(law.torque(des, state(0, home()), false).norm(), 1e-12);
  EXPECT_LT(law.torque(des, state(0, home()), true).norm(), 1e-12);
}

TEST(ControlLaw, HeldBallAddsItsWeight) {
  const auto rob = robot7();
  auto cfg = config();
  cfg.robot_compensates_gravity = false;
  ControlLaw law(rob, cfg);
  RobotKinematics kin(rob);
  // Arm horizontal along x (joint 2 at 90 deg): the ball's weight acts on joint 2 with the lever of the grasp
  // point.
  JointVector q = JointVector::Zero();
  q(1) = M_PI / 2;
  const JointVector z = JointVector::Zero();
  const JointVector d = law.feedforward(q, z, z, true) - law.feedforward(q, z, z, false);
  const double lever = kin.grasp_pose(q).translation().x();
  EXPECT_GT(lever, 0.9);
  EXPECT_NEAR(std::abs(d(1)), cfg.held_mass_kg * kGravity * lever, 1e-9);
}

TEST(ControlLaw, PdActsOnTheTrackingError) {
  const auto cfg = config();
  ControlLaw law(robot7(), cfg);
  JointSample des;
  des.q = home();
  des.qd(2) = 0.1;
  JointVector q = home();
  q(0) -= 0.01;
  const auto tau = law.torque(des, state(0, q), false);
  EXPECT_NEAR(tau(0), cfg.kp(0) * 0.01, 1e-6 * cfg.kp(0));
  EXPECT_GT(tau(2), 0.0);
}

TEST(ControlLaw, TheRobotsDampingRatioIsCompensatedAtTheMeasuredPose) {
  // KUKA's joint impedance damps qd with D_i = 2 ratio sqrt(K_i M_ii(q)): the overlay adds D(q) qd_des, from
  // the arm's inertia where it is measured (a stretched arm's joint 1 is damped more than a folded one's).
  const auto rob = robot7();
  auto with = load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/cells/torque.yaml");
  auto without = with;
  without.robot_damping_ratio = 0;
  without.robot_damping.setZero();
  ControlLaw a(rob, with), b(rob, without);
  RobotKinematics kin(rob);
  JointSample des;
  des.qd = JointVector::Constant(0.5);
  JointVector folded = home(), stretched = home();
  stretched(1) = 1.4;
  stretched(3) = -0.2;
  double d1[2] = {0, 0};
  int k = 0;
  for (const JointVector& q : {folded, stretched}) {
    des.q = q;
    const JointVector diff = a.torque(des, state(0, q), false) - b.torque(des, state(0, q), false);
    const Eigen::MatrixXd m = kin.mass_matrix(q);
    for (int i = 0; i < kNumJoints; ++i)
      EXPECT_NEAR(diff(i), 2 * with.robot_damping_ratio * std::sqrt(with.robot_stiffness(i) * m(i, i)) * 0.5,
                  1e-9)
          << i;
    d1[k++] = diff(0);
  }
  EXPECT_GT(d1[1], 1.5 * d1[0]);
}

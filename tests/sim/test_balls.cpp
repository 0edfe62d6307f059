// The engine in-process: balls in the gripper, under 5 g, at 8 m/s against a finger, events, reproducibility.
#include "tests/sim/sim_test_util.hpp"

namespace juggler::sim::test {
namespace {

constexpr double kG = 9.81;

//! Drops ball 0 into the open gripper, lets it settle, closes the gripper; returns the events.
std::vector<SimEvent> drop_and_close(Engine& e, const JointVector& q0) {
  ControlRequest launch;
  launch.type = ControlType::kLaunch;
  launch.ball_id = 0;
  launch.pos = e.grasp_point() + Eigen::Vector3d(0, 0, 0.15);
  EXPECT_EQ(e.control(launch), "");
  run_holding(e, q0, 600);
  EXPECT_EQ(e.submit_wsg_command({e.utime(), 0.0, 40.0}), "");
  run_holding(e, q0, 500);
  return e.take_events();
}

TEST(Balls, BallDroppedIntoTheClosedGripperIsHeld) {
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  const auto ev = drop_and_close(e, q0);
  EXPECT_EQ(count(ev, EventType::kLaunch), 1);
  EXPECT_EQ(count(ev, EventType::kCatch), 1);
  EXPECT_EQ(count(ev, EventType::kDrop), 0);
  EXPECT_EQ(e.balls()[0].phase, BallPhase::kHeld);
  EXPECT_LT((e.balls()[0].pos - e.grasp_point()).norm(), 0.015);
  EXPECT_NEAR(e.wsg_status().position_mm, 40.0, 2.0);  // fingers stopped by the 40 mm ball
  EXPECT_NEAR(e.wsg_status().force_n, 40.0, 1.0);
  EXPECT_LT((e.arm_status().q_rad - q0).cwiseAbs().maxCoeff(), 2e-3);  // the ball barely disturbs the arm
  // Opening releases it: it falls onto the palm between the fingers, no longer held.
  EXPECT_EQ(e.submit_wsg_command({e.utime(), 110.0, 40.0}), "");
  run_holding(e, q0, 300);
  EXPECT_EQ(count(e.take_events(), EventType::kRelease), 1);
}

TEST(Balls, HeldBallSurvivesFiveGOfHandAcceleration) {
  // In the hand's frame a hand acceleration a is an extra gravity -a: with the arm braked, turn gravity to
  // g - a for |a| = 5 g in six directions (along and across the fingers, up, down).
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  drop_and_close(e, q0);
  ASSERT_EQ(e.balls()[0].phase, BallPhase::kHeld);
  for (int k = 0; k < 100; ++k) e.step_period();  // no commands: the brakes lock the arm
  ASSERT_TRUE(e.fri_state().brakes);
  const Eigen::Vector3d rel0 = e.balls()[0].pos - e.grasp_point();
  const Eigen::Vector3d dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& a : dirs) {
    const Eigen::Vector3d geff = Eigen::Vector3d(0, 0, -kG) - 5 * kG * a;
    for (int k = 0; k < 3; ++k) e.mutable_model()->opt.gravity[k] = geff(k);
    double worst = 0;
    for (int k = 0; k < 300; ++k) {
      e.step_period();
      worst = std::max(worst, (e.balls()[0].pos - e.grasp_point() - rel0).norm());
    }
    EXPECT_EQ(e.balls()[0].phase, BallPhase::kHeld) << "a = " << a.transpose();
    EXPECT_LT(worst, 0.005) << "a = " << a.transpose();
  }
  EXPECT_EQ(count(e.take_events(), EventType::kDrop), 0);
}

TEST(Balls, FastBallDoesNotTunnelThroughAFinger) {
  for (double speed : {8.0, 12.0}) {
    Engine e(default_config());  // braked arm, open gripper
    mjModel* m = e.mutable_model();
    for (int k = 0; k < 3; ++k) m->opt.gravity[k] = 0;
    const int g = e.index().finger_geom[1];  // right finger, outer face at +x of its frame
    const Eigen::Vector3d c(e.data()->geom_xpos[3 * g], e.data()->geom_xpos[3 * g + 1],
                            e.data()->geom_xpos[3 * g + 2]);
    const Eigen::Vector3d x(e.data()->geom_xmat[9 * g], e.data()->geom_xmat[9 * g + 3],
                            e.data()->geom_xmat[9 * g + 6]);
    ControlRequest shot;
    shot.type = ControlType::kLaunch;
    shot.ball_id = 0;
    shot.pos = c + 0.08 * x;
    shot.vel = -speed * x;
    ASSERT_EQ(e.control(shot), "");
    for (int k = 0; k < 40; ++k) e.step_period();
    const double side = (e.balls()[0].pos - c).dot(x);
    EXPECT_GT(side, 0.0) << speed << " m/s: the ball went through the finger";
    EXPECT_GT(e.balls()[0].vel.dot(x), 0.5) << speed << " m/s: no bounce";
  }
}

TEST(Balls, ContactAndDropEvents) {
  Engine e(default_config());
  ControlRequest a;
  a.type = ControlType::kLaunch;
  a.ball_id = 0;
  a.pos = {-0.5, 0.5, 1.0};
  a.vel = {1, 0, 0};
  ControlRequest b = a;
  b.ball_id = 1;
  b.pos = {0.5, 0.5, 1.0};
  b.vel = {-1, 0, 0};
  ASSERT_EQ(e.control(a), "");
  ASSERT_EQ(e.control(b), "");
  for (int k = 0; k < 1000; ++k) e.step_period();
  const auto ev = e.take_events();
  EXPECT_EQ(count(ev, EventType::kBallContact), 1);
  EXPECT_EQ(count(ev, EventType::kDrop), 2);
  EXPECT_EQ(e.balls()[0].phase, BallPhase::kDropped);
  EXPECT_EQ(e.balls()[2].phase, BallPhase::kIdle);
  EXPECT_NE(e.control(ControlRequest{0, ControlType::kLaunch, 7, {}, {}, 0}), "");  // no ball 7
}

TEST(Balls, LauncherThrowsToTheGraspPointAndSeedsNoise) {
  auto run = [](uint64_t seed, double noise) {
    SimConfig cfg = default_config();
    cfg.seed = seed;
    cfg.launcher.noise_mps = noise;
    Engine e(cfg);
    ControlRequest t;
    t.type = ControlType::kLaunchToGripper;
    EXPECT_EQ(e.control(t), "");
    double closest = 1e9;
    std::vector<BallState> at_300ms;
    for (int k = 0; k < 700; ++k) {
      e.step_period();
      closest = std::min(closest, (e.balls()[0].pos - e.grasp_point()).norm());
      if (k == 300) at_300ms = e.balls();
    }
    return std::make_pair(closest, at_300ms);
  };
  EXPECT_LT(run(1, 0.0).first, 0.01);
  const auto a = run(7, 0.05).second, b = run(7, 0.05).second, c = run(8, 0.05).second;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pos, b[i].pos);  // bitwise: same seed, same states
    EXPECT_EQ(a[i].vel, b[i].vel);
  }
  EXPECT_NE(a[0].pos, c[0].pos);
}

}  // namespace
}  // namespace juggler::sim::test

// The juggle supervisor as a plain step(input) -> outputs, with the real planner core: it waits for the
// controller to hold the arm on a commanding robot, moves to the catch configuration, asks for a ball, plans
// the catch of a ball falling toward the hand, stops when the ball states show it fell past the hand, starts
// over when the controller re-latches, and acts only on rejections of its own plans.
#include <gtest/gtest.h>

#include "daemon/planner/juggle_supervisor.hpp"

using namespace juggler;
using namespace juggler::planner;

namespace {

int64_t us(double t_s) { return static_cast<int64_t>(std::llround(t_s * 1e6)); }

struct Rig {
  PlannerConfig cfg;
  ProcessConfig pc;
  RobotDescription robot;
  std::unique_ptr<JuggleSupervisor> sup;
  double t = 0.001;
  Rig() {
    load_planner_config(default_planner_config(), &cfg, &pc, "seed");
    cfg.traj.nlopt_max_time_s = 1.0;  // evaluation-limited, whatever the machine's load
    cfg.pattern = {1, 0.2, 0.5};
    pc.profile = "seed";
    pc.launch_first_ball = true;
    robot = load_robot("iiwa7", "seed");
    sup = std::make_unique<JuggleSupervisor>(robot, cfg, pc);
  }
  ControllerReport holding(long long activations = 1, int64_t rejected = 0, int64_t rejected_id = -1,
                           bool commanding = true) const {
    ControllerReport c;
    c.active = c.holding = c.q_finite = true;
    c.robot_commanding = commanding;
    c.q = cfg.q_throw;
    c.activations = activations;
    c.plans_rejected = rejected;
    c.rejected_plan_id = rejected_id;
    return c;
  }
  SupervisorOutputs tick(double dt_s = 0.001) {
    t += dt_s;
    return sup->step(ArmClock{us(t)});
  }
  //! The ground-truth state of ball 0 on `ball` now.
  BallsSeen seen(const BallFlight& ball) const {
    BallObservation b;
    b.id = 0;
    b.utime = us(t);
    b.p = ball.position(t);
    b.v = ball.velocity(t);
    b.in_flight = true;
    return BallsSeen{{b}};
  }
  //! Ticks until a plan is asked for (at most max_s); the outputs with it.
  SupervisorOutputs until_plan(double max_s, const BallFlight* ball = nullptr) {
    for (double end = t + max_s; t < end;) {
      if (ball) sup->step(seen(*ball));
      auto out = tick(0.005);
      if (!out.plans.empty()) return out;
    }
    return {};
  }
  //! To the catch configuration: the controller holds, the first plan goes out; ticks past its end.
  SupervisorOutputs to_catch_pose() {
    sup->step(holding());
    auto first = tick();
    EXPECT_EQ(first.plans.size(), 1u);
    SupervisorOutputs out;
    for (int i = 0; i < 10000 && out.feeds.empty(); ++i) out = tick(0.005);
    return out;
  }
};

}  // namespace

TEST(JuggleSupervisor, NoPlanUntilTheRobotCommandsAndTheControllerHoldsTheArm) {
  Rig r;
  ASSERT_TRUE(r.sup->nominal().ok) << r.sup->status().last_message;
  EXPECT_TRUE(r.tick().plans.empty());
  r.sup->step(r.holding(1, 0, -1, false));
  EXPECT_TRUE(r.tick().plans.empty()) << "the robot does not follow the controller yet";
  r.sup->step(r.holding());
  const auto out = r.tick();
  ASSERT_EQ(out.plans.size(), 1u);
  const auto& p = out.plans[0];
  EXPECT_EQ(p.id, 1);
  EXPECT_EQ(p.what, "move to the catch configuration");
  // from where the controller holds the arm, at the splice time, to the catch configuration, gripper open
  EXPECT_NEAR(p.plan.t_begin(), r.t + r.pc.splice_lead_s, 1e-9);
  EXPECT_LT((p.plan.sample(p.plan.t_begin(), 0).q - r.cfg.q_throw).norm(), 1e-9);
  EXPECT_LT((p.plan.sample(p.plan.t_end(), 0).q - r.sup->nominal().cycle.sample(0, 0).q).norm(), 0.5);
  ASSERT_EQ(p.plan.events.size(), 1u);
  EXPECT_FALSE(p.plan.events[0].close);
  EXPECT_EQ(r.sup->phase(), Phase::MovingToCatch);
  EXPECT_EQ(r.sup->status().plans, 1);
}

TEST(JuggleSupervisor, AtTheCatchPoseItAsksForABallAndPlansTheCatchOfOneFallingTowardTheHand) {
  Rig r;
  const auto at = r.to_catch_pose();
  ASSERT_EQ(at.feeds.size(), 1u) << "a ball is asked for once at the catch configuration";
  EXPECT_EQ(r.sup->phase(), Phase::Waiting);
  // the fed ball flies as asked; the catch is planned from its states
  const BallFlight ball{at.feeds[0].from, at.feeds[0].v, r.t};
  const auto out = r.until_plan(3.0, &ball);
  ASSERT_EQ(out.plans.size(), 1u) << r.sup->status().last_message;
  EXPECT_EQ(out.plans[0].what, "first catch of ball 0");
  EXPECT_EQ(r.sup->phase(), Phase::Juggling);
  // the fingers close about when the ball reaches the catch height
  const double t_catch = ball.t0_s + time_to_descend_to(ball, r.sup->nominal().p_catch.z());
  bool closes = false;
  for (const auto& e : out.plans[0].plan.events)
    closes = closes || (e.close && std::abs(e.t_s - t_catch) < 0.1);
  EXPECT_TRUE(closes);
  const auto st = r.sup->status();
  EXPECT_EQ(st.next_catch_ball, 0);
  EXPECT_NEAR(st.next_catch_s, t_catch, r.cfg.catch_window_s + 1e-6);
  EXPECT_EQ(st.failures, 0);
  EXPECT_EQ(st.solve_ms.size(), 1u);

  // the ball is missed: its states show it falling past the hand (0.25 m below the catch height); the arm
  // stops where it is (a stop plan), and a new ball is asked for after the delay
  const double zc = r.sup->nominal().p_catch.z();
  BallsSeen fell = r.seen(ball);
  fell.balls[0].p.z() = zc - 0.1;
  fell.balls[0].v = Eigen::Vector3d(0, 0, -3);
  EXPECT_TRUE(r.sup->step(fell).plans.empty()) << "0.1 m below the catch height: not yet a drop";
  fell.balls[0].p.z() = zc - 0.25;
  const auto dropped = r.sup->step(fell);
  ASSERT_EQ(dropped.plans.size(), 1u);
  EXPECT_EQ(dropped.plans[0].what, "stop: ball dropped");
  EXPECT_EQ(r.sup->phase(), Phase::Stopped);
  EXPECT_EQ(r.sup->status().drops_seen, 1) << "counted on PLANNER_STATUS (the run summary's runs of catches)";
  for (int i = 0; i < 2000 && r.sup->phase() == Phase::Stopped; ++i) r.tick(0.005);
  EXPECT_EQ(r.sup->phase(), Phase::WaitStatus) << "starts over after the relaunch delay";
}

TEST(JuggleSupervisor, OnlyARejectionOfItsOwnPlanOrARelatchSendsItBackToTheStart) {
  Rig r;
  r.sup->step(r.holding());
  ASSERT_EQ(r.tick().plans.size(), 1u);
  ASSERT_EQ(r.sup->phase(), Phase::MovingToCatch);
  // someone else's plan (id 99) was rejected: not ours
  r.sup->step(r.holding(1, 1, 99));
  EXPECT_EQ(r.sup->phase(), Phase::MovingToCatch);
  // ours (id 1): moving to the catch configuration starts again from the controller's pose
  r.sup->step(r.holding(1, 2, 1));
  EXPECT_EQ(r.sup->phase(), Phase::WaitStatus);
  EXPECT_NE(r.sup->status().last_message.find("controller rejected a plan"), std::string::npos);
  const auto again = r.tick();
  ASSERT_EQ(again.plans.size(), 1u);
  EXPECT_EQ(again.plans[0].id, 2);
  // the controller latched the arm anew (a restart): begin again
  r.sup->step(r.holding(2, 2, 1));
  EXPECT_EQ(r.sup->phase(), Phase::WaitStatus);
  EXPECT_NE(r.sup->status().last_message.find("re-latched"), std::string::npos);
}

TEST(JuggleSupervisor, ABallOnTheFloorOrRisingBelowTheHandIsNoDrop) {
  Rig r;
  r.to_catch_pose();
  ASSERT_EQ(r.sup->phase(), Phase::Waiting);
  const double zc = r.sup->nominal().p_catch.z();
  // a fed ball rising from below the hand, and one lying on the floor (z = 0.02 m, falling a little)
  BallObservation rising, lying;
  rising.id = 1;
  lying.id = 2;
  rising.utime = lying.utime = us(r.t);
  rising.p = Eigen::Vector3d(0.8, 0.2, zc - 0.3);
  rising.v = Eigen::Vector3d(0, 0, 3);
  lying.p = Eigen::Vector3d(0.5, 0.5, 0.02);
  lying.v = Eigen::Vector3d(0, 0, -0.1);
  rising.in_flight = lying.in_flight = true;
  const auto out = r.sup->step(BallsSeen{{rising, lying}});
  EXPECT_TRUE(out.plans.empty());
  EXPECT_EQ(r.sup->phase(), Phase::Waiting) << r.sup->status().last_message;
  EXPECT_EQ(r.sup->status().drops_seen, 0);
}

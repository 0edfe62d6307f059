// Plan validation (each rejection reason), splicing, run-out to a smooth stop, stale plans, gripper events.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/controller/helpers.hpp"

using namespace juggler;
using namespace juggler::controller;
using namespace juggler::test;

namespace {

std::string reason_of(const PlanInput& p) { return prepare_plan(p, config(), robot7())->rejection; }

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// A controller activated at home at t = 1 ms, with the plan queue empty.
struct Rig {
  Controller c{config(), robot7()};
  Command cmd;
  std::int64_t now = 1000;
  Rig() { c.update(state(now, home()), cmd); }
  // Perfect tracking: the measured state is the previous command.
  void run_until(std::int64_t utime) {
    while (now < utime) {
      now += 1000;
      c.update(state(now, cmd.q_rad, c.desired().qd), cmd);
    }
  }
  bool submit(const PlanInput& in) {
    auto p = prepare_plan(in, c.config(), c.robot());
    PreparedPlan* raw = p.release();
    const bool ok = c.submit(raw);
    if (!ok) delete raw;
    PreparedPlan* r = nullptr;
    while (c.take_retired(r)) delete r;
    return ok;
  }
  ~Rig() {
    PreparedPlan* r = nullptr;
    c.deactivate(Mode::kHold);
    while (c.take_retired(r)) delete r;
  }
};

JointVector target() {
  JointVector q = home();
  q(0) += 0.5;
  q(3) += 0.3;
  return q;
}

}  // namespace

TEST(PlanValidation, AcceptsASmoothPlan) {
  EXPECT_EQ(reason_of(one_segment_plan(1, rest_to_rest(1, 0, home(), target(), 2.0))), "");
}

TEST(PlanValidation, RejectsWrongSizes) {
  auto s = rest_to_rest(1, 0, home(), target(), 2.0);
  s.knots.pop_back();
  EXPECT_TRUE(has(reason_of(one_segment_plan(1, s)), "knots")) << reason_of(one_segment_plan(1, s));
  EXPECT_TRUE(has(reason_of(PlanInput{}), "no segments"));
}

TEST(PlanValidation, RejectsNonIncreasingKnots) {
  auto s = rest_to_rest(1, 0, home(), target(), 2.0);
  std::swap(s.knots[7], s.knots[8]);
  EXPECT_TRUE(has(reason_of(one_segment_plan(1, s)), "knots decrease")) << reason_of(one_segment_plan(1, s));
}

TEST(PlanValidation, RejectsNonFinite) {
  auto s = rest_to_rest(1, 0, home(), target(), 2.0);
  s.control_points[4][2] = std::nan("");
  EXPECT_TRUE(has(reason_of(one_segment_plan(1, s)), "control point 4 joint 3 is not finite"));
  auto k = rest_to_rest(1, 0, home(), target(), 2.0);
  k.knots[7] = INFINITY;
  EXPECT_TRUE(has(reason_of(one_segment_plan(1, k)), "not finite"));
}

TEST(PlanValidation, RejectsSpeedBeyondProfile) {
  JointVector far = home();
  far(0) += 2.5;  // 2.5 rad in 1 s: beyond joint 1's 1.71 rad/s
  const auto why = reason_of(one_segment_plan(1, rest_to_rest(1, 0, home(), far, 1.0)));
  EXPECT_TRUE(has(why, "joint 1 speed")) << why;
}

TEST(PlanValidation, RejectsPositionBeyondRange) {
  JointVector far = home();
  far(1) = 2.09;  // range 120 deg = 2.094 rad, margin 0.035
  const auto why = reason_of(one_segment_plan(1, rest_to_rest(1, 0, home(), far, 4.0)));
  EXPECT_TRUE(has(why, "joint 2 position")) << why;
}

TEST(PlanValidation, RejectsDiscontinuousSegmentsAndGaps) {
  PlanInput p = one_segment_plan(1, rest_to_rest(1, 0, home(), target(), 1.0));
  JointVector other = target();
  other(2) += 0.01;  // 10 mrad jump
  p.segments.push_back(rest_to_rest(2, 1'000'000, other, home(), 1.0));
  EXPECT_TRUE(has(reason_of(p), "joint 3 position jumps")) << reason_of(p);
  p.segments[1] = rest_to_rest(2, 1'200'000, target(), home(), 1.0);
  EXPECT_TRUE(has(reason_of(p), "gap")) << reason_of(p);
  p.segments[1] = rest_to_rest(2, 1'000'000, target(), home(), 1.0);
  EXPECT_EQ(reason_of(p), "");
}

TEST(PlanValidation, RejectsBadGripperEventsAndHeldMass) {
  PlanInput p = one_segment_plan(1, rest_to_rest(1, 0, home(), target(), 1.0));
  p.events.push_back(GripperEvent{500'000, 150, 40, 0, true, false});
  EXPECT_TRUE(has(reason_of(p), "target width")) << reason_of(p);
  p.events[0].width_mm = 40;
  p.held_mass_kg = 0.5;
  EXPECT_TRUE(has(reason_of(p), "held_mass_kg")) << reason_of(p);
}

TEST(PlanSplice, RejectsPlansTooFarInThePastOrFuture) {
  Rig r;
  r.run_until(1'000'000);
  EXPECT_FALSE(r.submit(one_segment_plan(1, rest_to_rest(1, 500'000, home(), target(), 2.0))));
  EXPECT_TRUE(has(r.c.status().last_rejection, "in the past")) << r.c.status().last_rejection;
  EXPECT_FALSE(r.submit(one_segment_plan(2, rest_to_rest(1, 20'000'000, home(), target(), 2.0))));
  EXPECT_TRUE(has(r.c.status().last_rejection, "in the future")) << r.c.status().last_rejection;
  EXPECT_EQ(r.c.status().plans_rejected, 2);
  EXPECT_EQ(r.c.status().rejected_plan_id, 2);  // typed: which plan and why, no text to parse
  EXPECT_EQ(r.c.status().rejection_reason, RejectReason::kTiming);
  EXPECT_EQ(r.c.status().mode, Mode::kHold);
}

TEST(PlanSplice, RejectsADiscontinuousSpliceAndKeepsTheCurrentPlan) {
  Rig r;
  ASSERT_TRUE(r.submit(one_segment_plan(1, rest_to_rest(1, 10'000, home(), target(), 2.0))));
  r.run_until(1'000'000);
  ASSERT_EQ(r.c.status().mode, Mode::kTracking);
  // A plan from home again at t = 1.1 s: the arm is half-way, so the position jumps.
  EXPECT_FALSE(r.submit(one_segment_plan(2, rest_to_rest(2, 1'100'000, home(), target(), 2.0))));
  EXPECT_TRUE(has(r.c.status().last_rejection, "discontinuous splice")) << r.c.status().last_rejection;
  EXPECT_EQ(r.c.status().rejected_plan_id, 2);
  EXPECT_EQ(r.c.status().rejection_reason, RejectReason::kSplice);
  r.run_until(1'500'000);
  EXPECT_EQ(r.c.status().active_segment_id, 1);
}

TEST(PlanSplice, NewPlanReplacesTheRestFromItsStart) {
  Rig r;
  ASSERT_TRUE(r.submit(one_segment_plan(1, rest_to_rest(1, 10'000, home(), target(), 1.0))));
  r.run_until(1'100'000);  // plan 1 has ended: the arm stops there and holds
  r.run_until(1'500'000);
  ASSERT_EQ(r.c.status().mode, Mode::kHold);
  EXPECT_LT((r.cmd.q_rad - target()).norm(), 1e-9);
  // plan 2 goes back; plan 3 then replaces it from t = 2.5 s on with a segment from where plan 2 is then.
  const auto seg2 = rest_to_rest(2, 2'000'000, target(), home(), 1.0);
  ASSERT_TRUE(r.submit(one_segment_plan(2, seg2)));
  PreparedSegment p2;
  p2.start_utime = seg2.start_utime;
  BSpline::ControlPoints P(seg2.control_points.size(), kNumJoints);
  for (std::size_t i = 0; i < seg2.control_points.size(); ++i)
    for (int j = 0; j < kNumJoints; ++j) P(i, j) = seg2.control_points[i][j];
  p2.spline = BSpline(5, seg2.knots, P);
  const auto mid = p2.sample(2'500'000);
  // A plan 3 starting at 2.5 s, continuous in q but not at rest there: rejected (velocity jump) ...
  EXPECT_FALSE(r.submit(one_segment_plan(3, rest_to_rest(3, 2'500'000, mid.q, target(), 1.0))));
  EXPECT_TRUE(has(r.c.status().last_rejection, "velocity jumps")) << r.c.status().last_rejection;
  // ... while one that takes over where plan 2 ends is accepted and replaces it from there.
  ASSERT_TRUE(r.submit(one_segment_plan(4, rest_to_rest(4, 3'000'000, home(), target(), 1.0))));
  r.run_until(2'500'000);
  EXPECT_EQ(r.c.status().active_segment_id, 2);
  r.run_until(3'400'000);
  EXPECT_EQ(r.c.status().active_segment_id, 4);
  EXPECT_EQ(r.c.status().plans_accepted, 3);
}

TEST(PlanSplice, RunningOutComesSmoothlyToRestAndHolds) {
  Rig r;
  // A segment that starts at rest and ends at speed: the last control points keep moving.
  SegmentInput s;
  s.segment_id = 1;
  s.start_utime = 10'000;
  s.degree = 5;
  const int n = 12;
  s.knots = BSpline::uniform_knots(5, n, 1.0);
  for (int i = 0; i < n; ++i) {
    std::array<double, kNumJoints> p;
    const double a = std::max(0, i - 2) * 0.016;
    for (int j = 0; j < kNumJoints; ++j) p[j] = home()(j) + (j % 2 ? -a : a);
    s.control_points.push_back(p);
  }
  ASSERT_TRUE(r.submit(one_segment_plan(1, s))) << r.c.status().last_rejection;
  r.run_until(1'009'000);
  ASSERT_EQ(r.c.status().mode, Mode::kTracking);
  const JointVector v_end = r.c.desired().qd;
  ASSERT_GT(v_end.cwiseAbs().minCoeff(), 0.5);
  // Past the end: the arm decelerates smoothly (no step in velocity), within the stop's acceleration budget.
  JointVector prev_q = r.cmd.q_rad, prev_qd = r.c.desired().qd;
  double max_dv = 0, max_acc = 0;
  const JointVector amax = robot7().profile.acceleration_rad_s2;
  for (int i = 0; i < 3000; ++i) {
    r.run_until(r.now + 1000);
    max_dv = std::max(max_dv, (r.c.desired().qd - prev_qd).cwiseAbs().maxCoeff());
    max_acc = std::max(max_acc, r.c.desired().qdd.cwiseQuotient(amax).cwiseAbs().maxCoeff());
    prev_qd = r.c.desired().qd;
    prev_q = r.cmd.q_rad;
  }
  EXPECT_EQ(r.c.status().mode, Mode::kHold);
  EXPECT_LT(max_dv, 0.02);  // [rad/s] per 1 ms cycle: no step in velocity
  EXPECT_LT(max_acc, 1.0);  // within the profile's acceleration (the plan itself ended at 0.91 of it)
  EXPECT_LT(r.c.desired().qd.norm(), 1e-12);
  EXPECT_GT((prev_q - home()).cwiseAbs().minCoeff(),
            0.1);  // it stopped beyond the plan's end, not back at home
}

TEST(StopTrajectory, StopsFromSpeedWithinTheAccelerationBudget) {
  StopTrajectory st;
  JointSample from;
  from.q = home();
  from.qd << 1.5, -1.0, 0.5, 1.2, 0.0, 2.0, -3.0;
  from.qdd << 2, 0, 0, -1, 0, 0, 0;
  const auto rob = robot7();
  st.plan(1'000'000, from, rob.profile.acceleration_rad_s2, 0.5, 0.2, rob.lower(), rob.upper());
  const auto s0 = st.sample(1'000'000);
  EXPECT_LT((s0.q - from.q).norm() + (s0.qd - from.qd).norm() + (s0.qdd - from.qdd).norm(), 1e-9);
  double worst = 0;
  for (std::int64_t t = 1'000'000; t <= st.end_utime(); t += 1000)
    worst = std::max(worst,
                     st.sample(t).qdd.cwiseQuotient(rob.profile.acceleration_rad_s2).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 0.51);
  const auto end = st.sample(st.end_utime());
  EXPECT_LT(end.qd.norm() + end.qdd.norm(), 1e-9);
  EXPECT_LT((end.q - st.final()).norm(), 1e-9);
}

TEST(PlanSplice, StalePlanStopsAndHolds) {
  auto cfg = config();
  cfg.plan_stale_s = 0.5;
  Controller c(cfg, robot7());
  Command cmd;
  c.update(state(1000, home()), cmd);
  auto p = prepare_plan(one_segment_plan(1, rest_to_rest(1, 10'000, home(), target(), 3.0)), cfg, robot7());
  ASSERT_TRUE(c.submit(p.release()));
  std::int64_t now = 1000;
  while (now < 3'000'000) {
    now += 1000;
    c.update(state(now, cmd.q_rad, c.desired().qd), cmd);
  }
  EXPECT_EQ(c.status().mode, Mode::kHold);
  EXPECT_GE(c.status().faults, 1);
  EXPECT_TRUE(has(c.status().last_fault, "stale plan"));
  // Held still, well short of the target.
  EXPECT_GT((cmd.q_rad - target()).norm(), 0.1);
  c.deactivate(Mode::kHold);
  PreparedPlan* r = nullptr;
  while (c.take_retired(r)) delete r;
}

TEST(PlanSplice, NoPlanHoldsTheLatchedPose) {
  Rig r;
  r.run_until(2'000'000);
  EXPECT_EQ(r.c.status().mode, Mode::kHold);
  EXPECT_LT((r.cmd.q_rad - home()).norm(), 1e-15);
}

TEST(Gripper, EventsAreSentAtTheirTimeAndSwitchTheHeldMass) {
  Rig r;
  PlanInput p = one_segment_plan(1, rest_to_rest(1, 10'000, home(), home(), 2.0));
  p.held_mass_kg = 0.024;
  p.events.push_back(GripperEvent{505'500, 40, 30, 0, true, false});
  p.events.push_back(GripperEvent{1'500'000, 100, 30, 0, false, false});
  ASSERT_TRUE(r.submit(p));
  GripperCommand g[4];
  r.run_until(505'000);
  EXPECT_EQ(r.c.take_gripper_commands(g, 4), 0);
  r.run_until(506'000);
  ASSERT_EQ(r.c.take_gripper_commands(g, 4), 1);
  EXPECT_EQ(g[0].utime, 506'000);
  EXPECT_DOUBLE_EQ(g[0].width_mm, 40);
  EXPECT_TRUE(r.c.status().holding_ball);
  r.run_until(1'499'000);
  EXPECT_TRUE(r.c.status().holding_ball);
  r.run_until(1'500'000);
  ASSERT_EQ(r.c.take_gripper_commands(g, 4), 1);
  EXPECT_DOUBLE_EQ(g[0].width_mm, 100);
  EXPECT_FALSE(r.c.status().holding_ball);
}

TEST(Gripper, TargetsGoOutAsTheCellsDriverTakesThemAndLeadTheirTime) {
  // drake-schunk-driver takes base separation: the finger gap of the plan plus the cell's
  // gripper.base_offset_mm; it picks a command up at its next loop pass, so the cell sends each one half of
  // gripper.driver_loop_ms early
  auto cfg = config();
  cfg.gripper.base_offset_mm = 7;
  cfg.gripper.driver_loop_ms = 10;
  Controller c(cfg, robot7());
  Command cmd;
  c.update(state(1000, home()), cmd);
  PlanInput p = one_segment_plan(1, rest_to_rest(1, 10'000, home(), home(), 2.0));
  p.events.push_back(GripperEvent{20'000, 34, 10, 0, true, false});
  PreparedPlan* raw = prepare_plan(p, c.config(), c.robot()).release();
  ASSERT_TRUE(c.submit(raw));
  GripperCommand g[4];
  for (std::int64_t t = 2000; t < 15'000; t += 1000) c.update(state(t, cmd.q_rad), cmd);
  EXPECT_EQ(c.take_gripper_commands(g, 4), 0);
  c.update(state(15'000, cmd.q_rad), cmd);
  ASSERT_EQ(c.take_gripper_commands(g, 4), 1);
  EXPECT_EQ(g[0].utime, 15'000);
  EXPECT_DOUBLE_EQ(g[0].width_mm, 41);
  EXPECT_DOUBLE_EQ(g[0].force_n, 10);
  c.deactivate(Mode::kHold);
  PreparedPlan* r = nullptr;
  while (c.take_retired(r)) delete r;
}

TEST(Gripper, HeldBallMassEntersTheOverlayWhileHolding) {
  auto cfg = config();
  cfg.robot_compensates_gravity = false;  // gravity in the overlay: the ball's weight shows at rest
  Controller c(cfg, robot7());
  ControlLaw law(robot7(), cfg);
  Command cmd;
  c.update(state(1000, home()), cmd);
  PlanInput p = one_segment_plan(1, rest_to_rest(1, 10'000, home(), home(), 2.0));
  p.held_mass_kg = cfg.held_mass_kg;
  p.events.push_back(GripperEvent{500'000, 40, 30, 0, true, false});
  p.events.push_back(GripperEvent{1'000'000, 100, 30, 0, false, false});
  auto prepared = prepare_plan(p, cfg, robot7());
  ASSERT_TRUE(c.submit(prepared.release()));
  const JointVector z = JointVector::Zero();
  const JointVector ball = law.feedforward(home(), z, z, true) - law.feedforward(home(), z, z, false);
  ASSERT_GT(ball.norm(), 0.05);
  c.update(state(499'000, home()), cmd);
  const JointVector before = cmd.tau_nm;
  c.update(state(500'000, home()), cmd);
  EXPECT_LT((cmd.tau_nm - before - ball).norm(), 1e-9);
  c.update(state(1'000'000, home()), cmd);
  EXPECT_LT((cmd.tau_nm - before).norm(), 1e-9);
  c.deactivate(Mode::kHold);
  PreparedPlan* r = nullptr;
  while (c.take_retired(r)) delete r;
}

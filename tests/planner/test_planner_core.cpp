// Planner core: the nominal cycle within all limits at 1 kHz, catch windows tracked, a perturbed release
// recovered with a plan continuous at the splice, bad input refused.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "daemon/planner/planner.hpp"
#include "daemon/planner/planner_config.hpp"

using namespace juggler;
using namespace juggler::planner;

namespace {
struct Fixture {
  PlannerConfig cfg;
  RobotDescription robot;
  Fixture(const std::string& profile, ContactModel m) {
    load_planner_config(default_planner_config(), &cfg, nullptr, profile);
    set_contact_model(&cfg, m);
    cfg.traj.nlopt_max_time_s = 1.0;  // deterministic (evaluation-limited), whatever the machine's load
    robot = load_robot("iiwa7", profile);
  }
};

ReplanResult perturbed_replan(Planner& pl, double sigma_v, double sigma_p, unsigned seed, BallFlight* truth) {
  const Nominal& n = pl.nominal();
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0, 1);
  BallFlight ball{n.p_throw, n.ballistic.v_throw, 0.0};
  for (int i = 0; i < 3; ++i) {
    ball.p0(i) += sigma_p * nd(rng);
    ball.v0(i) += sigma_v * n.ballistic.v_throw.norm() * nd(rng);
  }
  *truth = ball;
  const double tm = n.w_release_s + 0.01, ts = tm + 0.01;
  ReplanRequest rq;
  rq.t_splice_s = ts;
  rq.state = n.tail.sample(ts, 2);
  rq.ball = BallFlight{ball.position(tm), ball.velocity(tm), tm};
  rq.t_catch_nominal_s = n.empty_s;
  rq.t_release_s = n.empty_s + n.spec.dwell_s;
  return pl.replan(rq);
}
}  // namespace

TEST(PlannerCore, SeedNominalCycleWithinAllLimitsAt1kHz) {
  Fixture f("seed", ContactModel::Instant);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.75, 0.45}), "");
  const auto& n = pl.nominal();
  EXPECT_TRUE(n.cycle_check.ok()) << n.cycle_check.first_violation;
  EXPECT_GT(n.cycle_check.samples, 900);
  // the throw: grasp point and its velocity equal the ballistic throw at the release instant
  const auto s = n.cycle.sample(0.45, 1);
  EXPECT_LT((pl.arm().position(s.q) - n.p_throw).norm(), 1e-6);
  EXPECT_LT((pl.arm().jacobian_v(s.q) * s.qd - n.ballistic.v_throw).norm(), 1e-6);
  // the tail ends at rest
  const auto& last = n.tail.pieces.back();
  EXPECT_LT(last.spline.evaluate(last.spline.t_end(), 1).qd.norm(), 1e-6);
  EXPECT_TRUE(pl.checker().check(n.tail).ok());
}

TEST(PlannerCore, WindowsModelKeepsTheBallBetweenThePadsWhileTheFingersMove) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.15, 0.5}), "") << pl.nominal().why;
  const auto& n = pl.nominal();
  EXPECT_GT(n.w_catch_s, 0.05);  // 10 mm of finger travel at <= 420 mm/s, 5000 mm/s^2
  EXPECT_NEAR(n.lead_catch_s, 0.5 * n.w_catch_s, 1e-12);
  // the hand moves with the ball over a window centred on the throw instant (release_free_ms) and the pads
  // let it go at the window's end: the fingers start opening one release window (finger time to the gap)
  // before
  EXPECT_GT(n.w_release_s, 0.01);
  EXPECT_NEAR(n.lead_release_s, f.cfg.gripper.release_window_s() - 0.5 * n.w_release_s, 1e-6);
  EXPECT_GT(n.lead_release_s, 0.0);
  ASSERT_EQ(n.cycle.windows.size(), 2u);
  EXPECT_TRUE(n.cycle_check.ok()) << n.cycle_check.first_violation;
  EXPECT_LE(n.cycle_check.max_window_ratio, 1.0);
  EXPECT_LT(n.cycle_check.max_discontinuity, 1e-6);
  // over the closing window the ball stays inside the box around the grasp point (grasp frame)
  const auto& w = n.cycle.windows[0];
  ASSERT_TRUE(w.is_catch);
  for (double t = w.t0_s; t <= w.t1_s; t += 1e-3) {
    const auto s = n.cycle.sample(t, 0);
    const auto R = pl.arm().rotation(s.q);
    const Eigen::Vector3d e = R.transpose() * (w.ball.position(t) - pl.arm().position(s.q));
    for (int i = 0; i < 3; ++i)
      EXPECT_LE(std::abs(e(i)), f.cfg.catch_box_m(i) + 1e-9) << "t " << t << " axis " << i;
  }
  // at the catch instant the hand moves with the ball and accelerates downward (not exactly at g: the box)
  const auto c = n.cycle.sample(0, 2);
  EXPECT_LT((pl.arm().position(c.q) - n.p_catch).norm(), 1e-6);
  EXPECT_LT((pl.arm().jacobian_v(c.q) * c.qd - n.ballistic.v_catch).norm(), 1e-6);
  const Eigen::Vector3d a = pl.arm().jacobian_v(c.q) * c.qdd + pl.arm().velocity_product(c.q, c.qd);
  EXPECT_LT(a.z(), 0.0);
  // over the release window the ball (moving with the hand, ballistically) stays in the same box, and at the
  // throw instant the hand falls with it (its acceleration within the box's share of g)
  const auto& wr = n.cycle.windows[1];
  ASSERT_FALSE(wr.is_catch);
  EXPECT_NEAR(wr.t1_s - wr.t0_s, n.w_release_s, 1e-9);
  for (double t = wr.t0_s; t <= wr.t1_s; t += 1e-3) {
    const auto s = n.cycle.sample(t, 0);
    const Eigen::Vector3d e =
        pl.arm().rotation(s.q).transpose() * (wr.ball.position(t) - pl.arm().position(s.q));
    for (int i = 0; i < 3; ++i)
      EXPECT_LE(std::abs(e(i)), f.cfg.catch_box_m(i) + 1e-9) << "t " << t << " axis " << i;
  }
  const auto r = n.cycle.sample(0.5, 2);
  const Eigen::Vector3d ar = pl.arm().jacobian_v(r.q) * r.qdd + pl.arm().velocity_product(r.q, r.qd);
  EXPECT_LT((ar - Eigen::Vector3d(0, 0, -kGravity)).norm(),
            8.0 / (n.w_release_s * n.w_release_s) * f.cfg.catch_box_m.norm());
  // a ball that comes in sideways (3 cm off) is refused, not caught with the fingers in its way
  Plan bad = n.cycle;
  bad.windows[0].ball.p0.x() += 0.03;
  EXPECT_GT(pl.checker().window_ratio(bad, bad.windows[0], 1e-3, 1e-3), 1.0);
  EXPECT_FALSE(pl.checker().check(bad).ok());
}

TEST(PlannerCore, WindowsModelGripperEventsAtTheFingerTimes) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.15, 0.5}), "") << pl.nominal().why;
  const auto& n = pl.nominal();
  BallFlight truth;
  const auto r = perturbed_replan(pl, 0.002, 0.001, 3, &truth);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_TRUE(pl.checker().check(r.plan).ok()) << pl.checker().check(r.plan).first_violation;
  ASSERT_GE(r.plan.events.size(), 5u);
  // the fingers, opened wide by the release before the splice, are back at the catch opening in time
  EXPECT_FALSE(r.plan.events[0].close);
  EXPECT_DOUBLE_EQ(r.plan.events[0].width_mm, f.cfg.gripper.open_width_mm);
  EXPECT_GE(r.plan.events[0].t_s, r.plan.t_begin() - 1e-9);
  EXPECT_LT(r.plan.events[0].t_s + f.cfg.gripper.preshape_s(), r.plan.events[1].t_s + 1e-6);
  EXPECT_TRUE(r.plan.events[1].close);
  EXPECT_NEAR(r.plan.events[1].t_s, r.t_catch_s - 0.5 * n.w_catch_s,
              1e-6);  // fingers reach the ball at t + w/2
  EXPECT_FALSE(r.plan.events[2].close);
  EXPECT_DOUBLE_EQ(r.plan.events[2].width_mm, f.cfg.gripper.release_width_mm);
  EXPECT_FALSE(r.plan.events[3].close);  // back to the catch opening before the next catch
  EXPECT_DOUBLE_EQ(r.plan.events[3].width_mm, f.cfg.gripper.open_width_mm);
  EXPECT_TRUE(r.plan.events[4].close);
  EXPECT_LT(r.plan.events[3].t_s + f.cfg.gripper.preshape_s(), r.plan.events[4].t_s + 1e-6);
}

TEST(PlannerCore, PerturbedReleaseRecovered) {
  Fixture f("seed", ContactModel::Instant);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.75, 0.45}), "");
  // velocity sigma 2 % moves the catch point by up to ~0.1 m here; some of those leave the arm's range
  int solved = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    BallFlight truth;
    const auto r = perturbed_replan(pl, 0.02, 0.005, seed, &truth);
    if (!r.ok) {
      EXPECT_FALSE(r.why.empty());
      continue;
    }
    ++solved;
    // continuous with the plan in force at the splice
    const double ts = r.plan.t_begin();
    const auto a = pl.nominal().tail.sample(ts, 2), b = r.plan.sample(ts, 2);
    EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((a.qd - b.qd).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((a.qdd - b.qdd).cwiseAbs().maxCoeff(), 1e-6);
    // the hand is where the (true) ball is at the catch, moving with it
    const auto c = r.plan.sample(r.t_catch_s, 1);
    EXPECT_LT((pl.arm().position(c.q) - truth.position(r.t_catch_s)).norm(), 1e-4);
    EXPECT_LT((pl.arm().jacobian_v(c.q) * c.qd - truth.velocity(r.t_catch_s)).norm(), 1e-3);
    const auto rep = pl.checker().check(r.plan);
    EXPECT_TRUE(rep.ok()) << rep.first_violation;
    ASSERT_GE(r.plan.events.size(), 4u);
    EXPECT_FALSE(r.plan.events[0].close);  // back to the catch opening first
    EXPECT_TRUE(r.plan.events[1].close);
    EXPECT_NEAR(r.plan.events[1].t_s, r.t_catch_s, 1e-12);
    EXPECT_FALSE(r.plan.events[2].close);
  }
  EXPECT_GE(solved, 16);
  // a small perturbation is always recovered
  BallFlight truth;
  EXPECT_TRUE(perturbed_replan(pl, 0.002, 0.002, 99, &truth).ok);
}

TEST(PlannerCore, CatchTimeChosenInTheWindow) {
  Fixture f("seed", ContactModel::Instant);
  f.cfg.catch_candidates = 5;
  f.cfg.catch_window_s = 0.03;
  f.cfg.accept_ratio = 0.0;  // never accept early: every catch time is tried, the largest margin wins
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.75, 0.45}), "");
  BallFlight truth;
  const auto r = perturbed_replan(pl, 0.02, 0.005, 7, &truth);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.candidates, 5);
  EXPECT_LE(std::abs(r.t_catch_s - pl.nominal().empty_s), 0.03 + 1e-9);
}

TEST(PlannerCore, RefusesBadInputAndImpossibleProblems) {
  Fixture f("seed", ContactModel::Instant);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.75, 0.45}), "");
  ReplanRequest rq;
  rq.t_splice_s = 0.1;
  rq.state = pl.nominal().tail.sample(0.1, 2);
  rq.ball = BallFlight{{NAN, 0, 1}, {0, 0, 1}, 0.05};
  rq.t_catch_nominal_s = pl.nominal().empty_s;
  rq.t_release_s = rq.t_catch_nominal_s + 0.45;
  auto r = pl.replan(rq);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.why.find("non-finite"), std::string::npos);
  // a ball 1.5 m off to the side cannot be caught: no plan, a reason
  rq.ball = BallFlight{{2.5, 0, 1.5}, {0, 0, 2}, 0.05};
  r = pl.replan(rq);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.why.empty());
  // stopping from a moving state always works and ends at rest
  const auto st = pl.stop(0.1, rq.state, false);
  ASSERT_TRUE(st.ok) << st.why;
  EXPECT_TRUE(pl.checker().check(st.plan).ok());
}

TEST(PlannerCore, ManufacturerLimitsGiveAReasonNotABadPlan) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  // 2 m is far beyond the real iiwa 7's joint speeds
  const auto err = pl.set_pattern({1, 2.0, 0.45});
  EXPECT_FALSE(err.empty());
  EXPECT_NE(pl.nominal().binding, LimitKind::None);
}

// A steady horizontal catch offset (a release bias) is learnt into the aim: the hand then releases slower by
// gain x offset / flight, the corrected cycle still within every limit; an offset too large to be a bias, or
// non-finite, leaves the nominal as it was.
TEST(PlannerCore, AimCorrectionLearnsAReleaseBias) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern(f.cfg.pattern), "");
  const Eigen::Vector3d v_throw = pl.nominal().ballistic.v_throw;
  const Eigen::Vector3d off(0.008, 0.007, 0.004);  // the steady offset seen in closed loop [m]
  ASSERT_EQ(pl.learn_release(off), "");
  const Nominal& n = pl.nominal();
  ASSERT_TRUE(n.ok) << n.why;
  const Eigen::Vector3d expect(f.cfg.aim_gain * off.x() / n.flight_s, f.cfg.aim_gain * off.y() / n.flight_s,
                               0);
  EXPECT_LT((n.aim - expect).norm(), 1e-12);
  EXPECT_LT((n.ballistic.v_throw - v_throw).norm(), 1e-12);  // the ball's flight is the nominal one
  const auto rb = n.cycle.sample(n.spec.dwell_s, 1);         // the throw instant
  const Eigen::Vector3d hand = pl.arm().jacobian_v(rb.q) * rb.qd;
  EXPECT_LT((hand - (v_throw - n.aim)).norm(), 1e-6);
  EXPECT_TRUE(n.cycle_check.ok()) << n.cycle_check.first_violation;
  const Eigen::Vector3d kept = n.aim;
  EXPECT_NE(pl.learn_release(Eigen::Vector3d(1.0, 0, 0)), "");  // 1 m off: no bias
  EXPECT_NE(pl.learn_release(Eigen::Vector3d(NAN, 0, 0)), "");
  EXPECT_TRUE(pl.nominal().ok);
  EXPECT_LT((pl.nominal().aim - kept).norm(), 1e-12);
}

// A ball still in the hand (a failed release) is thrown from rest: continuous at the start, the nominal
// release state at the throw instant, the fingers closing first and opening one release window before it,
// every limit held at 1 kHz.
TEST(PlannerCore, ThrowFromTheHandReachesTheNominalRelease) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern(f.cfg.pattern), "");
  JointSample rest;
  rest.q = f.cfg.q_catch;
  const double t0 = 2.0;
  const auto r = pl.throw_from(t0, rest, 0, 0);
  ASSERT_TRUE(r.ok) << r.why;
  const double tr = r.t_catch_s;
  EXPECT_GT(tr, t0);
  EXPECT_LT((r.plan.sample(t0, 2).q - rest.q).norm(), 1e-9);
  EXPECT_LT(r.plan.sample(t0, 2).qd.norm(), 1e-9);
  const auto at = r.plan.sample(tr - 0.5 * pl.nominal().w_release_s, 1);  // the release window's start
  EXPECT_LT((at.q - pl.nominal().release_boundary.q).norm(), 1e-6);
  EXPECT_LT((at.qd - pl.nominal().release_boundary.qd).norm(), 1e-6);
  ASSERT_GE(r.plan.events.size(), 3u);
  EXPECT_TRUE(r.plan.events[0].close);
  EXPECT_NEAR(r.plan.events[0].t_s, t0, 1e-6);
  EXPECT_FALSE(r.plan.events[1].close);
  EXPECT_NEAR(r.plan.events[1].t_s, tr - pl.nominal().lead_release_s, 1e-6);
  const auto rep = pl.checker().check(r.plan);
  EXPECT_TRUE(rep.ok()) << rep.first_violation;
  EXPECT_TRUE(r.plan.holding_at(0.5 * (t0 + tr)));
}

TEST(PlannerCore, MoveToRestIsWithinLimits) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  const auto r = pl.move_to(0.0, JointVector::Zero(), f.cfg.q_catch, false);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_TRUE(pl.checker().check(r.plan).ok());
  const auto end = r.plan.sample(r.plan.t_end(), 1);
  EXPECT_LT((end.q - f.cfg.q_catch).norm(), 1e-6);
}

namespace {
//! The shipped planner.yaml with the text `from` replaced by `to`, written to a temp file; returns its path.
std::string edited_planner_config(const std::string& name, const std::string& from, const std::string& to) {
  std::ifstream in(default_planner_config());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::string& path) {
  PlannerConfig c;
  ProcessConfig p;
  try {
    load_planner_config(path, nullptr, &p);
    load_planner_config(path, &c, nullptr);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PlannerConfigFile, BadValuesNameTheKey) {
  const std::string err =
      load_error(edited_planner_config("bad_planner.yaml", "open_width_mm: 50", "open_width_mm: 35"));
  EXPECT_NE(err.find("gripper.open_width_mm"), std::string::npos) << err;
  EXPECT_NE(err.find("ball diameter"), std::string::npos) << err;
}

TEST(PlannerConfigFile, EmptyOrTruncatedFilesFailNamingTheMissingKey) {
  EXPECT_EQ(load_error(default_planner_config()), "");
  const std::string empty = ::testing::TempDir() + "/empty_planner.yaml";
  std::ofstream(empty) << "# nothing\n";
  EXPECT_NE(load_error(empty).find("the file is empty"), std::string::npos) << load_error(empty);
  // a file cut after the gripper's force: every key below it would otherwise take a built-in default
  const std::string cut = edited_planner_config("cut_planner.yaml", "force_n: 10", "force_n: 10\n#");
  std::ifstream in(cut);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(cut) << text.substr(0, text.find("force_n: 10") + 12);
  const std::string err = load_error(cut);
  EXPECT_NE(err.find("missing required key"), std::string::npos) << err;
  EXPECT_NE(err.find("optimiser"), std::string::npos) << err;  // the first section the cut lost
  // a key missing within a section fails too
  const std::string no_key = edited_planner_config("no_key_planner.yaml", "  grip_width_mm: 34", "  #");
  EXPECT_NE(load_error(no_key).find("gripper.grip_width_mm: missing required key"), std::string::npos)
      << load_error(no_key);
}

TEST(LimitCheckerFloor, LinksAndGripperKeptAboveTheFloor) {
  Fixture f("manufacturer", ContactModel::Windows);
  RobotDescription on_floor = f.robot;  // the base on the floor itself
  on_floor.mount_height_m = 0;
  LimitChecker ck(on_floor, f.cfg.ball_mass_kg, f.cfg.ball_radius_m);
  // upright: the lowest point is the base link's capsule around the first joint (0.1575 m up, radius 0.065)
  EXPECT_NEAR(ck.floor_clearance(JointVector::Zero()), 0.1575 - f.robot.joints[0].radius_m, 1e-9);
  // on its pedestal the floor lies mount_height_m lower
  LimitChecker mounted(f.robot, f.cfg.ball_mass_kg, f.cfg.ball_radius_m);
  ASSERT_GT(f.robot.mount_height_m, 0.0);
  EXPECT_NEAR(mounted.floor_clearance(JointVector::Zero()),
              0.1575 - f.robot.joints[0].radius_m + f.robot.mount_height_m, 1e-9);
  // folded down toward the floor: below it, and a plan through that pose is refused
  JointVector down = JointVector::Zero();
  down(1) = 110 * M_PI / 180;
  down(3) = -100 * M_PI / 180;
  EXPECT_LT(ck.floor_clearance(down), 0.0);
  Planner pl(on_floor, f.cfg);
  const auto r = pl.move_to(0.0, JointVector::Zero(), down, false);
  ASSERT_TRUE(r.ok) << r.why;  // within every joint limit ...
  CheckOptions co;
  co.floor_clearance_m = 0.02;
  const auto rep = ck.check(r.plan, co);
  EXPECT_FALSE(rep.ok());  // ... but not above the floor
  EXPECT_LT(rep.min_floor_clearance_m, 0.0);
  EXPECT_NE(rep.first_violation.find("floor"), std::string::npos) << rep.first_violation;
  EXPECT_TRUE(ck.check(r.plan).ok());  // not checked unless asked for
  // enforced by the planner: on the floor the 0.15 m pattern's dwell dips into it and is refused with the
  // reason; on the pedestal it clears the floor by more than the margin
  f.cfg.floor_clearance_m = 0.05;
  Planner strict(on_floor, f.cfg);
  const auto why = strict.set_pattern({1, 0.15, 0.5});
  EXPECT_NE(why.find("floor"), std::string::npos) << why;
  Planner on_pedestal(f.robot, f.cfg);
  ASSERT_EQ(on_pedestal.set_pattern({1, 0.15, 0.5}), "") << on_pedestal.nominal().why;
  EXPECT_GE(on_pedestal.nominal().cycle_check.min_floor_clearance_m, 0.05);
}

// Patterns of several balls use their own posture (configurations.windows.several_balls): one ball keeps the
// one-ball posture, and under the seed profile the two-ball pattern of the posture scan exists, within all
// limits at 1 kHz, with the flights apart.
TEST(PlannerCore, SeveralBallsUseTheirOwnPosture) {
  Fixture f("seed", ContactModel::Windows);
  ASSERT_FALSE(f.cfg.q_throw_several.isZero()) << "planner.yaml has no several_balls posture";
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.2, 0.5}), "");
  EXPECT_LT((pl.config().q_throw - f.cfg.q_throw).norm(), 1e-12);
  EXPECT_EQ(pl.nominal().release_width_mm, f.cfg.gripper.release_width_mm);  // one ball: time to open wide
  const std::string why = pl.set_pattern({2, 0.5, 0.25});
  ASSERT_EQ(why, "");
  EXPECT_LT((pl.config().q_throw - f.cfg.q_throw_several).norm(), 1e-12);
  EXPECT_LT((pl.config().q_catch - f.cfg.q_catch_several).norm(), 1e-12);
  const Nominal& n = pl.nominal();
  EXPECT_GE(n.min_separation_m, 2 * f.cfg.ball_radius_m + f.cfg.separation_margin_m);
  EXPECT_TRUE(n.cycle_check.ok()) << n.cycle_check.first_violation;
  EXPECT_GE(n.cycle_check.margin_torque, 0.0);
  // 0.2 s empty: no time to open wide; the widest opening from which the fingers are back at the catch
  // opening before they close on the next ball
  const auto& g = f.cfg.gripper;
  EXPECT_GT(n.release_width_mm, g.open_width_mm);
  EXPECT_LT(n.release_width_mm, g.release_width_mm);
  EXPECT_LE(f.cfg.clear_s + g.preshape_s(n.release_width_mm), n.empty_s - n.lead_catch_s);
  EXPECT_GT(f.cfg.clear_s + g.preshape_s(n.release_width_mm + 1), n.empty_s - n.lead_catch_s);
  // and back to one ball: the one-ball posture again
  ASSERT_EQ(pl.set_pattern({1, 0.2, 0.5}), "");
  EXPECT_LT((pl.config().q_catch - f.cfg.q_catch).norm(), 1e-12);
}

namespace {
// A re-plan of the two-ball pattern (seed profile) after the nominal throw at t = 0, for the next ball
// reaching the catch height `offset` (world x, y) from the aim point.
ReplanRequest two_ball_replan(const Nominal& n, const Eigen::Vector2d& offset) {
  const Eigen::Vector3d dv(offset.x() / n.flight_s, offset.y() / n.flight_s, 0);
  const BallFlight ball{n.p_throw, n.ballistic.v_throw + dv, n.empty_s - n.flight_s};
  ReplanRequest rq;
  rq.t_splice_s = 0.5 * n.w_release_s + 0.02;
  rq.state = n.tail.sample(rq.t_splice_s, 2);
  const double tm = rq.t_splice_s - 0.01;
  rq.ball = BallFlight{ball.position(tm), ball.velocity(tm), tm};
  rq.ball_id = 1;
  rq.t_catch_nominal_s = n.empty_s;
  rq.t_release_s = n.empty_s + n.spec.dwell_s;
  rq.next_ball_id = 0;
  return rq;
}

std::vector<Eigen::Vector2d> ring(double r) {
  std::vector<Eigen::Vector2d> v;
  v.reserve(8);
  for (int k = 0; k < 8; ++k) v.emplace_back(r * std::cos(k * M_PI / 4), r * std::sin(k * M_PI / 4));
  return v;
}
}  // namespace

// A re-plan spliced just after a throw keeps the hand clear of the ball just thrown: a ball leaving sideways
// toward a finger makes the same re-plan fail, and says so.
TEST(PlannerCore, ReplanKeepsClearOfTheBallJustThrown) {
  Fixture f("seed", ContactModel::Windows);
  f.cfg.catch_candidates = 1;  // the nominal catch time only (its reason is the one reported)
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({2, 0.5, 0.25}), "");
  const Nominal& n = pl.nominal();
  ReplanRequest rq = two_ball_replan(n, Eigen::Vector2d::Zero());
  rq.has_released = true;
  rq.released = BallFlight{n.p_throw, n.ballistic.v_throw, 0.0};
  rq.released_id = 0;
  const auto clear = pl.replan(rq);
  ASSERT_TRUE(clear.ok) << clear.why;
  // the same ball leaving 0.4 m/s along the fingers' closing axis: it reaches a finger within the clearance
  // time
  rq.released.v0 += 0.4 * pl.arm().rotation(pl.config().q_throw).col(0);
  const auto hit = pl.replan(rq);
  EXPECT_FALSE(hit.ok);
  EXPECT_NE(hit.why.find("hit the ball just thrown"), std::string::npos) << "[" << hit.why << "]";
  // ... unless the plan in force comes at least as near to that ball (the measured flight is off the planned
  // one): a re-plan only may not be worse than what runs anyway
  const double replanned =
      pl.thrown_clearance_ratio(clear.plan, rq.released, rq.released_id, rq.t_released_s);
  EXPECT_GT(replanned, 1.0);
  rq.released_ratio_in_force = replanned + 0.5;
  const auto no_worse = pl.replan(rq);
  ASSERT_TRUE(no_worse.ok) << no_worse.why;
  EXPECT_LE(pl.thrown_clearance_ratio(no_worse.plan, rq.released, 0, 0.0), rq.released_ratio_in_force);
  EXPECT_GT(pl.thrown_clearance_ratio(n.tail, rq.released, 0, 0.0),
            1.0);  // the nominal tail would hit it too
}

// The two-ball nominal uses nearly all of joint 6's acceleration in its return: a re-plan absorbs a catch far
// off toward -x but only a few mm toward +x. Aiming the throws at the middle of what the re-plans absorb
// (centre_aim) makes every catch on a 12 mm ring around the aim point feasible.
TEST(PlannerCore, AimPointCentredInWhatTheReplansAbsorb) {
  Fixture f("seed", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({2, 0.5, 0.25}), "");
  const double splice = 0.02;
  const double before = pl.replan_coverage(ring(0.012), splice);
  EXPECT_LT(before, 1.0);
  EXPECT_FALSE(pl.replan(two_ball_replan(pl.nominal(), {0.015, 0})).ok);
  EXPECT_TRUE(pl.replan(two_ball_replan(pl.nominal(), {-0.015, 0})).ok);
  ASSERT_EQ(pl.centre_aim(0.015, splice), "");
  const Eigen::Vector2d a = pl.aim_offset();
  EXPECT_LT(a.x(), -0.002);
  EXPECT_GE(a.x(), -0.015);
  const Nominal& n = pl.nominal();
  EXPECT_NEAR((n.aim_point - n.p_catch - Eigen::Vector3d(a.x(), a.y(), 0)).norm(), 0, 1e-12);
  // the nominal throw now lands on the aim point
  const BallFlight thrown{n.p_throw, n.ballistic.v_throw, 0.0};
  EXPECT_NEAR((thrown.position(n.flight_s) - n.aim_point).norm(), 0, 1e-6);
  EXPECT_EQ(pl.replan_coverage(ring(0.012), splice), 1.0);
  EXPECT_TRUE(n.cycle_check.ok()) << n.cycle_check.first_violation;
}

// A pattern whose configured dwell is infeasible gets the feasible dwell whose re-plans absorb the most
// offsets, and the planner is left set to it.
TEST(PlannerCore, ChosenDwellIsFeasibleAndAbsorbsTheMost) {
  Fixture f("seed", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  const PatternSpec spec{2, 0.5, 0.5};
  EXPECT_NE(pl.set_pattern(spec), "");
  const auto ch = choose_dwell(pl, spec, 0.02, 0.2, 0.3, 0.025);
  ASSERT_TRUE(ch.ok) << ch.why;
  EXPECT_GE(ch.feasible, 2);
  EXPECT_TRUE(pl.nominal().ok);
  EXPECT_NEAR(pl.nominal().spec.dwell_s, ch.spec.dwell_s, 1e-6);
  for (double d = 0.2; d <= 0.3 + 1e-9; d += 0.025) {
    Planner other(f.robot, f.cfg);
    if (!other.set_pattern({2, 0.5, d}).empty()) continue;
    std::vector<Eigen::Vector2d> offsets = ring(0.01), outer = ring(0.02);
    offsets.insert(offsets.end(), outer.begin(), outer.end());
    EXPECT_LE(other.replan_coverage(offsets, 0.02), ch.coverage + 1e-12) << "dwell " << d;
  }
  Planner none(f.robot, f.cfg);
  const auto no = choose_dwell(none, {2, 0.5, 0.5}, 0.02, 0.6, 0.7, 0.05);
  EXPECT_FALSE(no.ok);
  EXPECT_FALSE(no.why.empty());
}

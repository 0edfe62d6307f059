// Planner core: the nominal cycle within all limits at 1 kHz, catch windows tracked, a perturbed release
// recovered with a plan continuous at the splice, bad input refused.
#include <gtest/gtest.h>

#include <random>

#include "planner.hpp"
#include "planner_config.hpp"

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

TEST(PlannerCore, WindowsModelTracksTheBallWhileTheFingersMove) {
  Fixture f("seed", ContactModel::Windows);
  // a posture with the wrist above the shoulder (moving down bends the elbow) and a low throw: the hand
  // must fall at g with the ball, which the seed's 50 rad/s^2 allow only for slow balls (docs/planner.md)
  EXPECT_NEAR(f.cfg.q_throw(1), 50 * M_PI / 180, 1e-12);  // the windows posture of configs/planner.yaml
  Planner pl(f.robot, f.cfg);
  ASSERT_EQ(pl.set_pattern({1, 0.1, 0.45}), "") << pl.nominal().why;
  const auto& n = pl.nominal();
  EXPECT_GT(n.w_catch_s, 0.05);  // 20 mm of finger travel at <= 420 mm/s, 5000 mm/s^2
  EXPECT_GT(n.w_release_s, 0.02);
  ASSERT_EQ(n.cycle.windows.size(), 2u);
  EXPECT_TRUE(n.cycle_check.ok()) << n.cycle_check.first_violation;
  EXPECT_LT(n.cycle_check.max_tracking_error_m, 1e-3);
  EXPECT_LT(n.cycle_check.max_discontinuity, 1e-6);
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
    ASSERT_EQ(r.plan.events.size(), 3u);
    EXPECT_TRUE(r.plan.events[0].close);
    EXPECT_NEAR(r.plan.events[0].t_s, r.t_catch_s, 1e-12);
    EXPECT_FALSE(r.plan.events[1].close);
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

TEST(PlannerCore, MoveToRestIsWithinLimits) {
  Fixture f("manufacturer", ContactModel::Windows);
  Planner pl(f.robot, f.cfg);
  const auto r = pl.move_to(0.0, JointVector::Zero(), f.cfg.q_catch, false);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_TRUE(pl.checker().check(r.plan).ok());
  const auto end = r.plan.sample(r.plan.t_end(), 1);
  EXPECT_LT((end.q - f.cfg.q_catch).norm(), 1e-6);
}

TEST(PlannerConfigFile, BadValuesNameTheKey) {
  PlannerConfig c;
  ProcessConfig p;
  const std::string path = ::testing::TempDir() + "/bad_planner.yaml";
  FILE* fp = std::fopen(path.c_str(), "w");
  std::fputs("configurations: {windows: {throw_deg: [0, 90, 0, -20, 0, -90, 0], catch_deg: [6, 90, 0, -20, 0, -90, 0]},\n"
             "  instant: {throw_deg: [0, 90, 0, -20, 0, -90, 0], catch_deg: [6, 90, 0, -20, 0, -90, 0]}}\n"
             "gripper: {speed_mm_s: 900}\n", fp);
  std::fclose(fp);
  try {
    load_planner_config(path, &c, &p);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("speed_mm_s"), std::string::npos) << e.what();
  }
}

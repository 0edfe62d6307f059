// The simulator's fault knobs in-process: seeded packet drops, the release velocity perturbation, the config.
#include <fstream>
#include <sstream>

#include "tests/sim/sim_test_util.hpp"

namespace juggler::sim::test {
namespace {

TEST(Faults, PacketDropsAreSeededStatelessAndHitTheFraction) {
  int n_status = 0, n_command = 0, both = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const int64_t utime = 1000LL * k;
    const bool s = drop_packet(7, DropStream::kStatus, utime, 0.01);
    const bool c = drop_packet(7, DropStream::kCommand, utime, 0.01);
    EXPECT_EQ(s, drop_packet(7, DropStream::kStatus, utime, 0.01));  // same question, same answer
    n_status += s;
    n_command += c;
    both += s && c;
  }
  // 1 % of 200,000 = 2000 (binomial sd 44)
  EXPECT_NEAR(n_status, 2000, 250);
  EXPECT_NEAR(n_command, 2000, 250);
  EXPECT_LT(both, 60);  // the streams are independent (expected 20)
  int other_seed = 0;
  for (int k = 0; k < 2000; ++k)
    other_seed += drop_packet(7, DropStream::kStatus, 1000LL * k, 0.5) !=
                  drop_packet(8, DropStream::kStatus, 1000LL * k, 0.5);
  EXPECT_GT(other_seed, 800);
  for (int k = 0; k < 1000; ++k) {
    EXPECT_FALSE(drop_packet(7, DropStream::kStatus, k, 0.0));
    EXPECT_TRUE(drop_packet(7, DropStream::kStatus, k, 1.0));
  }
}

TEST(Faults, ReleasePerturbationIsRelativeAndIsotropic) {
  std::mt19937_64 rng(3);
  const Eigen::Vector3d v(0, 3, 4);  // 5 m/s
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d dv = release_perturbation(v, 0.02, rng);
    sum += dv;
    sq += dv.cwiseAbs2();
  }
  const Eigen::Vector3d sd = (sq / n).cwiseSqrt();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sd(k), 0.1, 0.005) << "component " << k;  // 2 % of 5 m/s
    EXPECT_NEAR(sum(k) / n, 0.0, 0.005);
  }
  EXPECT_EQ(release_perturbation(Eigen::Vector3d::Zero(), 0.02, rng).norm(), 0.0);
}

// Catches a ball, then throws it upward by opening the gripper while the arm moves up; returns the RELEASE.
SimEvent release_once(double sigma, int64_t* perturbed) {
  SimConfig cfg = default_config();
  cfg.faults.release_velocity_sigma = sigma;
  Engine e(cfg);
  const JointVector q0 = e.arm_status().q_rad;
  EXPECT_GT(activate(e, q0), 0);
  ControlRequest launch;
  launch.type = ControlType::kLaunch;
  launch.ball_id = 0;
  launch.pos = e.grasp_point() + Eigen::Vector3d(0, 0, 0.15);
  EXPECT_EQ(e.control(launch), "");
  run_holding(e, q0, 600);
  EXPECT_EQ(e.submit_wsg_command({e.utime(), 0.0, 40.0}), "");
  run_holding(e, q0, 500);
  EXPECT_EQ(e.balls()[0].phase, BallPhase::kHeld);
  e.take_events();
  EXPECT_EQ(e.submit_wsg_command({e.utime(), 110.0, 40.0}), "");
  for (int k = 0; k < 400; ++k) {
    run_holding(e, q0, 1);
    for (const auto& ev : e.take_events())
      if (ev.type == EventType::kRelease) {
        *perturbed = e.releases_perturbed();
        // the ball's state in the physics carries the perturbation
        EXPECT_LT((e.balls()[0].vel - ev.vel).norm(), 1e-12);
        return ev;
      }
  }
  ADD_FAILURE() << "no RELEASE";
  return SimEvent();
}

TEST(Faults, ReleaseVelocityIsPerturbedOnlyWhenAsked) {
  int64_t n0 = -1, n1 = -1, n2 = -1;
  const SimEvent base = release_once(0.0, &n0);
  const SimEvent again = release_once(0.0, &n2);
  const SimEvent pert = release_once(0.3, &n1);
  EXPECT_EQ(n0, 0);
  EXPECT_EQ(n1, 1);
  EXPECT_EQ((base.vel - again.vel).norm(), 0.0);  // off: bitwise the same run
  EXPECT_EQ(base.utime, pert.utime);
  const double dv = (pert.vel - base.vel).norm(), speed = base.vel.norm();
  ASSERT_GT(speed, 1e-4);
  EXPECT_GT(dv, 1e-3 * speed);
  EXPECT_LT(dv, 5 * 0.3 * speed);
  EXPECT_NE(pert.detail.find("perturbed"), std::string::npos) << pert.detail;
}

TEST(Faults, ConfigSectionIsReadAndCheckedNamingTheKey) {
  std::ifstream in(JUGGLER_SOURCE_DIR "/configs/sim.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const SimConfig def = load_sim_config(ConfigNode::parse(text, "sim.yaml"));
  EXPECT_EQ(def.faults.drop_status_fraction, 0.0);
  EXPECT_EQ(def.faults.drop_command_fraction, 0.0);
  EXPECT_EQ(def.faults.release_velocity_sigma, 0.0);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const SimConfig on = load_sim_config(
      ConfigNode::parse(with("release_velocity_sigma: 0 ", "release_velocity_sigma: 0.02 "), "sim.yaml"));
  EXPECT_EQ(on.faults.release_velocity_sigma, 0.02);
  try {
    load_sim_config(
        ConfigNode::parse(with("drop_status_fraction: 0 ", "drop_status_fraction: 1.5 "), "sim.yaml"));
    ADD_FAILURE() << "accepted a fraction of 1.5";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("drop_status_fraction"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace juggler::sim::test

// The engine in-process: FRI session, gravity compensation, saturation, brakes, faults, bad commands.
#include <cmath>
#include <random>

#include "daemon/common/physics.hpp"
#include "daemon/common/robot_kdl.hpp"
#include "tests/sim/sim_test_util.hpp"

namespace juggler::sim::test {
namespace {

TEST(FriSessionEngine, StartGuardRejectsEarlyCommands) {
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  const std::string why = e.submit_arm_command(hold(e, q0));
  EXPECT_NE(why.find("start guard"), std::string::npos) << why;
  EXPECT_EQ(e.last_ignored(), Engine::Ignored::kStartGuard);
  // 0.2 s of commands inside the 0.25 s guard: never active, brakes on.
  for (int k = 0; k < 200; ++k) {
    EXPECT_FALSE(e.submit_arm_command(hold(e, q0)).empty());
    e.step_period();
    ASSERT_NE(e.fri_state().session, Session::kCommandingActive);
    ASSERT_TRUE(e.fri_state().brakes);
  }
  const int n = activate(e, q0);
  ASSERT_GT(n, 0);
  EXPECT_GE(e.utime(), 250000 + 4 * 1000);  // the guard, then steady_commands (5) periods
  EXPECT_FALSE(e.fri_state().brakes);
  EXPECT_EQ(e.fri_state().mode, CommandMode::kTorque);
  auto ev = e.take_events();
  EXPECT_EQ(count(ev, EventType::kSession), 1);
  EXPECT_EQ(count(ev, EventType::kBrakes), 1);
}

TEST(FriSessionEngine, GravityCompensationEqualsKdlGravity) {
  // The robot-side compensation (subtree centres of mass) against the KDL model, fingers at the nominal
  // opening, at random poses; braked, the joint torque sensors read exactly the gravity load.
  std::mt19937 rng(3);
  for (const char* name : {"iiwa7", "iiwa14"}) {
    SimConfig cfg = default_config();
    cfg.robot_name = name;
    finish_sim_config(cfg);
    RobotKinematics kin(cfg.robot);
    for (int trial = 0; trial < 5; ++trial) {
      for (int i = 0; i < kNumJoints; ++i)
        cfg.initial_q_rad(i) = std::uniform_real_distribution<double>(cfg.robot.joints[i].lower_rad,
                                                                      cfg.robot.joints[i].upper_rad)(rng);
      Engine e(cfg);
      e.step_period();
      const JointVector g = kin.gravity(cfg.initial_q_rad);
      EXPECT_LT((-e.arm_status().tau_measured_nm - g).cwiseAbs().maxCoeff(), 1e-9)
          << name << " trial " << trial;
    }
  }
}

TEST(FriSessionEngine, GravityCompensationHoldsTheArmTorqueOnly) {
  SimConfig cfg = default_config();
  cfg.fri.stiffness_nm_rad.setZero();  // torque-only: only gravity compensation holds the arm
  cfg.fri.damping_nms_rad.setZero();
  Engine e(cfg);
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  run_holding(e, q0, 2000);  // 2 s
  EXPECT_TRUE(e.fri_state().session == Session::kCommandingActive);
  EXPECT_LT((e.arm_status().q_rad - q0).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(e.arm_status().qd_est_rad_s.cwiseAbs().maxCoeff(), 1e-3);
  // Measured torque is the (negated) gravity load: not zero in this bent pose.
  EXPECT_GT(e.arm_status().tau_measured_nm.cwiseAbs().maxCoeff(), 5.0);
}

TEST(FriSessionEngine, WithoutCompensationTheArmWouldFall) {
  // Control: a pure overlay that cancels the compensation lets the arm sag (the test above can fail).
  SimConfig cfg = default_config();
  cfg.fri.stiffness_nm_rad.setZero();
  cfg.fri.damping_nms_rad.setConstant(5.0);
  cfg.fri.speed_fault_factor = 100;
  Engine e(cfg);
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  const JointVector g = -e.arm_status().tau_measured_nm;
  for (int k = 0; k < 300; ++k) {
    ArmCommand c = hold(e, q0);
    c.tau_nm = -g;
    e.submit_arm_command(c);
    e.step_period();
  }
  EXPECT_GT((e.arm_status().q_rad - q0).cwiseAbs().maxCoeff(), 0.02);
}

TEST(FriSessionEngine, CommandTimeoutEngagesBrakes) {
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  run_holding(e, q0, 100);
  e.take_events();
  const int64_t last = e.utime();
  int64_t braked_at = -1;
  for (int k = 0; k < 200 && braked_at < 0; ++k) {
    e.step_period();
    if (e.fri_state().brakes) braked_at = e.utime();
  }
  ASSERT_GT(braked_at, 0);
  EXPECT_NEAR((braked_at - last) * 1e-3, 50.0, 2.0);  // command_timeout_ms
  EXPECT_EQ(e.fri_state().session, Session::kMonitoringReady);
  EXPECT_EQ(e.fri_state().fault, Fault::kCommandTimeout);
  const auto ev = e.take_events();
  EXPECT_EQ(count(ev, EventType::kBrakes), 1);
  const JointVector qb = e.arm_status().q_rad;
  for (int k = 0; k < 500; ++k) e.step_period();
  EXPECT_EQ((e.arm_status().q_rad - qb).cwiseAbs().maxCoeff(), 0.0);  // the brakes hold exactly
  // Commands again: the session comes back.
  EXPECT_GT(activate(e, qb), 0);
}

TEST(FriSessionEngine, TorquesSaturateAtTheProfileLimits) {
  SimConfig cfg = default_config();
  cfg.fri.speed_fault_factor = 1000;  // see saturation, not the speed fault
  Engine e(cfg);
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  ArmCommand c = hold(e, q0);
  c.tau_nm << 1000, -1000, 1000, -1000, 1000, -1000, 1000;
  ASSERT_EQ(e.submit_arm_command(c), "");
  e.step_period();
  const JointVector lim = cfg.robot.profile.torque_nm;
  for (int i = 0; i < kNumJoints; ++i) {
    const double sign = c.tau_nm(i) > 0 ? 1 : -1;
    EXPECT_DOUBLE_EQ(e.arm_status().tau_measured_nm(i), -sign * lim(i))
        << "joint " << i + 1;  // negated (Drake)
    EXPECT_DOUBLE_EQ(e.arm_status().tau_commanded_nm(i), -c.tau_nm(i));
  }
}

TEST(FriSessionEngine, OverspeedFaultsAndStopsTheArm) {
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  e.take_events();
  bool faulted = false;
  for (int k = 0; k < 500 && !faulted; ++k) {
    ArmCommand c = hold(e, q0);
    c.tau_nm(6) = 30;  // spins joint 7 beyond 180 deg/s
    e.submit_arm_command(c);
    e.step_period();
    faulted = e.fri_state().fault == Fault::kJointSpeed;
  }
  ASSERT_TRUE(faulted);
  EXPECT_TRUE(e.fri_state().brakes);
  EXPECT_NE(e.fri_state().fault_detail.find("joint 7"), std::string::npos) << e.fri_state().fault_detail;
  const auto ev = e.take_events();
  EXPECT_EQ(count(ev, EventType::kFault), 1);
  const JointVector qf = e.arm_status().q_rad;
  e.step_period();
  EXPECT_EQ((e.arm_status().q_rad - qf).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NE(e.submit_arm_command(hold(e, qf)).find("fault latched"), std::string::npos);
  ControlRequest reset;
  reset.type = ControlType::kReset;
  EXPECT_EQ(e.control(reset), "");
  EXPECT_EQ(e.fri_state().fault, Fault::kNone);
}

TEST(FriSessionEngine, PositionModeTracks) {
  Engine e(default_config());
  JointVector q0 = e.arm_status().q_rad;
  ArmCommand c = hold(e, q0);
  c.has_torques = false;
  for (int k = 0; k < 400 && e.fri_state().session != Session::kCommandingActive; ++k) {
    c.utime = e.utime();
    e.submit_arm_command(c);
    e.step_period();
  }
  ASSERT_EQ(e.fri_state().mode, CommandMode::kPosition);
  JointVector target = q0;
  target(0) += 0.1;
  target(3) -= 0.1;
  for (int k = 0; k < 1500; ++k) {
    c.utime = e.utime();
    const double s = std::min(1.0, k / 1000.0);
    c.q_rad = q0 + s * (target - q0);
    e.submit_arm_command(c);
    e.step_period();
  }
  EXPECT_LT((e.arm_status().q_rad - target).cwiseAbs().maxCoeff(), 2e-3);
}

TEST(FriSessionEngine, JointRangesAreHardStops) {
  SimConfig cfg = default_config();
  cfg.initial_q_rad(6) = cfg.robot.joints[6].upper_rad - 0.02;
  Engine e(cfg);
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  ArmCommand c;  // torque-only (no positions): push joint 7 into its upper stop
  c.has_torques = true;
  c.tau_nm(6) = 0.3;
  for (int k = 0; k < 1500; ++k) {
    c.utime = e.utime();
    ASSERT_EQ(e.submit_arm_command(c), "");
    e.step_period();
  }
  EXPECT_EQ(e.fri_state().fault, Fault::kNone);
  EXPECT_LT(e.arm_status().q_rad(6), cfg.robot.joints[6].upper_rad + 0.005);
  EXPECT_GT(e.arm_status().q_rad(6), cfg.robot.joints[6].upper_rad - 0.005);
  EXPECT_LT(e.arm_status().tau_external_nm(6), -0.1);  // the stop pushes back (multibody sign)
}

TEST(Wsg, SpeedAndForceLimits) {
  Engine e(default_config());
  ASSERT_EQ(e.submit_wsg_command({0, 0.0, 20.0}), "");
  double max_speed = 0, max_force = 0;
  for (int k = 0; k < 400; ++k) {
    e.step_period();
    max_speed = std::max(max_speed, std::abs(e.wsg_status().speed_mm_s));
    max_force = std::max(max_force, e.wsg_status().force_n);
  }
  EXPECT_LE(max_speed, 420.0 * 1.02);
  EXPECT_GE(max_speed, 400.0);
  EXPECT_LE(max_force, 20.0 + 1e-9);
  EXPECT_NEAR(e.wsg_status().position_mm, 0.0, 0.5);
  ASSERT_EQ(e.submit_wsg_command({0, 80.0, 20.0}), "");
  for (int k = 0; k < 400; ++k) e.step_period();
  EXPECT_NEAR(e.wsg_status().position_mm, 80.0, 0.5);
}

// The gripper profiles in MuJoCo: the fingers open at the catch opening (50 mm) and commanded to the grip
// target (34 mm, 10 N), as the planner's catch does, on a ball tossed so that it is back at the grasp point
// when the planner's finger model says they touch it. The time to contact (the gap at the ball's 40 mm)
// against that model, and the ball held afterwards.
TEST(Wsg, EachGripperProfileClosesOnABallAsThePlannerAssumes) {
  struct Case {
    const char* profile;
    double min_s, max_s;  // the closing time measured here must lie in this range
  };
  for (const Case& c :
       {Case{"wsg50", 0.055, 0.07}, Case{"seed", 0.012, 0.035}, Case{"ideal", 0.001, 0.005}}) {
    SCOPED_TRACE(c.profile);
    SimConfig cfg = default_config();
    cfg.gripper_profile = c.profile;
    finish_sim_config(cfg);
    Engine e(cfg);
    ASSERT_EQ(e.submit_wsg_command({0, 50.0, 10.0}), "");
    for (int k = 0; k < 500; ++k) e.step_period();
    ASSERT_NEAR(e.wsg_status().position_mm, 50.0, 0.5);
    const auto& g = cfg.robot.gripper;
    const double planned = g.motion.travel_time_s(50, 40, 34, 10, g.finger_mass_kg);
    ControlRequest l;
    l.type = ControlType::kLaunch;
    l.ball_id = 0;
    l.pos = e.grasp_point();
    l.vel = {0, 0, 0.5 * kGravity * planned};
    ASSERT_EQ(e.control(l), "");
    ASSERT_EQ(e.submit_wsg_command({e.utime(), 34.0, 10.0}), "");
    const int64_t t0 = e.utime();
    double t_contact = -1;
    for (int k = 0; k < 300 && t_contact < 0; ++k) {
      e.step_period();
      if (e.wsg_status().position_mm <= 40.5) t_contact = 1e-6 * static_cast<double>(e.utime() - t0);
    }
    std::printf("[ gripper  ] %-6s closes 50 -> 40 mm on a ball in %5.1f ms (its planner model: %5.1f ms)\n",
                c.profile, 1e3 * t_contact, 1e3 * planned);
    EXPECT_GE(t_contact, c.min_s);
    EXPECT_LE(t_contact, c.max_s);
    EXPECT_NEAR(planned, t_contact, 0.003);         // the gap is sampled once per 1 ms period
    for (int k = 0; k < 100; ++k) e.step_period();  // held
    EXPECT_LT((e.balls()[0].pos - e.grasp_point()).norm(), 0.01);
    // squeezed at the commanded force, or (the seed's PD, whose force is its gain times the distance to the
    // target) below it
    if (g.motion.reference == FingerReference::kTrapezoid) {
      EXPECT_NEAR(e.wsg_status().force_n, 10.0, 1.0);
    }
    EXPECT_GT(e.wsg_status().force_n, 0.5);
    EXPECT_LE(e.wsg_status().force_n, 10.0 + 1e-9);
  }
}

TEST(Balls, PerturbChangesTheVelocity) {
  Engine e(default_config());
  ControlRequest l;
  l.type = ControlType::kLaunch;
  l.ball_id = 1;
  l.pos = {0.5, -0.5, 1.5};
  ASSERT_EQ(e.control(l), "");
  e.step_period();
  const Eigen::Vector3d v0 = e.balls()[1].vel;
  ControlRequest p;
  p.type = ControlType::kPerturb;
  p.ball_id = 1;
  p.vel = {0.3, 0, 0};
  ASSERT_EQ(e.control(p), "");
  e.step_period();
  EXPECT_NEAR(e.balls()[1].vel.x() - v0.x(), 0.3, 1e-9);
  p.vel = {NAN, 0, 0};
  EXPECT_NE(e.control(p), "");
}

TEST(BadInput, NonFiniteAndOutOfRangeCommandsAreRejected) {
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  for (int k = 0; k < 300; ++k) e.step_period();  // past the start guard
  ArmCommand c = hold(e, q0);
  c.q_rad(2) = std::nan("");
  EXPECT_NE(e.submit_arm_command(c).find("non-finite joint_position"), std::string::npos);
  c = hold(e, q0);
  c.tau_nm(4) = INFINITY;
  EXPECT_NE(e.submit_arm_command(c).find("non-finite joint_torque"), std::string::npos);
  c = hold(e, q0);
  c.q_rad(1) = 3.0;  // beyond 120 deg
  EXPECT_NE(e.submit_arm_command(c).find("joint_position[1]"), std::string::npos);
  c = hold(e, q0);
  c.utime = e.utime() + 1000;
  EXPECT_NE(e.submit_arm_command(c).find("not a status time"), std::string::npos);
  EXPECT_NE(e.submit_wsg_command({0, 150, 40}).find("target_position_mm"), std::string::npos);
  EXPECT_NE(e.submit_wsg_command({0, 50, 200}).find("force"), std::string::npos);
  EXPECT_NE(e.submit_wsg_command({0, NAN, 20}).find("non-finite"), std::string::npos);
  EXPECT_EQ(e.submit_wsg_command({0, 50, 20}), "");
  EXPECT_EQ(e.submit_arm_command(hold(e, q0)), "");  // still alive and accepting
}

TEST(FriSessionEngine, LateCommandsNeitherKeepNorRestartTheSession) {
  // A client that stalled answers its backlog: each command answers a status that is history. Kept commanding
  // by them, the arm would be driven with the state of long ago; they count as no command at all.
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  const int64_t stalled_at = e.utime();
  ArmCommand late = hold(e, q0);
  int64_t braked_at = -1;
  for (int k = 0; k < 200 && braked_at < 0; ++k) {
    late.utime = stalled_at + k * 100;  // the backlog goes on slower than the robot clock
    const std::string why = e.submit_arm_command(late);
    if (e.utime() - late.utime > 10000) {  // fri.command_max_age_ms
      EXPECT_NE(why.find("late: answers the status of"), std::string::npos) << why;
      EXPECT_EQ(e.last_ignored(), Engine::Ignored::kLate);
    } else {
      EXPECT_EQ(why, "");
    }
    e.step_period();
    if (e.fri_state().brakes) braked_at = e.utime();
  }
  ASSERT_GT(braked_at, 0);
  // the last fresh command answered the status of stalled_at + 10 ms
  EXPECT_NEAR((braked_at - stalled_at) * 1e-3, 10.0 + 50.0, 3.0);  // command_max_age_ms + command_timeout_ms
  // Late commands do not restart the session either (fresh ones do, below).
  for (int k = 0; k < 100; ++k) {
    late.utime = e.utime() - 20000;
    EXPECT_FALSE(e.submit_arm_command(late).empty());
    e.step_period();
    ASSERT_TRUE(e.fri_state().brakes);
  }
  // A late command that is also malformed is rejected as malformed (counted, with its reason), not ignored.
  late.utime = e.utime() - 20000;
  late.tau_nm(3) = std::nan("");
  EXPECT_EQ(e.submit_arm_command(late), "non-finite joint_torque");
  EXPECT_EQ(e.last_ignored(), Engine::Ignored::kNo);
  EXPECT_GT(activate(e, e.arm_status().q_rad), 0);
}

TEST(FriSessionEngine, ASecondCommanderBrakesTheArmAtOnceAndIsNamed) {
  // Two IIWA_COMMANDs answering one status: another process commands the arm. The robot obeys neither from
  // then on: the brakes engage in the same period (well within 10 ms) and stay on until a reset.
  Engine e(default_config());
  const JointVector q0 = e.arm_status().q_rad;
  ASSERT_GT(activate(e, q0), 0);
  ArmCommand mine = hold(e, q0);
  ASSERT_EQ(e.submit_arm_command(mine), "");
  ArmCommand stranger = mine;
  stranger.tau_nm.setConstant(1e9);  // well-formed, finite, and dangerous
  const int64_t at = e.utime();
  const std::string why = e.submit_arm_command(stranger);
  EXPECT_NE(why.find("second commander"), std::string::npos) << why;
  EXPECT_TRUE(e.fri_state().brakes);
  EXPECT_EQ(e.fri_state().fault, Fault::kSecondCommander);
  EXPECT_NE(e.fri_state().fault_detail.find("second commander"), std::string::npos);
  bool event = false;
  for (const auto& ev : e.take_events())
    event =
        event || (ev.type == EventType::kFault && ev.detail.find("second commander") != std::string::npos);
  EXPECT_TRUE(event) << "no FAULT event names the second commander";
  // latched: fresh commands from either are refused, the arm stays where it was
  for (int k = 0; k < 200; ++k) {
    e.step_period();
    EXPECT_FALSE(e.submit_arm_command(hold(e, q0)).empty());
    ASSERT_TRUE(e.fri_state().brakes);
  }
  EXPECT_LT((e.arm_status().q_rad - q0).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT(e.utime(), at);
  // a single commander, one command per status, never trips it
  Engine f(default_config());
  ASSERT_GT(activate(f, f.arm_status().q_rad), 0);
  for (int k = 0; k < 500; ++k) {
    ASSERT_EQ(f.submit_arm_command(hold(f, f.arm_status().q_rad)), "");
    f.step_period();
  }
  EXPECT_FALSE(f.fri_state().brakes);
}

TEST(BadInput, BadConfigNamesTheKey) {
  auto load = [](const std::string& text) { return load_sim_config(ConfigNode::parse(text, "test.yaml")); };
  YAML::Node base = YAML::LoadFile(config_dir() + "/sim.yaml");
  auto text_of = [](const YAML::Node& n) {
    YAML::Emitter out;
    out << n;
    return std::string(out.c_str());
  };
  EXPECT_NO_THROW(load(text_of(base)));
  auto expect_error = [&](const YAML::Node& n, const std::string& key) {
    try {
      load(text_of(n));
      ADD_FAILURE() << "no error for " << key;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  YAML::Node n = YAML::Clone(base);
  n["fri"].remove("command_timeout_ms");
  expect_error(n, "command_timeout_ms");
  n = YAML::Clone(base);
  n["fri"]["speed_fault_factor"] = 1e9;  // safety knobs have upper bounds
  expect_error(n, "speed_fault_factor: must be in [1, 2]");
  n = YAML::Clone(base);
  n["timestep_s"] = 1e-9;
  expect_error(n, "timestep_s: must be >= 1e-5 s");
  n = YAML::Clone(base);
  n["clock"]["period_us"] = "fast";
  expect_error(n, "period_us");
  n = YAML::Clone(base);
  n["robot"] = "iiwa99";
  expect_error(n, "iiwa99");
  n = YAML::Clone(base);
  n["balls"]["radius"] = 0.02;
  expect_error(n, "radius");
  n = YAML::Clone(base);
  n["clock"]["period_us"] = 3000;
  expect_error(n, "period_us");
  n = YAML::Clone(base);
  n["fri"]["command_max_age_ms"] = -1;
  expect_error(n, "command_max_age_ms");
}

}  // namespace
}  // namespace juggler::sim::test

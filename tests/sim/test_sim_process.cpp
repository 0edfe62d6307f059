// juggler-sim as a real process over real udpm LCM: status period, gravity hold, command timeout, start
// guard, torque saturation, a ball in the closed gripper, lockstep reproducibility, malformed commands.
#include <cmath>
#include <juggler/lockstep_ack_t.hpp>

#include "daemon/common/robot_kdl.hpp"
#include "tests/sim/sim_process.hpp"

namespace juggler::sim::test {
namespace {

std::vector<std::string> base_args(const std::string& url) { return {"--lcm-url", url}; }

std::vector<double> zeros() { return std::vector<double>(7, 0.0); }

const fri_state_t* last_fri(const Bus& bus) { return bus.fri.empty() ? nullptr : &bus.fri.back(); }

TEST(SimProcess, StatusEveryPeriod) {
  for (int period : {1000, 2000}) {
    const std::string url = private_lcm_url(period);
    Bus bus(url);
    auto args = base_args(url);
    args.insert(args.end(), {"--realtime", "--period-us", std::to_string(period)});
    SimProcess sim(args);
    bus.spin(1.5);
    ASSERT_GT(bus.statuses.size(), 100u) << "no IIWA_STATUS from juggler-sim";
    int gaps = 0;
    for (std::size_t i = 1; i < bus.statuses.size(); ++i)
      gaps += bus.statuses[i].utime - bus.statuses[i - 1].utime != period;
    EXPECT_LE(gaps, 2) << "utime steps other than the period";  // allow a lost datagram or two
    const std::size_t n = bus.statuses.size(), first = n / 4;   // the mean over the last three quarters
    const double wall =
        std::chrono::duration<double>(bus.status_wall.back() - bus.status_wall[first]).count();
    const double mean_period_us = 1e6 * wall / static_cast<double>(n - 1 - first);
    EXPECT_NEAR(mean_period_us, period, 0.1 * period);
    EXPECT_EQ(bus.statuses.back().num_joints, 7);
    EXPECT_GE(bus.sim_status.size(), 8u);  // 10 Hz
    EXPECT_LE(bus.sim_status.size(), 20u);
    ASSERT_NE(last_fri(bus), nullptr);
    EXPECT_EQ(last_fri(bus)->session_state, fri_state_t::SESSION_MONITORING_READY);
    EXPECT_TRUE(last_fri(bus)->brakes_engaged);
    EXPECT_GT(bus.truths, 100);
  }
}

TEST(SimProcess, StartGuardThenGravityHoldsTheArmInTorqueMode) {
  const std::string url = private_lcm_url(1);
  const std::string cfg = temp_config(
      [](YAML::Node& n) {
        n["fri"]["stiffness_nm_rad"] =
            std::vector<double>(7, 0.0);  // torque-only: gravity compensation alone
        n["fri"]["damping_nms_rad"] = std::vector<double>(7, 0.0);
      },
      "gravity");
  Bus bus(url);
  std::vector<double> q0;
  int64_t first_active = -1;
  bus.responder = [&](const iiwa_status_t& s) {
    if (q0.empty()) q0 = s.joint_position_measured;
    bus.command(s, q0, zeros());
  };
  auto args = base_args(url);
  args.insert(args.end(), {"--config", cfg, "--lockstep", "--duration", "2.0"});
  SimProcess sim(args);
  bus.spin(30, [&] { return !sim.running(); });
  ASSERT_FALSE(sim.running()) << "juggler-sim did not finish 2 s of lockstep";
  ASSERT_GT(bus.statuses.size(), 1900u);
  for (const auto& f : bus.fri)
    if (f.session_state == fri_state_t::SESSION_COMMANDING_ACTIVE && first_active < 0) first_active = f.utime;
  EXPECT_GE(first_active, 250000) << "commands inside the start guard were used";
  EXPECT_LT(first_active, 300000);
  ASSERT_FALSE(bus.sim_status.empty());
  EXPECT_GE(bus.sim_status.back().commands_guarded, 240);
  EXPECT_EQ(bus.sim_status.back().lockstep, true);
  const auto& last = bus.statuses.back();
  EXPECT_GE(last.utime, 1999000);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(last.joint_position_measured[i], q0[i], 1e-4) << "joint " << i + 1;
    EXPECT_NEAR(last.joint_velocity_estimated[i], 0.0, 1e-3);
  }
  // Measured torque carries the gravity load, negated as Drake documents.
  RobotKinematics kin(load_robot("iiwa7"));
  JointVector q;
  for (int i = 0; i < 7; ++i) q(i) = q0[i];
  const JointVector g = kin.gravity(q);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(last.joint_torque_measured[i], -g(i), 0.05 + 0.01 * std::abs(g(i)));
}

TEST(SimProcess, CommandTimeoutEngagesTheBrakes) {
  const std::string url = private_lcm_url(2);
  Bus bus(url);
  std::vector<double> q0;
  bool answering = true;
  int64_t last_answer = 0;
  bus.responder = [&](const iiwa_status_t& s) {
    if (q0.empty()) q0 = s.joint_position_measured;
    if (!answering) return;
    bus.command(s, q0, zeros());
    last_answer = s.utime;
  };
  auto args = base_args(url);
  args.push_back("--realtime");
  SimProcess sim(args);
  ASSERT_TRUE(bus.spin(3, [&] {
    return last_fri(bus) && bus.fri.back().session_state == fri_state_t::SESSION_COMMANDING_ACTIVE;
  })) << "never reached COMMANDING_ACTIVE";
  EXPECT_FALSE(bus.fri.back().brakes_engaged);
  bus.spin(0.2);
  answering = false;  // the controller dies
  const std::size_t before = bus.events.size();
  ASSERT_TRUE(bus.spin(2, [&] { return bus.fri.back().brakes_engaged; })) << "brakes never engaged";
  const auto& f = bus.fri.back();
  EXPECT_EQ(f.session_state, fri_state_t::SESSION_MONITORING_READY);
  EXPECT_EQ(f.fault, fri_state_t::FAULT_COMMAND_TIMEOUT);
  // command_timeout_ms (50) of sim time after the last command arrived; in real time the last answer may
  // arrive a few periods after the status it answers on a loaded machine.
  EXPECT_GT(f.command_age_ms, 50.0);
  EXPECT_LT(f.command_age_ms, 52.0);
  EXPECT_GE((f.utime - last_answer) * 1e-3, 50.0);
  EXPECT_LE((f.utime - last_answer) * 1e-3, 80.0);
  bus.spin(0.1);
  bool brake_event = false;
  for (std::size_t i = before; i < bus.events.size(); ++i)
    brake_event |= bus.events[i].type == sim_event_t::TYPE_BRAKES;
  EXPECT_TRUE(brake_event);
  // Held by the brakes: positions do not change any more.
  const auto a = bus.statuses.back().joint_position_measured;
  bus.spin(0.3);
  EXPECT_EQ(bus.statuses.back().joint_position_measured, a);
}

TEST(SimProcess, TorquesSaturateAtTheProfileLimits) {
  const std::string url = private_lcm_url(3);
  Bus bus(url);
  std::vector<double> q0;
  bool active = false;
  int64_t kick_at = -1;
  bus.responder = [&](const iiwa_status_t& s) {
    if (q0.empty()) q0 = s.joint_position_measured;
    active =
        active || (last_fri(bus) && bus.fri.back().session_state == fri_state_t::SESSION_COMMANDING_ACTIVE);
    std::vector<double> tau = zeros();
    if (active && kick_at < 0) kick_at = s.utime;
    if (kick_at >= 0 && s.utime == kick_at) tau = {500, -500, 500, -500, 500, -500, 500};
    bus.command(s, q0, tau);
  };
  auto args = base_args(url);
  args.insert(args.end(), {"--lockstep", "--duration", "0.6"});
  SimProcess sim(args);
  bus.spin(30, [&] { return !sim.running(); });
  ASSERT_GT(kick_at, 0);
  const double limits[7] = {176, 176, 110, 110, 110, 40, 40};  // iiwa 7 manufacturer profile
  const iiwa_status_t* after = nullptr;
  for (const auto& s : bus.statuses)
    if (s.utime == kick_at + 1000) after = &s;
  ASSERT_NE(after, nullptr);
  for (int i = 0; i < 7; ++i) {
    const double sign = i % 2 == 0 ? 1 : -1;
    EXPECT_DOUBLE_EQ(after->joint_torque_measured[i], -sign * limits[i]) << "joint " << i + 1;
  }
}

TEST(SimProcess, BallDroppedIntoTheClosedGripperStaysHeld) {
  const std::string url = private_lcm_url(4);
  Bus bus(url);
  RobotKinematics kin(load_robot("iiwa7"));
  std::vector<double> q0;
  bool launched = false, closed = false;
  int64_t active_at = -1;
  bus.responder = [&](const iiwa_status_t& s) {
    if (q0.empty()) q0 = s.joint_position_measured;
    if (active_at < 0 && last_fri(bus) &&
        bus.fri.back().session_state == fri_state_t::SESSION_COMMANDING_ACTIVE)
      active_at = s.utime;
    if (active_at >= 0 && !launched) {
      JointVector q;
      for (int i = 0; i < 7; ++i) q(i) = s.joint_position_measured[i];
      const Eigen::Vector3d p = kin.grasp_pose(q).translation() + Eigen::Vector3d(0, 0, 0.15);
      sim_control_t c{};
      c.utime = 0;
      c.type = sim_control_t::TYPE_LAUNCH;
      c.ball_id = 0;
      for (int k = 0; k < 3; ++k) c.position[k] = p(k);
      bus.lcm.publish("SIM_CONTROL", &c);
      launched = true;
    }
    if (launched && !closed && s.utime > active_at + 600000) {
      schunk_wsg_command_t w{};
      w.utime = s.utime;
      w.target_position_mm = 0;
      w.force = 40;
      bus.lcm.publish("SCHUNK_WSG_COMMAND", &w);
      closed = true;
    }
    bus.command(s, q0, zeros());
  };
  auto args = base_args(url);
  args.insert(args.end(), {"--lockstep", "--duration", "2.0"});
  SimProcess sim(args);
  bus.spin(40, [&] { return !sim.running(); });
  ASSERT_TRUE(closed);
  EXPECT_EQ(bus.count_events(sim_event_t::TYPE_LAUNCH), 1);
  EXPECT_EQ(bus.count_events(sim_event_t::TYPE_CATCH), 1);
  EXPECT_EQ(bus.count_events(sim_event_t::TYPE_DROP), 0);
  ASSERT_GE(bus.truth.num_balls, 1);
  EXPECT_EQ(bus.truth.phase[0], ball_truth_t::PHASE_HELD);
  JointVector q;
  for (int i = 0; i < 7; ++i) q(i) = bus.statuses.back().joint_position_measured[i];
  const Eigen::Vector3d gp = kin.grasp_pose(q).translation();
  const Eigen::Vector3d b(bus.truth.position[0][0], bus.truth.position[0][1], bus.truth.position[0][2]);
  EXPECT_LT((b - gp).norm(), 0.015);
  EXPECT_NEAR(bus.wsg.actual_position_mm, 40, 2);
}

//! One lockstep run answering with a hold; a LAUNCH_TO_GRIPPER scheduled at 0.3 s; final BALL_TRUTH.
ball_truth_t lockstep_run(int salt, int seed) {
  const std::string url = private_lcm_url(10 + salt);
  Bus bus(url);
  std::vector<double> q0;
  bool sent = false;
  bus.responder = [&](const iiwa_status_t& s) {
    if (q0.empty()) q0 = s.joint_position_measured;
    if (!sent) {
      sim_control_t c{};
      c.utime = 300000;  // applied at this sim time
      c.type = sim_control_t::TYPE_LAUNCH_TO_GRIPPER;
      c.ball_id = -1;
      bus.lcm.publish("SIM_CONTROL", &c);
      c.utime = 500000;
      c.type = sim_control_t::TYPE_LAUNCH;
      c.position[0] = 0.3;
      c.position[2] = 1.5;
      c.velocity[1] = 0.5;
      bus.lcm.publish("SIM_CONTROL", &c);
      sent = true;
    }
    bus.command(s, q0, zeros());
  };
  SimProcess sim({"--lcm-url", url, "--lockstep", "--duration", "1.2", "--seed", std::to_string(seed)});
  bus.spin(40, [&] { return !sim.running(); });
  EXPECT_GE(bus.truth.utime, 1199000);
  return bus.truth;
}

TEST(SimProcess, LockstepRunsWithOneSeedAreIdentical) {
  const ball_truth_t a = lockstep_run(0, 5), b = lockstep_run(1, 5), c = lockstep_run(2, 6);
  ASSERT_EQ(a.num_balls, 3);
  ASSERT_EQ(a.utime, b.utime);
  EXPECT_NE(a.phase[0], ball_truth_t::PHASE_IDLE);  // launched
  EXPECT_NE(a.phase[1], ball_truth_t::PHASE_IDLE);
  for (int i = 0; i < a.num_balls; ++i) {
    EXPECT_EQ(a.position[i], b.position[i]) << "ball " << i;  // bitwise
    EXPECT_EQ(a.velocity[i], b.velocity[i]) << "ball " << i;
    EXPECT_EQ(a.phase[i], b.phase[i]);
  }
  EXPECT_NE(a.position[0], c.position[0]) << "the seed does not reach the launcher noise";
}

TEST(SimProcess, MalformedCommandsAreRejectedAndCounted) {
  const std::string url = private_lcm_url(5);
  Bus bus(url);
  SimProcess sim({"--lcm-url", url, "--realtime"});
  ASSERT_TRUE(bus.spin(3, [&] { return bus.statuses.size() > 300; }));  // past the start guard
  const auto s = bus.statuses.back();
  // 1. a WSG command on IIWA_COMMAND (unknown fingerprint)
  schunk_wsg_command_t w{};
  bus.lcm.publish("IIWA_COMMAND", &w);
  // 2. six joints
  iiwa_command_t c;
  c.utime = s.utime;
  c.num_joints = 6;
  c.joint_position.assign(6, 0.0);
  c.num_torques = 0;
  bus.lcm.publish("IIWA_COMMAND", &c);
  // 3. NaN position
  c.num_joints = 7;
  c.joint_position = s.joint_position_measured;
  c.joint_position[3] = std::nan("");
  bus.lcm.publish("IIWA_COMMAND", &c);
  // 4. garbage bytes
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  bus.lcm.publish("IIWA_COMMAND", junk, sizeof junk);
  // 5. WSG out of range
  w.target_position_mm = 500;
  w.force = 40;
  bus.lcm.publish("SCHUNK_WSG_COMMAND", &w);
  bus.spin(0.5);
  ASSERT_TRUE(sim.running()) << "juggler-sim died on bad input";
  ASSERT_FALSE(bus.sim_status.empty());
  const auto& st = bus.sim_status.back();
  std::map<std::string, int64_t> counts;
  for (int i = 0; i < st.num_rejected; ++i) counts[st.rejected_channel[i]] = st.rejected_count[i];
  EXPECT_EQ(counts["IIWA_COMMAND"], 4);
  EXPECT_EQ(counts["SCHUNK_WSG_COMMAND"], 1);
  EXPECT_NE(st.last_rejection.find("SCHUNK_WSG_COMMAND: target_position_mm"), std::string::npos)
      << st.last_rejection;
  EXPECT_EQ(st.commands_accepted, 0);
  const int64_t t = bus.statuses.back().utime;
  bus.spin(0.2);
  EXPECT_GT(bus.statuses.back().utime, t);  // still running, state kept
  EXPECT_EQ(bus.statuses.back().joint_position_measured, s.joint_position_measured);
}

TEST(SimProcess, LockstepWaitsForEveryParticipantAndStepsOnWithoutTheDead) {
  const std::string url = private_lcm_url(6);
  const std::string cfg = temp_config(
      [](YAML::Node& n) {
        // 0.2 s: long enough that a live responder descheduled on a loaded machine is not taken for dead.
        n["clock"]["lockstep_timeout_s"] = 0.2;
        n["clock"]["participants"] = std::vector<std::string>{"controller", "planner"};
      },
      "participants");
  Bus bus(url);
  std::vector<double> q0;
  int64_t max_status = 0;
  bus.responder = [&](const iiwa_status_t& s) {
    if (q0.empty()) q0 = s.joint_position_measured;
    max_status = std::max(max_status, s.utime);
    if (s.utime < 400000) {  // the planner dies at 0.4 s
      lockstep_ack_t a;
      a.utime = s.utime;
      a.participant = "planner";
      bus.lcm.publish("LOCKSTEP_ACK", &a);
    }
    if (s.utime < 600000) bus.command(s, q0, zeros());  // the controller dies at 0.6 s
  };
  SimProcess sim({"--lcm-url", url, "--config", cfg, "--lockstep", "--duration", "1.0"});
  bus.spin(30, [&] { return !sim.running(); });
  ASSERT_FALSE(sim.running());  // it reached --duration on its own: no deadlock on the dead participants
  // Statuses well past the controller's death at 0.6 s arrived (the tail of the burst may be lost on a
  // loaded machine: the listener is not a participant, so nothing waits for it).
  EXPECT_GE(max_status, 700000);
  ASSERT_FALSE(bus.sim_status.empty());
  EXPECT_EQ(bus.sim_status.back().lockstep_timeouts, 6);  // 3 per dead participant, then not waited for
  ASSERT_NE(last_fri(bus), nullptr);
  EXPECT_TRUE(bus.fri.back().brakes_engaged);
  EXPECT_EQ(bus.fri.back().fault, fri_state_t::FAULT_COMMAND_TIMEOUT);
  int64_t braked_at = -1;
  for (const auto& f : bus.fri)
    if (f.brakes_engaged && f.utime > 500000 && braked_at < 0) braked_at = f.utime;
  EXPECT_NEAR(braked_at * 1e-3, 600 + 50, 3);  // the FRI command timeout, in sim time
}

TEST(SimProcess, PauseStopsTheClock) {
  const std::string url = private_lcm_url(7);
  Bus bus(url);
  SimProcess sim({"--lcm-url", url, "--realtime"});
  ASSERT_TRUE(bus.spin(3, [&] { return bus.statuses.size() > 100; }));
  sim_control_t c{};
  c.type = sim_control_t::TYPE_PAUSE;
  bus.lcm.publish("SIM_CONTROL", &c);
  bus.spin(0.1);
  const std::size_t n = bus.statuses.size();
  const int64_t t = bus.statuses.back().utime;
  bus.spin(0.4);
  EXPECT_LE(bus.statuses.size(), n + 2);
  ASSERT_FALSE(bus.sim_status.empty());
  EXPECT_TRUE(bus.sim_status.back().paused);
  c.type = sim_control_t::TYPE_RESUME;
  bus.lcm.publish("SIM_CONTROL", &c);
  bus.spin(0.3);
  EXPECT_GT(bus.statuses.size(), n + 100);
  EXPECT_LT(bus.statuses.back().utime - t, 400000);  // sim time stood still while paused
}

TEST(SimProcess, BadConfigFailsAtStartNamingTheKey) {
  const std::string cfg =
      temp_config([](YAML::Node& n) { n["clock"].remove("lockstep_timeout_s"); }, "badcfg");
  const std::string err = "/tmp/juggler_sim_test_" + std::to_string(getpid()) + "_stderr.txt";
  auto run = [&](const std::vector<std::string>& args) {
    SimProcess p(args, err);
    const int rc = p.wait(10);
    std::ifstream f(err);
    return std::make_pair(rc, std::string(std::istreambuf_iterator<char>(f), {}));
  };
  auto [rc, text] = run({"--config", cfg});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(text.find("lockstep_timeout_s"), std::string::npos) << text;
  std::tie(rc, text) = run({"--robot", "iiwa99"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(text.find("iiwa99"), std::string::npos) << text;
  const std::string cfg2 = temp_config([](YAML::Node& n) { n["balls"]["mass_kg"] = "heavy"; }, "badcfg2");
  std::tie(rc, text) = run({"--config", cfg2});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(text.find("mass_kg"), std::string::npos) << text;
}

}  // namespace
}  // namespace juggler::sim::test

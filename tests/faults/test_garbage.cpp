// juggler-inject's messages against the real receivers' decoding and checks, in-process: the simulator's
// (translate + engine) and the controller's (byte checks, translate, core, plan preparation) refuse every one,
// while the well-formed templates they are made from would be accepted (so the checks are not vacuous).
#include <gtest/gtest.h>

#include "controller.hpp"
#include "engine.hpp"
#include "garbage.hpp"
#include "../../daemon/controller/translate.hpp"  // two files of this name: both by path
#include "../../sim/node/translate.hpp"

namespace {

using namespace juggler;
using inject::Flaw;
using inject::GarbageMaker;

constexpr int kPerChannel = 3000;

sim::SimConfig sim_config() {
  auto c = sim::load_sim_config_file("");
  c.model.balls.count = 1;
  return c;
}

TEST(Garbage, TheSimulatorRefusesEveryInjectedMessage) {
  sim::Engine e(sim_config());
  for (int k = 0; k < 1100; ++k) e.step_period();  // past the start guard and past the templates' utime
  GarbageMaker g(11);
  int decoded = 0;
  for (int k = 0; k < kPerChannel; ++k) {
    const Flaw f = g.any_flaw();
    {
      const auto b = g.make("IIWA_COMMAND", f);
      sim::ArmCommand c;
      if (sim::decode_arm_command(b.data(), static_cast<int>(b.size()), c).empty()) {
        ++decoded;
        EXPECT_NE(e.submit_arm_command(c), "") << inject::to_string(f);
      }
    }
    {
      const auto b = g.make("SCHUNK_WSG_COMMAND", f);
      sim::WsgCommand c;
      if (sim::decode_wsg_command(b.data(), static_cast<int>(b.size()), c).empty()) {
        ++decoded;
        EXPECT_NE(e.submit_wsg_command(c), "") << inject::to_string(f);
      }
    }
    {
      const auto b = g.make("SIM_CONTROL", f);
      sim::ControlRequest r;
      if (sim::decode_control(b.data(), static_cast<int>(b.size()), r).empty()) {
        ++decoded;
        EXPECT_NE(e.check_control(r), "") << inject::to_string(f);
      }
    }
    {
      const auto b = g.make("LOCKSTEP_ACK", f);
      int64_t utime = 0;
      std::string name;
      if (sim::decode_ack(b.data(), static_cast<int>(b.size()), utime, name).empty()) {
        ++decoded;
        EXPECT_TRUE(utime < 0 || (name != "planner" && name != "perception")) << name << " " << utime;
      }
    }
  }
  EXPECT_GT(decoded, kPerChannel / 4);  // the value flaws decode and reach the engine's checks
  // The templates (a flaw-free message) would be accepted: the refusals above are the flaws' doing.
  sim::ArmCommand c;
  c.utime = e.utime();
  c.has_positions = c.has_torques = true;
  c.q_rad = e.arm_status().q_rad;
  EXPECT_EQ(e.submit_arm_command(c), "");
}

TEST(Garbage, TheControllerRefusesEveryInjectedStatusAndPlan) {
  const auto robot = load_robot("iiwa7", "manufacturer");
  const auto config = load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/controller.yaml");
  Controller ctl(config, robot);
  RobotState s0;
  s0.utime = 5'000'000;
  s0.q << 0, 0.5, 0, -1.0, 0, 0.5, 0;
  Command cmd;
  ASSERT_TRUE(ctl.update(s0, cmd));  // active, holding s0.q
  GarbageMaker g(12);
  iiwa_status_t msg;
  char why[kReasonLength];
  int statuses_decoded = 0, plans_decoded = 0;
  for (int k = 0; k < kPerChannel; ++k) {
    const Flaw f = g.any_flaw();
    const auto b = g.make("IIWA_STATUS", f);
    RobotState s;
    if (check_status_bytes(b.data(), static_cast<int>(b.size()), why, sizeof why) &&
        msg.decode(b.data(), 0, static_cast<int>(b.size())) >= 0) {
      ++statuses_decoded;
      if (from_lcm(msg, s, why, sizeof why)) {
        EXPECT_FALSE(ctl.update(s, cmd)) << inject::to_string(f);
      }
    }
    const auto p = g.make("PLAN", f);
    if (check_plan_bytes(p.data(), static_cast<int>(p.size())).empty()) {
      plan_t pm;
      ASSERT_GE(pm.decode(p.data(), 0, static_cast<int>(p.size())), 0);
      ++plans_decoded;
      PlanInput in;
      if (from_lcm(pm, in).empty()) {
        EXPECT_NE(prepare_plan(in, config, robot)->rejection, "") << inject::to_string(f);
      }
    }
  }
  EXPECT_GT(statuses_decoded, kPerChannel / 4);
  EXPECT_GT(plans_decoded, kPerChannel / 4);
  // Nothing moved: still active, holding the pose latched from the one real status, no fault.
  EXPECT_EQ(ctl.status().lifecycle, Lifecycle::kActive);
  EXPECT_EQ(ctl.status().activations, 1);
  EXPECT_EQ(ctl.status().faults, 0) << ctl.status().last_fault;
  EXPECT_EQ((ctl.hold_pose() - s0.q).norm(), 0.0);
  EXPECT_GT(ctl.status().messages_rejected, 0);
}

}  // namespace

// juggler-inject's messages against the real receivers' decoding and checks, in-process: the simulator's
// (translate + engine) and the controller's (byte checks, translate, core, plan preparation) refuse every
// one, while the well-formed templates they are made from would be accepted (so the checks are not vacuous);
// and daemon/bus's checked decoding (planner, perception) survives every one.
#include <gtest/gtest.h>

#include <climits>
#include <cstring>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/image_array_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <limits>

#include "daemon/bus/checked_subscriptions.hpp"
#include "daemon/controller/controller.hpp"
#include "daemon/controller/translate.hpp"  // two files of this name: both by path
#include "sim/engine/engine.hpp"
#include "sim/node/translate.hpp"
#include "tools/inject/garbage.hpp"

namespace {

using namespace juggler;
using namespace juggler::controller;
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

// Whether the robot follows commands comes with each status, as drake-iiwa-driver sends it:
// joint_position_ipo all finite in the commanding session states, all NaN otherwise. Anything between is
// garbage, never a state.
TEST(Garbage, TheInterpolatorPositionSaysWhetherTheRobotCommandsAndAMixIsRejected) {
  iiwa_status_t m = sim::make_iiwa_status();  // every array sized, zeros
  m.utime = 1000;
  m.joint_position_ipo.assign(kNumJoints, 0.1);
  RobotState st;
  char why[kReasonLength] = "";
  ASSERT_TRUE(from_lcm(m, st, why, sizeof why)) << why;
  EXPECT_TRUE(st.commanding);
  m.joint_position_ipo.assign(kNumJoints, std::numeric_limits<double>::quiet_NaN());
  ASSERT_TRUE(from_lcm(m, st, why, sizeof why)) << why;
  EXPECT_FALSE(st.commanding) << "all NaN: a robot in monitoring, braked or faulted";
  m.joint_position_ipo[3] = 0.2;
  EXPECT_FALSE(from_lcm(m, st, why, sizeof why));
  EXPECT_NE(std::string(why).find("joint_position_ipo"), std::string::npos) << why;
  m.joint_position_ipo.assign(kNumJoints, 0.1);
  m.joint_position_ipo[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(from_lcm(m, st, why, sizeof why));
  // a NaN anywhere else is still garbage
  m.joint_position_ipo.assign(kNumJoints, std::numeric_limits<double>::quiet_NaN());
  m.joint_position_measured[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(from_lcm(m, st, why, sizeof why));
}

template <class Msg>
std::string checked(const std::vector<uint8_t>& b, Msg& m) {
  lcm::ReceiveBuffer rb{};
  rb.data = const_cast<uint8_t*>(b.data());
  rb.data_size = static_cast<uint32_t>(b.size());
  return bus::decode_checked(&rb, m);
}

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// What the planner and perception subscribe to, through bus::decode_checked: no garbage may crash it or make
// it allocate (LCM 1.3.1 copies 2 GB for a string length of INT_MIN, zero-fills 8 GB for a count of INT_MAX),
// and well-formed messages must still pass.
TEST(Garbage, CheckedDecodingSurvivesEveryInjectedMessage) {
  GarbageMaker g(13);
  int decoded = 0, rejected = 0;
  auto one = [&](auto msg, const char* channel, Flaw f) {
    checked(g.make(channel, f), msg).empty() ? ++decoded : ++rejected;
  };
  for (int k = 0; k < kPerChannel; ++k) {
    const Flaw f = g.any_flaw();
    one(sim_event_t{}, "SIM_EVENT", f);
    one(fri_state_t{}, "IIWA_FRI_STATE", f);
    one(controller_status_t{}, "CONTROLLER_STATUS", f);
    one(ball_state_t{}, "BALL_STATE", f);
    one(ball_truth_t{}, "BALL_TRUTH", f);
    one(iiwa_status_t{}, "IIWA_STATUS", f);
    one(schunk_wsg_status_t{}, "SCHUNK_WSG_STATUS", f);
    one(image_array_t{}, "CAMERA_front", f);
  }
  EXPECT_GT(rejected, kPerChannel * 8 / 2);  // most flaws are refused here; value flaws are for the receivers
  EXPECT_GT(decoded, kPerChannel / 4);

  // The fatal one, exactly: SIM_EVENT's detail length (after 8 + 8 + 1 + 4 + 4 + 48 bytes) set to INT_MIN.
  sim_event_t ev{};
  ev.utime = 1'000'000;
  ev.detail = "drop";
  ev.velocity[2] = -0.0;  // 80 00 00 00 00 00 00 00: the pattern in a data field
  auto b = encode(ev);
  const std::size_t at = 8 + 8 + 1 + 4 + 4 + 48;
  sim_event_t out;
  EXPECT_EQ(checked(b, out), "") << "a well-formed event with -0.0 in it";
  EXPECT_EQ(out.detail, "drop");
  EXPECT_TRUE(std::signbit(out.velocity[2]));
  const uint8_t int_min[4] = {0x80, 0, 0, 0};
  std::memcpy(b.data() + at, int_min, 4);
  EXPECT_NE(checked(b, out), "");
  // A double whose last byte is 0x80 right before a small string length (80 | 00 00 00 05) is data.
  ev.velocity[2] = 0;
  b = encode(ev);
  b[at - 1] = 0x80;
  EXPECT_EQ(checked(b, out), "") << "0x80 before a string length";
  EXPECT_EQ(out.detail, "drop");

  // BALL_TRUTH's num_balls (after fingerprint and utime) set to INT_MAX: refused without allocating.
  ball_truth_t bt{};
  bt.utime = 1'000'000;
  bt.num_balls = 1;
  bt.id = {0};
  bt.position = {{0.1, 0.2, 0.3}};
  bt.velocity = {{0, 0, 1}};
  bt.radius = {0.02};
  bt.phase = {ball_truth_t::PHASE_FLIGHT};
  b = encode(bt);
  ball_truth_t bto;
  EXPECT_EQ(checked(b, bto), "");
  const uint8_t int_max[4] = {0x7F, 0xFF, 0xFF, 0xFF};
  std::memcpy(b.data() + 16, int_max, 4);
  EXPECT_NE(checked(b, bto), "");

  // A real camera frame set (three 640 x 480 depth images, 3.7 MB) passes.
  image_array_t frames{};
  frames.header.utime = 1'000'000;
  frames.header.frame_name = "front";
  for (int i = 0; i < 3; ++i) {
    image_t im{};
    im.header = frames.header;
    im.width = 640;
    im.height = 480;
    im.row_stride = 640 * 4;
    im.size = im.row_stride * im.height;
    im.data.assign(static_cast<std::size_t>(im.size), 0x80);
    im.pixel_format = image_t::PIXEL_FORMAT_DEPTH;
    im.channel_type = image_t::CHANNEL_TYPE_FLOAT32;
    frames.images.push_back(im);
  }
  frames.num_images = 3;
  b = encode(frames);
  image_array_t fo;
  EXPECT_EQ(checked(b, fo), "");
  EXPECT_EQ(fo.images.at(2).data.size(), 640u * 480u * 4u);
}

}  // namespace

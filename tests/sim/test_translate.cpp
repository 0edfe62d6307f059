// LCM edge of juggler-sim: malformed bytes give reasons, never exceptions.
#include <gtest/gtest.h>

#include "sim/node/translate.hpp"

namespace juggler::sim {
namespace {

template <class M>
std::vector<uint8_t> encode(const M& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

iiwa_command_t good() {
  iiwa_command_t m;
  m.utime = 1000;
  m.num_joints = 7;
  m.joint_position.assign(7, 0.1);
  m.num_torques = 7;
  m.joint_torque.assign(7, 0.5);
  return m;
}

TEST(Translate, DecodesAGoodCommand) {
  ArmCommand c;
  const auto buf = encode(good());
  ASSERT_EQ(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c), "");
  EXPECT_EQ(c.utime, 1000);
  EXPECT_TRUE(c.has_positions && c.has_torques);
  EXPECT_DOUBLE_EQ(c.tau_nm(6), 0.5);
  auto round = to_lcm(c);
  EXPECT_EQ(encode(round), buf);
}

TEST(Translate, RejectsMalformedCommands) {
  ArmCommand c;
  auto m = good();
  m.num_joints = 6;
  m.joint_position.resize(6);
  auto buf = encode(m);
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("num_joints = 6"),
            std::string::npos);
  m = good();
  m.num_torques = 3;
  m.joint_torque.resize(3);
  buf = encode(m);
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("num_torques = 3"),
            std::string::npos);
  buf = encode(good());
  buf[18] = 0xff;  // num_joints high byte: negative
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("num_joints"),
            std::string::npos);
  buf = encode(good());
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()) - 5, c).find("truncated"),
            std::string::npos);
  buf[0] ^= 0x5a;
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("unknown fingerprint"),
            std::string::npos);
  EXPECT_NE(decode_arm_command(buf.data(), 3, c), "");
  // A WSG command on the arm channel: wrong fingerprint.
  schunk_wsg_command_t w{};
  std::vector<uint8_t> wb(w.getEncodedSize());
  w.encode(wb.data(), 0, static_cast<int>(wb.size()));
  EXPECT_NE(decode_arm_command(wb.data(), static_cast<int>(wb.size()), c).find("unknown fingerprint"),
            std::string::npos);
  WsgCommand wc;
  EXPECT_EQ(decode_wsg_command(wb.data(), static_cast<int>(wb.size()), wc), "");
  ControlRequest r;
  sim_control_t ctl{};
  ctl.type = 42;
  std::vector<uint8_t> cb(ctl.getEncodedSize());
  ctl.encode(cb.data(), 0, static_cast<int>(cb.size()));
  EXPECT_NE(decode_control(cb.data(), static_cast<int>(cb.size()), r).find("unknown SIM_CONTROL type"),
            std::string::npos);
}

TEST(Translate, AFeedRequestIsALaunchAtItsTimeAndABadStringIsRefused) {
  ball_feed_request_t m{};
  m.utime = 2'500'000;
  m.request_id = 3;
  m.position[2] = 0.2;
  m.velocity[1] = -1.0;
  m.velocity[2] = 3.0;
  m.what = "a ball to the catch point";
  auto buf = encode(m);
  ControlRequest r;
  ASSERT_EQ(decode_feed_request(buf.data(), static_cast<int>(buf.size()), r), "");
  EXPECT_EQ(r.type, ControlType::kLaunch);
  EXPECT_EQ(r.utime, 2'500'000);
  EXPECT_EQ(r.ball_id, -1);
  EXPECT_DOUBLE_EQ(r.pos.z(), 0.2);
  EXPECT_DOUBLE_EQ(r.vel.y(), -1.0);
  // the string's length (at byte 72) claims more than there is
  buf[72] = 0x7f;
  EXPECT_NE(decode_feed_request(buf.data(), static_cast<int>(buf.size()), r).find("what string length"),
            std::string::npos);
  EXPECT_NE(decode_feed_request(buf.data(), 40, r), "");
}

TEST(Translate, TheTrueBallsAsBallStatesAreThoseInFlightAndInTheGripper) {
  std::vector<BallState> balls(4);
  balls[0].phase = BallPhase::kFlight;
  balls[0].pos = Eigen::Vector3d(0.8, 0, 1.0);
  balls[1].phase = BallPhase::kHeld;
  balls[2].phase = BallPhase::kDropped;
  balls[3].phase = BallPhase::kIdle;
  for (int i = 0; i < 4; ++i) balls[i].id = i;
  ball_state_t m;
  to_ball_states(1234, balls, m);
  EXPECT_EQ(m.source, "truth");
  EXPECT_EQ(m.utime, 1234);
  ASSERT_EQ(m.num_balls, 2);
  EXPECT_EQ(m.id, (std::vector<int32_t>{0, 1}));
  EXPECT_DOUBLE_EQ(m.position[0][2], 1.0);
  EXPECT_FALSE(m.held[0]);
  EXPECT_TRUE(m.held[1]);
  for (double c : m.covariance[0]) EXPECT_EQ(c, 0.0);
  // it encodes as a well-formed message (sizes consistent)
  const auto buf = encode(m);
  ball_state_t back;
  EXPECT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
}

}  // namespace
}  // namespace juggler::sim

// LCM edge of juggler-sim: malformed bytes give reasons, never exceptions.
#include <gtest/gtest.h>

#include "translate.hpp"

namespace juggler::sim {
namespace {

std::vector<uint8_t> encode(const iiwa_command_t& m) {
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
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("num_joints = 6"), std::string::npos);
  m = good();
  m.num_torques = 3;
  m.joint_torque.resize(3);
  buf = encode(m);
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("num_torques = 3"), std::string::npos);
  buf = encode(good());
  buf[18] = 0xff;  // num_joints high byte: negative
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("num_joints"), std::string::npos);
  buf = encode(good());
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()) - 5, c).find("truncated"), std::string::npos);
  buf[0] ^= 0x5a;
  EXPECT_NE(decode_arm_command(buf.data(), static_cast<int>(buf.size()), c).find("unknown fingerprint"), std::string::npos);
  EXPECT_NE(decode_arm_command(buf.data(), 3, c), "");
  // A WSG command on the arm channel: wrong fingerprint.
  schunk_wsg_command_t w{};
  std::vector<uint8_t> wb(w.getEncodedSize());
  w.encode(wb.data(), 0, static_cast<int>(wb.size()));
  EXPECT_NE(decode_arm_command(wb.data(), static_cast<int>(wb.size()), c).find("unknown fingerprint"), std::string::npos);
  WsgCommand wc;
  EXPECT_EQ(decode_wsg_command(wb.data(), static_cast<int>(wb.size()), wc), "");
  ControlRequest r;
  sim_control_t ctl{};
  ctl.type = 42;
  std::vector<uint8_t> cb(ctl.getEncodedSize());
  ctl.encode(cb.data(), 0, static_cast<int>(cb.size()));
  EXPECT_NE(decode_control(cb.data(), static_cast<int>(cb.size()), r).find("unknown SIM_CONTROL type"), std::string::npos);
}

}  // namespace
}  // namespace juggler::sim

// Generic JSON decoding against bytes encoded by the generated C++ of the project's types.
#include <gtest/gtest.h>

#include <vector>

#include "all_msgs.hpp"
#include "msgs/lcm_check.hpp"
#include "tools/lcmtypes/lcm_decode.hpp"

using namespace juggler::lcmtypes;
using json = juggler::lcmtypes::Json;

namespace {

const TypeRegistry& registry() {
  static const TypeRegistry reg = load_project_types();
  return reg;
}

template <typename T>
std::vector<uint8_t> encode(const T& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  EXPECT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

template <typename T>
json decode(const T& msg) {
  const auto buf = encode(msg);
  const DecodedMessage d = decode_message(registry(), buf.data(), buf.size());
  EXPECT_NE(d.type, nullptr);
  return d.value;
}

}  // namespace

TEST(LcmDecode, EveryProjectTypeDecodesAsItself) {
  int n = 0;
  for_each_generated_type([&](auto msg, const char* name) {
    const auto buf = encode(msg);
    const DecodedMessage d = decode_message(registry(), buf.data(), buf.size());
    ASSERT_NE(d.type, nullptr) << name;
    EXPECT_EQ(d.type->full_name(), name);
    EXPECT_TRUE(d.value.is_object()) << name;
    ++n;
  });
  EXPECT_GE(n, 20);
}

TEST(LcmDecode, IiwaStatusFields) {
  juggler::iiwa_status_t s{};
  s.utime = -5;
  s.num_joints = 7;
  for (int i = 0; i < 7; ++i) {
    s.joint_position_measured.push_back(0.1 * i);
    s.joint_velocity_estimated.push_back(-0.5 * i);
    s.joint_position_commanded.push_back(1.0 + i);
    s.joint_position_ipo.push_back(2.0 + i);
    s.joint_torque_measured.push_back(-10.0 * i);
    s.joint_torque_commanded.push_back(3.25 * i);
    s.joint_torque_external.push_back(1e-9 * i);
  }
  const json j = decode(s);
  EXPECT_EQ(j["utime"].get<int64_t>(), -5);
  EXPECT_EQ(j["num_joints"].get<int>(), 7);
  EXPECT_EQ(j["joint_position_measured"].get<std::vector<double>>(), s.joint_position_measured);
  EXPECT_EQ(j["joint_velocity_estimated"].get<std::vector<double>>(), s.joint_velocity_estimated);
  EXPECT_EQ(j["joint_torque_external"].get<std::vector<double>>(), s.joint_torque_external);
}

TEST(LcmDecode, MultiDimensionalArraysAndInt8) {
  juggler::ball_truth_t b{};
  b.utime = 1;
  b.num_balls = 2;
  b.id = {4, 9};
  b.position = {{1, 2, 3}, {4, 5, 6}};
  b.velocity = {{-1, -2, -3}, {0.5, 0, 0}};
  b.radius = {0.02, 0.03};
  b.phase = {juggler::ball_truth_t::PHASE_FLIGHT, juggler::ball_truth_t::PHASE_DROPPED};
  const json j = decode(b);
  EXPECT_EQ(j["position"][1][2].get<double>(), 6.0);
  EXPECT_EQ(j["velocity"][0][1].get<double>(), -2.0);
  EXPECT_EQ(j["id"][1].get<int>(), 9);
  EXPECT_EQ(j["phase"][1].get<int>(), 3);
}

TEST(LcmDecode, NestedStructsBytesBooleansAndStrings) {
  juggler::image_array_t a{};
  a.header.seq = 3;
  a.header.utime = 77;
  a.header.frame_name = "camera_left";
  a.num_images = 2;
  for (int k = 0; k < 2; ++k) {
    juggler::image_t im{};
    im.header.frame_name = "img" + std::to_string(k);
    im.width = 2;
    im.height = 2;
    im.row_stride = 2;
    im.size = 4;
    im.data = {1, 2, 250, static_cast<uint8_t>(k)};
    im.bigendian = k == 1;
    im.pixel_format = juggler::image_t::PIXEL_FORMAT_DEPTH;
    im.channel_type = juggler::image_t::CHANNEL_TYPE_INVALID;
    a.images.push_back(im);
  }
  const json j = decode(a);
  EXPECT_EQ(j["header"]["frame_name"], "camera_left");
  EXPECT_EQ(j["images"][1]["header"]["frame_name"], "img1");
  EXPECT_EQ(j["images"][0]["data"][2].get<int>(), 250);
  EXPECT_EQ(j["images"][1]["bigendian"].get<bool>(), true);
  EXPECT_EQ(j["images"][0]["channel_type"].get<int>(), -1);

  juggler::sim_status_t st{};
  st.num_rejected = 2;
  st.rejected_channel = {"IIWA_COMMAND", "SIM_CONTROL"};
  st.rejected_count = {5, 1};
  st.last_rejection = "non-finite joint_torque[3]";
  const json js = decode(st);
  EXPECT_EQ(js["rejected_channel"][1], "SIM_CONTROL");
  EXPECT_EQ(js["rejected_count"][0].get<int64_t>(), 5);
  EXPECT_EQ(js["last_rejection"], st.last_rejection);
}

TEST(LcmDecode, PlanWithNestedTwoDimensionalArrays) {
  juggler::plan_t p{};
  p.plan_id = 12;
  p.num_segments = 1;
  juggler::spline_segment_t seg{};
  seg.degree = 1;
  seg.num_knots = 4;
  seg.knots = {0, 0, 1, 1};
  seg.num_control_points = 2;
  seg.control_points = {std::vector<double>(7, 0.5), std::vector<double>(7, -0.5)};
  p.segments.push_back(seg);
  p.num_events = 1;
  juggler::gripper_event_t ev{};
  ev.kind = juggler::gripper_event_t::KIND_CLOSE;
  ev.ball_id = 2;
  p.events.push_back(ev);
  const json j = decode(p);
  EXPECT_EQ(j["segments"][0]["control_points"][1][6].get<double>(), -0.5);
  EXPECT_EQ(j["events"][0]["ball_id"].get<int>(), 2);
}

TEST(LcmDecode, TruncatedUnknownAndLimitedArrays) {
  juggler::iiwa_status_t s{};
  s.num_joints = 7;
  s.joint_position_measured.assign(7, 1.0);
  s.joint_velocity_estimated.assign(7, 1.0);
  s.joint_position_commanded.assign(7, 1.0);
  s.joint_position_ipo.assign(7, 1.0);
  s.joint_torque_measured.assign(7, 1.0);
  s.joint_torque_commanded.assign(7, 1.0);
  s.joint_torque_external.assign(7, 1.0);
  auto buf = encode(s);
  try {
    decode_message(registry(), buf.data(), buf.size() - 3);
    FAIL() << "truncated message decoded";
  } catch (const DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("joint_torque_external[6]"), std::string::npos) << e.what();
  }
  buf.push_back(0);
  EXPECT_THROW(decode_message(registry(), buf.data(), buf.size()), DecodeError);
  buf[0] ^= 0xff;
  EXPECT_EQ(decode_message(registry(), buf.data(), buf.size()).type, nullptr);
  EXPECT_THROW(read_fingerprint(buf.data(), 7), DecodeError);

  buf = encode(s);
  DecodeOptions opt;
  opt.max_array = 2;
  const json j = decode_message(registry(), buf.data(), buf.size(), opt).value;
  ASSERT_EQ(j["joint_position_ipo"].size(), 3u);
  EXPECT_EQ(j["joint_position_ipo"][2], "... 5 more");
}

// The length check (what bus::decode_checked runs before the generated decoders) passes what the generated
// encoders write, for every type, and refuses counts and string lengths the bytes do not hold.
TEST(LcmCheck, PassesEveryEncodedTypeAndRefusesImpossibleLengths) {
  const LengthChecker check(registry());
  for_each_generated_type([&](auto msg, const char* name) {
    const auto buf = encode(msg);
    EXPECT_EQ(check.check(buf.data(), buf.size()), "") << name;
    if (buf.size() > 8) {
      EXPECT_NE(check.check(buf.data(), buf.size() - 1), "") << name << " truncated";
    }
  });
  juggler::sim_status_t st{};
  st.num_rejected = 2;
  st.rejected_channel = {"IIWA_COMMAND", "SIM_CONTROL"};
  st.rejected_count = {5, 1};
  st.last_rejection = "x";
  auto buf = encode(st);
  EXPECT_EQ(check.check(buf.data(), buf.size()), "");
  // num_rejected is at byte 8 + (8 + 1 + 1 + 8 * 6) = 66, the first channel's length at 70.
  for (const uint32_t bad : {0x80000000u, 0x7FFFFFFFu, 0u}) {
    auto b = buf;
    for (int i = 0; i < 4; ++i) b[70 + i] = static_cast<uint8_t>(bad >> (24 - 8 * i));
    EXPECT_NE(check.check(b.data(), b.size()).find("rejected_channel"), std::string::npos) << bad;
    b = buf;
    for (int i = 0; i < 4; ++i) b[66 + i] = static_cast<uint8_t>(bad >> (24 - 8 * i));
    EXPECT_NE(check.check(b.data(), b.size()), "") << "num_rejected " << bad;
  }
  buf.push_back(0);
  EXPECT_NE(check.check(buf.data(), buf.size()).find("left over"), std::string::npos);
}

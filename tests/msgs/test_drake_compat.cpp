// Wire compatibility of the project's juggler::* types with Drake's drake::lcmt_* types: equal
// fingerprints, and bytes encoded by one decode with the other, field by field, in both directions.
#include <gtest/gtest.h>

#include <cstdint>
#include <drake/lcmt_header.hpp>
#include <drake/lcmt_iiwa_command.hpp>
#include <drake/lcmt_iiwa_status.hpp>
#include <drake/lcmt_image.hpp>
#include <drake/lcmt_image_array.hpp>
#include <drake/lcmt_schunk_wsg_command.hpp>
#include <drake/lcmt_schunk_wsg_status.hpp>
#include <juggler/header_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/image_array_t.hpp>
#include <juggler/image_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <vector>

namespace {

//! Encodes `from` and decodes the bytes as `To`; fails the test if either step fails or sizes differ.
template <typename To, typename From>
To transcode(const From& from) {
  std::vector<uint8_t> buf(from.getEncodedSize());
  EXPECT_EQ(from.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  To to;
  EXPECT_EQ(to.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()))
      << "decode as " << To::getTypeName() << " failed";
  EXPECT_EQ(to.getEncodedSize(), from.getEncodedSize());
  return to;
}

std::vector<double> ramp(int n, double start, double step) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = start + step * i;
  return v;
}

template <typename A, typename B>
void expect_same_status(const A& a, const B& b) {
  EXPECT_EQ(a.utime, b.utime);
  EXPECT_EQ(a.num_joints, b.num_joints);
  EXPECT_EQ(a.joint_position_measured, b.joint_position_measured);
  EXPECT_EQ(a.joint_velocity_estimated, b.joint_velocity_estimated);
  EXPECT_EQ(a.joint_position_commanded, b.joint_position_commanded);
  EXPECT_EQ(a.joint_position_ipo, b.joint_position_ipo);
  EXPECT_EQ(a.joint_torque_measured, b.joint_torque_measured);
  EXPECT_EQ(a.joint_torque_commanded, b.joint_torque_commanded);
  EXPECT_EQ(a.joint_torque_external, b.joint_torque_external);
}

template <typename A, typename B>
void expect_same_header(const A& a, const B& b) {
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.utime, b.utime);
  EXPECT_EQ(a.frame_name, b.frame_name);
}

template <typename A, typename B>
void expect_same_image(const A& a, const B& b) {
  expect_same_header(a.header, b.header);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.row_stride, b.row_stride);
  EXPECT_EQ(a.size, b.size);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.bigendian, b.bigendian);
  EXPECT_EQ(a.pixel_format, b.pixel_format);
  EXPECT_EQ(a.channel_type, b.channel_type);
  EXPECT_EQ(a.compression_method, b.compression_method);
}

template <typename Image, typename Header>
Image make_image(int seq, int8_t pixel_format) {
  Image im;
  im.header.seq = seq;
  im.header.utime = 1000 + seq;
  im.header.frame_name = "camera_" + std::to_string(seq);
  im.width = 4;
  im.height = 3;
  im.row_stride = 8;
  im.size = 24;
  im.data.resize(24);
  for (int i = 0; i < 24; ++i) im.data[i] = static_cast<uint8_t>(7 * i + seq);
  im.bigendian = false;
  im.pixel_format = pixel_format;
  im.channel_type = 3;
  im.compression_method = 0;
  return im;
}

}  // namespace

TEST(DrakeCompat, FingerprintsAreEqual) {
  EXPECT_EQ(juggler::iiwa_status_t::getHash(), drake::lcmt_iiwa_status::getHash());
  EXPECT_EQ(juggler::iiwa_command_t::getHash(), drake::lcmt_iiwa_command::getHash());
  EXPECT_EQ(juggler::schunk_wsg_status_t::getHash(), drake::lcmt_schunk_wsg_status::getHash());
  EXPECT_EQ(juggler::schunk_wsg_command_t::getHash(), drake::lcmt_schunk_wsg_command::getHash());
  EXPECT_EQ(juggler::header_t::getHash(), drake::lcmt_header::getHash());
  EXPECT_EQ(juggler::image_t::getHash(), drake::lcmt_image::getHash());
  EXPECT_EQ(juggler::image_array_t::getHash(), drake::lcmt_image_array::getHash());
  // Different types must not collide (guards against a test that compares a hash with itself).
  EXPECT_NE(juggler::schunk_wsg_status_t::getHash(), drake::lcmt_schunk_wsg_command::getHash());
}

TEST(DrakeCompat, IiwaStatusBothWays) {
  juggler::iiwa_status_t j;
  j.utime = 123456789;
  j.num_joints = 7;
  j.joint_position_measured = ramp(7, 0.1, 0.1);
  j.joint_velocity_estimated = ramp(7, -1.0, 0.3);
  j.joint_position_commanded = ramp(7, 0.11, 0.1);
  j.joint_position_ipo = ramp(7, 0.12, 0.1);
  j.joint_torque_measured = ramp(7, -20.0, 5.5);
  j.joint_torque_commanded = ramp(7, -19.0, 5.5);
  j.joint_torque_external = ramp(7, 0.5, -0.25);
  const auto d = transcode<drake::lcmt_iiwa_status>(j);
  expect_same_status(j, d);
  expect_same_status(d, transcode<juggler::iiwa_status_t>(d));
}

TEST(DrakeCompat, IiwaCommandBothWays) {
  drake::lcmt_iiwa_command d;
  d.utime = 42;
  d.num_joints = 7;
  d.joint_position = ramp(7, -0.5, 0.2);
  d.num_torques = 7;
  d.joint_torque = ramp(7, 3.0, -1.0);
  const auto j = transcode<juggler::iiwa_command_t>(d);
  EXPECT_EQ(j.utime, d.utime);
  EXPECT_EQ(j.num_joints, d.num_joints);
  EXPECT_EQ(j.joint_position, d.joint_position);
  EXPECT_EQ(j.num_torques, d.num_torques);
  EXPECT_EQ(j.joint_torque, d.joint_torque);
  // Position-only command: num_torques = 0.
  juggler::iiwa_command_t p = j;
  p.num_torques = 0;
  p.joint_torque.clear();
  const auto dp = transcode<drake::lcmt_iiwa_command>(p);
  EXPECT_EQ(dp.num_torques, 0);
  EXPECT_TRUE(dp.joint_torque.empty());
  EXPECT_EQ(dp.joint_position, p.joint_position);
}

TEST(DrakeCompat, WsgStatusAndCommandBothWays) {
  juggler::schunk_wsg_status_t s;
  s.utime = 77;
  s.actual_position_mm = 41.5;
  s.actual_force = 12.25;
  s.actual_speed_mm_per_s = -100.0;
  const auto ds = transcode<drake::lcmt_schunk_wsg_status>(s);
  EXPECT_EQ(ds.utime, s.utime);
  EXPECT_EQ(ds.actual_position_mm, s.actual_position_mm);
  EXPECT_EQ(ds.actual_force, s.actual_force);
  EXPECT_EQ(ds.actual_speed_mm_per_s, s.actual_speed_mm_per_s);

  drake::lcmt_schunk_wsg_command dc;
  dc.utime = 78;
  dc.target_position_mm = 110.0;
  dc.force = 40.0;
  const auto c = transcode<juggler::schunk_wsg_command_t>(dc);
  EXPECT_EQ(c.utime, dc.utime);
  EXPECT_EQ(c.target_position_mm, dc.target_position_mm);
  EXPECT_EQ(c.force, dc.force);
}

TEST(DrakeCompat, HeaderImageAndImageArrayBothWays) {
  juggler::header_t h;
  h.seq = 5;
  h.utime = 99;
  h.frame_name = "world";
  expect_same_header(h, transcode<drake::lcmt_header>(h));

  const auto im = make_image<juggler::image_t, juggler::header_t>(3, 5);
  expect_same_image(im, transcode<drake::lcmt_image>(im));

  drake::lcmt_image_array arr;
  arr.header.seq = 9;
  arr.header.utime = 1234;
  arr.header.frame_name = "camera_top";
  arr.num_images = 3;
  arr.images = {make_image<drake::lcmt_image, drake::lcmt_header>(0, 5),
                make_image<drake::lcmt_image, drake::lcmt_header>(1, 6),
                make_image<drake::lcmt_image, drake::lcmt_header>(2, 1)};
  const auto ja = transcode<juggler::image_array_t>(arr);
  expect_same_header(ja.header, arr.header);
  ASSERT_EQ(ja.num_images, 3);
  ASSERT_EQ(ja.images.size(), 3u);
  for (int i = 0; i < 3; ++i) expect_same_image(ja.images[i], arr.images[i]);
  const auto back = transcode<drake::lcmt_image_array>(ja);
  for (int i = 0; i < 3; ++i) expect_same_image(back.images[i], arr.images[i]);
}

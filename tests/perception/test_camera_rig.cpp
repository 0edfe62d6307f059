// The simulated depth cameras: labels, depth against the scene's geometry, formats, noise, timing.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/cameras/camera_rig.hpp"
#include "sim/cameras/image_translate.hpp"
#include "sim/cameras/test_scene.hpp"

using namespace juggler::sim;

namespace {

struct Scene {
  explicit Scene(CameraRigConfig cfg, const TestSceneOptions& opt = {}) {
    if (cfg.cameras.empty()) cfg.cameras = default_cameras();
    m = load_model_from_string(test_scene_xml(cfg.cameras, opt));
    d = mj_makeData(m);
    rig = std::make_unique<CameraRig>(m, cfg);
  }
  ~Scene() {
    rig.reset();
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::unique_ptr<CameraRig> rig;
};

Eigen::Vector3d back_project(const Intrinsics& k, const Eigen::Isometry3d& t, int u, int v, double z) {
  return t * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
}

}  // namespace

TEST(CameraRig, BallPixelsLieOnTheBallAndFloorOnTheFloor) {
  CameraRigConfig cfg;
  cfg.depth_format = DepthFormat::kFloat32M;
  Scene s(cfg);
  const Eigen::Vector3d c0(0.4, 0.0, 1.1), c1(0.5, 0.2, 0.9), c2(0.3, -0.25, 1.3);
  set_ball_state(s.m, s.d, 0, c0);
  set_ball_state(s.m, s.d, 1, c1);
  set_ball_state(s.m, s.d, 2, c2);
  set_gripper_pos(s.m, s.d, {0.4, 0.0, 0.6});
  mj_forward(s.m, s.d);
  std::vector<CameraImages> imgs;
  s.rig->render(s.d, 12345, imgs);
  ASSERT_EQ(imgs.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& im = imgs[i];
    EXPECT_EQ(im.utime, 12345);
    const Intrinsics k = s.rig->intrinsics(i);
    const Eigen::Isometry3d t = s.rig->world_from_camera(s.d, i);
    int balls = 0, robot = 0, floor = 0;
    double worst_ball = 0, worst_floor = 0;
    for (int v = 0; v < im.height; ++v)
      for (int u = 0; u < im.width; ++u) {
        const int idx = v * im.width + u;
        const double z = im.depth_m[idx];
        if (z <= 0) continue;
        const Eigen::Vector3d p = back_project(k, t, u, v, z);
        if (im.label[idx] == kLabelBall) {
          ++balls;
          double e = 1e9;
          for (const auto& c : {c0, c1, c2}) e = std::min(e, std::abs((p - c).norm() - 0.02));
          worst_ball = std::max(worst_ball, e);
        } else if (im.label[idx] == kLabelRobot) {
          ++robot;
        } else if (p.z() < 0.01 && v % 7 == 0) {
          ++floor;
          worst_floor = std::max(worst_floor, std::abs(p.z()));
        }
      }
    EXPECT_GT(balls, 30) << im.name;  // three balls of several pixels each
    EXPECT_GT(robot, 30) << im.name;
    EXPECT_GT(floor, 100) << im.name;
    EXPECT_LT(worst_ball, 1.5e-3) << im.name;  // tessellation and pixel-centre sampling
    EXPECT_LT(worst_floor, 2e-3) << im.name;
  }
}

TEST(CameraRig, ConfigPoseMatchesTheModelCamera) {
  CameraRigConfig cfg;
  Scene s(cfg);
  mj_forward(s.m, s.d);
  for (int i = 0; i < 3; ++i) {
    const CameraConfig c = default_cameras()[i];
    const Eigen::Isometry3d t = s.rig->world_from_camera(s.d, i);
    EXPECT_LT((t.translation() - c.pos).norm(), 1e-6);
    const Eigen::Vector3d axis = t.linear().col(2);
    EXPECT_LT((axis - (c.lookat - c.pos).normalized()).norm(), 1e-6);
    EXPECT_LT(t.linear().col(1).z(), 0.0);  // image rows go down in the world
  }
}

TEST(CameraRig, Uint16DepthAndImageArrayPacking) {
  CameraRigConfig cfg;
  cfg.rgb = true;
  Scene s(cfg);
  set_ball_state(s.m, s.d, 0, {0.4, 0.0, 1.1});
  mj_forward(s.m, s.d);
  std::vector<CameraImages> imgs;
  s.rig->render(s.d, 777, imgs);
  const auto arr = to_image_array(imgs[0], 5);
  ASSERT_EQ(arr.num_images, 3);
  EXPECT_EQ(arr.header.utime, 777);
  EXPECT_EQ(arr.header.frame_name, "front");
  EXPECT_EQ(arr.images[0].pixel_format, juggler::image_t::PIXEL_FORMAT_DEPTH);
  EXPECT_EQ(arr.images[0].channel_type, juggler::image_t::CHANNEL_TYPE_UINT16);
  EXPECT_EQ(arr.images[0].size, 320 * 240 * 2);
  EXPECT_EQ(arr.images[0].row_stride, 640);
  EXPECT_EQ(arr.images[1].pixel_format, juggler::image_t::PIXEL_FORMAT_LABEL);
  EXPECT_EQ(arr.images[1].channel_type, juggler::image_t::CHANNEL_TYPE_INT16);
  EXPECT_EQ(arr.images[2].pixel_format, juggler::image_t::PIXEL_FORMAT_RGB);
  EXPECT_EQ(arr.images[2].size, 320 * 240 * 3);
  // The ball's pixels are orange in the RGB image (red high, blue low).
  int orange = 0;
  for (int k = 0; k < 320 * 240; ++k)
    if (imgs[0].label[k] == kLabelBall && imgs[0].rgb[3 * k] > 150 && imgs[0].rgb[3 * k + 2] < 80) ++orange;
  EXPECT_GT(orange, 5);
  // Depth at the image centre (the ball at the look-at point) is about the camera distance minus the radius.
  const std::vector<CameraConfig> cameras = default_cameras();
  const CameraConfig& c = cameras[0];
  const double expect_mm = ((c.lookat - c.pos).norm() - 0.02) * 1000;
  const std::uint16_t centre = imgs[0].depth_mm[120 * 320 + 160];
  EXPECT_NEAR(centre, expect_mm, 3.0);
}

TEST(CameraRig, NoiseIsSeededAndGrowsWithDepth) {
  CameraRigConfig cfg;
  cfg.depth_format = DepthFormat::kFloat32M;
  cfg.noise.enabled = true;
  std::vector<CameraImages> a, b, truth;
  {
    Scene s(cfg);
    mj_forward(s.m, s.d);
    s.rig->render(s.d, 0, a);
  }
  {
    Scene s(cfg);
    mj_forward(s.m, s.d);
    s.rig->render(s.d, 0, b);
  }
  cfg.noise.enabled = false;
  {
    Scene s(cfg);
    mj_forward(s.m, s.d);
    s.rig->render(s.d, 0, truth);
  }
  EXPECT_EQ(a[0].depth_m, b[0].depth_m);  // same seed, same images
  double near_sq = 0, far_sq = 0;
  int near_n = 0, far_n = 0, missing = 0, valid = 0;
  for (std::size_t k = 0; k < truth[0].depth_m.size(); ++k) {
    const double zt = truth[0].depth_m[k], zn = a[0].depth_m[k];
    if (zt <= 0) continue;
    ++valid;
    if (zn <= 0) {
      ++missing;
      continue;
    }
    const double e = zn - zt;
    if (zt < 2.2) {
      near_sq += e * e;
      ++near_n;
    }
    if (zt > 3.0) {
      far_sq += e * e;
      ++far_n;
    }
  }
  ASSERT_GT(near_n, 100);
  ASSERT_GT(far_n, 100);
  const double near_rms = std::sqrt(near_sq / near_n), far_rms = std::sqrt(far_sq / far_n);
  EXPECT_GT(far_rms, 1.5 * near_rms);
  EXPECT_GT(near_rms, 0.002 * 1.0 * 1.0);
  EXPECT_GT(missing, 0.003 * valid);
  EXPECT_LT(missing, 0.3 * valid);
}

TEST(CameraRig, RateAndErrors) {
  CameraRigConfig cfg;
  cfg.rate_hz = 60;
  Scene s(cfg);
  int frames = 0;
  for (std::int64_t t = 0; t < 1000000; t += 1000) frames += s.rig->due(t) ? 1 : 0;
  EXPECT_EQ(frames, 60);
  CameraRigConfig bad;
  bad.cameras = default_cameras();
  bad.cameras[1].name = "nosuch";
  EXPECT_THROW(CameraRig(s.m, bad), std::runtime_error);
  bad.cameras = default_cameras();
  bad.cameras[0].width = 1280;
  EXPECT_THROW(CameraRig(s.m, bad), std::runtime_error);
}

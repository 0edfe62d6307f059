// Perception on images rendered by the simulator's cameras: back-projection against the scene's geometry,
// colour segmentation, bad images, and balls thrown through the view tracked within the error bounds.
#include <gtest/gtest.h>

#include <cmath>

#include "daemon/perception/translate.hpp"
#include "sim/cameras/camera_rig.hpp"
#include "sim/cameras/image_translate.hpp"
#include "sim/cameras/test_scene.hpp"
#include "tools/perception_bench/ballistic_run.hpp"

using namespace juggler;
using namespace juggler::perception;

namespace {

ConfigNode config_root() { return ConfigNode::load_file(config_dir() + "/perception.yaml"); }

struct Rendered {
  sim::CameraRigConfig rig;
  PerceptionConfig pc;
  std::vector<sim::CameraImages> imgs;
  std::vector<Eigen::Vector3d> balls{{0.4, 0.0, 1.1}, {0.55, 0.15, 0.9}, {0.25, -0.2, 1.3}};
  std::vector<Eigen::Isometry3d> sim_poses;

  explicit Rendered(bool rgb, bool noise = false) {
    const ConfigNode root = config_root();
    rig = sim::load_camera_rig_config(root["cameras"]);
    rig.rgb = rgb;
    rig.noise.enabled = noise;
    pc = load_perception_config(root);
    mjModel* m = sim::load_model_from_string(sim::test_scene_xml(rig.cameras));
    mjData* d = mj_makeData(m);
    for (int i = 0; i < 3; ++i) sim::set_ball_state(m, d, i, balls[i]);
    sim::set_gripper_pos(m, d, {0.4, 0.0, 0.6});
    mj_forward(m, d);
    {
      sim::CameraRig r(m, rig);
      r.render(d, 1000, imgs);
      for (int i = 0; i < r.num_cameras(); ++i) sim_poses.push_back(r.world_from_camera(d, i));
    }
    mj_deleteData(d);
    mj_deleteModel(m);
  }

  DecodedFrame decoded(int i) const {
    DecodedFrame f;
    std::string err;
    EXPECT_TRUE(decode_image_array(sim::to_image_array(imgs[i], 1), i, pc.cameras[i], f, err)) << err;
    return f;
  }
};

}  // namespace

TEST(PerceptionRender, BackProjectionMatchesTheRenderedGeometry) {
  Rendered r(false);
  ASSERT_EQ(r.pc.cameras.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    // Extrinsics from the config agree with the simulator's camera pose.
    const auto& cam = r.pc.cameras[i];
    EXPECT_LT((cam.world_from_camera.translation() - r.sim_poses[i].translation()).norm(), 1e-6);
    EXPECT_LT((cam.world_from_camera.linear() - r.sim_poses[i].linear()).norm(), 1e-6);
    const DecodedFrame f = r.decoded(i);
    const Pipeline pipe(r.pc);
    const Points pts = frame_points(CameraFrame{i, f.utime, f.depth_m, pipe.mask(f)}, cam, 5.0);
    ASSERT_GT(pts.size(), 30u);
    double worst = 0;
    for (const auto& p : pts) {
      double e = 1e9;
      for (const auto& c : r.balls) e = std::min(e, std::abs((p - c).norm() - 0.02));
      worst = std::max(worst, e);
    }
    EXPECT_LT(worst, 2.0e-3) << cam.name;  // uint16 mm depth + tessellation
  }
}

TEST(PerceptionRender, DetectsThreeBallsByLabelAndByColour) {
  Rendered r(true);
  for (auto seg : {Segmentation::kLabel, Segmentation::kColor}) {
    PerceptionConfig pc = r.pc;
    pc.segmentation = seg;
    Pipeline pipe(pc);
    FrameSet set{1000, {r.decoded(0), r.decoded(1), r.decoded(2)}};
    const PipelineResult res = pipe.process(set);
    ASSERT_EQ(res.detections.size(), 3u) << (seg == Segmentation::kLabel ? "label" : "color");
    for (const auto& c : r.balls) {
      double best = 1;
      for (const auto& d : res.detections) best = std::min(best, (d.center - c).norm());
      EXPECT_LT(best, 0.002);
    }
  }
}

TEST(PerceptionRender, GripperPointsAreRemovedInColourMode) {
  Rendered r(true);
  PerceptionConfig pc = r.pc;
  pc.segmentation = Segmentation::kColor;
  pc.hsv = HsvThresholds{0, 180, 0, 255, 0, 255};  // everything matches: the box and floor would be "balls"
  Pipeline pipe(pc);
  FrameSet set{1000, {r.decoded(0)}};
  // Exclude everything but a 6 cm box around ball 0: only ball 0 is found.
  std::vector<ExclusionBox> boxes;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      ExclusionBox b;
      Eigen::Vector3d c = r.balls[0];
      c[axis] += side * (0.03 + 50);
      b.world_from_box = Eigen::Translation3d(c);
      b.half_size_m = Eigen::Vector3d::Constant(50);
      boxes.push_back(b);
    }
  const PipelineResult res = pipe.process(set, boxes);
  ASSERT_EQ(res.detections.size(), 1u);
  EXPECT_LT((res.detections[0].center - r.balls[0]).norm(), 0.003);
  EXPECT_GT(res.timing.removed, 1000);
}

TEST(PerceptionRender, BadImagesAreRejectedWithAReason) {
  Rendered r(false);
  const auto good = sim::to_image_array(r.imgs[0], 1);
  DecodedFrame f;
  std::string err;
  ASSERT_TRUE(decode_image_array(good, 0, r.pc.cameras[0], f, err));
  auto empty = good;
  empty.images.clear();
  empty.num_images = 0;
  EXPECT_FALSE(decode_image_array(empty, 0, r.pc.cameras[0], f, err));
  EXPECT_NE(err.find("empty"), std::string::npos);
  auto truncated = good;
  truncated.images[0].data.resize(1000);
  EXPECT_FALSE(decode_image_array(truncated, 0, r.pc.cameras[0], f, err));
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  auto wrong_size = good;
  wrong_size.images[1].width = 160;
  EXPECT_FALSE(decode_image_array(wrong_size, 0, r.pc.cameras[0], f, err));
  EXPECT_NE(err.find("160x240"), std::string::npos) << err;
  EXPECT_FALSE(decode_image_array(good, 1, r.pc.cameras[1], f, err));  // front's images on left's channel
  EXPECT_NE(err.find("frame_name"), std::string::npos) << err;
  auto no_depth = good;
  no_depth.images.erase(no_depth.images.begin());
  no_depth.num_images = 1;
  EXPECT_FALSE(decode_image_array(no_depth, 0, r.pc.cameras[0], f, err));
  EXPECT_NE(err.find("no depth"), std::string::npos) << err;
}

TEST(PerceptionRender, ThrownBallsAreTrackedWithinTheBounds) {
  const ConfigNode root = config_root();
  const auto rig = sim::load_camera_rig_config(root["cameras"]);
  const auto pc = load_perception_config(root);
  for (bool noise : {false, true}) {
    RunOptions opt;
    opt.noise = noise;
    opt.volleys = 1;
    const RunResult res = run_ballistic(rig, pc, opt);
    SCOPED_TRACE(noise ? "default noise" : "no noise");
    EXPECT_GT(res.samples, 100);
    EXPECT_EQ(res.missed, 0);
    EXPECT_LT(res.position_rms_m, noise ? 0.005 : 0.002);
    EXPECT_LT(res.velocity_rms_mps, noise ? 0.15 : 0.05);
    EXPECT_EQ(res.identity_swaps, 0);
  }
}

// The viewer's MuJoCo scene without a GL context: the model posed where the messages say (links where KDL
// puts them, balls at their centres, absent balls out of sight), overlays added as decor geoms, and the
// projection of world points into the view camera that the screenshot test relies on.
#include <gtest/gtest.h>

#include "daemon/common/robot_kdl.hpp"
#include "tests/view/view_messages.hpp"
#include "tools/view/scene.hpp"

using namespace juggler;
using namespace juggler::view;
using namespace viewtest;

namespace {

// A model with `balls` balls, an abstract scene of it and the default camera, the model posed from `state`
// and the scene updated with `prims`.
struct Posed {
  SceneModel model;
  mjvScene scn;
  mjvOption opt;
  mjvCamera cam;
  explicit Posed(int balls) : model(robot(), balls) {
    mjv_defaultScene(&scn);
    mjv_defaultOption(&opt);
    mjv_makeScene(model.model(), &scn, 3000);
    default_camera(&cam);
  }
  ~Posed() { mjv_freeScene(&scn); }
  int update(const ViewState& state = {}, const std::vector<Primitive>& prims = {}) {
    model.apply(state);
    return model.update(&scn, &cam, &opt, prims);
  }
};

}  // namespace

TEST(Scene, TheModelIsPosedWhereTheMessagesSay) {
  SceneModel scene(robot(), 4);
  StateFeed f;
  JointVector q;
  q << 0.3, 0.6, -0.2, -1.4, 0.4, 0.9, -0.5;
  ASSERT_TRUE(feed(f, "IIWA_STATUS", status(1'000'000, q)));
  ASSERT_TRUE(feed(f, "SCHUNK_WSG_STATUS", wsg(1'000'000, 60)));
  ASSERT_TRUE(feed(f, "BALL_TRUTH", truth(1'000'000, {{1, {0.4, -0.2, 1.3}, {0, 0, 1}}})));
  scene.apply(f.state());
  RobotKinematics kin(robot());
  std::vector<Eigen::Isometry3d> frames(kNumJoints + 1);
  kin.link_poses(q, frames);
  const mjData* d = scene.data();
  for (int j = 0; j < kNumJoints; ++j) {
    const int body = scene.index().arm_body[static_cast<size_t>(j)];
    const Eigen::Vector3d p(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
    EXPECT_LT((p - frames[static_cast<size_t>(j)].translation()).norm(), 1e-9) << "link " << j + 1;
  }
  EXPECT_NEAR(d->qpos[scene.index().finger_qpos[0]], 0.030, 1e-12);
  const int b1 = scene.index().ball_body[1], b0 = scene.index().ball_body[0];
  EXPECT_NEAR(d->xpos[3 * b1 + 2], 1.3, 1e-12);
  EXPECT_NEAR(d->xpos[3 * b1], 0.4, 1e-12);
  EXPECT_LT(d->xpos[3 * b0 + 2], -10) << "a ball the messages do not name is out of sight";
}

TEST(Scene, OverlaysAreAddedAfterTheModelsGeoms) {
  Posed s(2);
  EXPECT_EQ(s.update(), 0);
  const int model_geoms = s.scn.ngeom;
  std::vector<Primitive> prims;
  prims.push_back({Primitive::Shape::kSphere, {1, 2, 3}, {1, 2, 3}, 0.05, colors::kCatch});
  prims.push_back({Primitive::Shape::kSegment, {0, 0, 1}, {0, 0, 2}, 0.01, colors::kPathAhead});
  EXPECT_EQ(s.update({}, prims), 0);
  ASSERT_EQ(s.scn.ngeom, model_geoms + 2);
  const mjvGeom& sphere = s.scn.geoms[model_geoms];
  EXPECT_EQ(sphere.type, mjGEOM_SPHERE);
  EXPECT_FLOAT_EQ(sphere.pos[2], 3.0f);
  EXPECT_FLOAT_EQ(sphere.size[0], 0.05f);
  const mjvGeom& seg = s.scn.geoms[model_geoms + 1];
  EXPECT_EQ(seg.type, mjGEOM_CAPSULE);
  EXPECT_FLOAT_EQ(seg.pos[2], 1.5f);
  EXPECT_FLOAT_EQ(seg.rgba[2], colors::kPathAhead[2]);
  // a full scene drops what does not fit and says how many
  std::vector<Primitive> many(5000, prims[0]);
  EXPECT_GT(s.update({}, many), 0);
  EXPECT_EQ(s.scn.ngeom, s.scn.maxgeom);
}

TEST(Scene, WorldPointsProjectIntoTheViewCamera) {
  Posed s(1);
  s.update();
  const mjvCamera& cam = s.cam;
  const mjvGLCamera gl = view_camera(s.scn);
  double col = 0, row = 0;
  // the point looked at is the centre of the view
  ASSERT_TRUE(project_to_pixel(gl, 800, 600, Eigen::Vector3d(cam.lookat[0], cam.lookat[1], cam.lookat[2]),
                               &col, &row));
  EXPECT_NEAR(col, 400, 1e-3);
  EXPECT_NEAR(row, 300, 1e-3);
  // world up is up on screen, and a point behind the camera is not projected
  ASSERT_TRUE(project_to_pixel(
      gl, 800, 600, Eigen::Vector3d(cam.lookat[0], cam.lookat[1], cam.lookat[2] + 0.3), &col, &row));
  EXPECT_LT(row, 300);
  const Eigen::Vector3d eye(gl.pos[0], gl.pos[1], gl.pos[2]),
      fwd(gl.forward[0], gl.forward[1], gl.forward[2]);
  EXPECT_FALSE(project_to_pixel(gl, 800, 600, eye - fwd, &col, &row));
}

TEST(Scene, AFittedCameraKeepsThePointsInView) {
  Posed s(1);
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {0.8, 0.3, 1.6}, {0.6, -0.5, 0.2}, {0.2, 0.2, 2.4}};
  for (double aspect : {4.0 / 3.0, 16.0 / 9.0}) {
    default_camera(&s.cam);
    fit_camera(&s.cam, pts, aspect, s.model.model()->vis.global.fovy, 0.1);
    s.update();
    const int h = 600, w = static_cast<int>(aspect * h);
    double worst = 0;
    for (const auto& p : pts) {
      double col = 0, row = 0;
      ASSERT_TRUE(project_to_pixel(view_camera(s.scn), w, h, p, &col, &row));
      EXPECT_GE(col, 0.05 * w);
      EXPECT_LE(col, 0.95 * w);
      EXPECT_GE(row, 0.05 * h);
      EXPECT_LE(row, 0.95 * h);
      worst = std::max({worst, std::abs(col - w / 2.0) / w, std::abs(row - h / 2.0) / h});
    }
    EXPECT_GT(worst, 0.3) << "fitted, not merely far away";
  }
}

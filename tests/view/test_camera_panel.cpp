// The camera panel: frames of a ball seen by the rig's three cameras (depth and labels made exactly for a
// sphere) go through perception's own pipeline; the fitted sphere is where the ball is, its track's id is the
// BALL_STATE track beside it, and the panel shows the segmented pixels and the circle where the ball
// projects.
#include <gtest/gtest.h>

#include <cmath>

#include "tools/view/camera_panel.hpp"

using namespace juggler;
using namespace juggler::view;

namespace {

// What camera `cam` sees of a ball of radius r at c in front of a wall 4 m away: depth [m] and labels.
perception::DecodedFrame frame_of_ball(const perception::CameraModel& cam, int index,
                                       const Eigen::Vector3d& c, double r, std::int64_t utime) {
  perception::DecodedFrame f;
  f.camera = index;
  f.utime = utime;
  f.depth_m = cv::Mat(cam.height, cam.width, CV_32FC1, cv::Scalar(4.0f));
  f.label = cv::Mat(cam.height, cam.width, CV_16SC1, cv::Scalar(0));
  const Eigen::Vector3d cc = cam.world_from_camera.inverse() * c;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d k((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
      const double b = k.dot(cc), a = k.squaredNorm(), disc = b * b - a * (cc.squaredNorm() - r * r);
      if (disc < 0) continue;
      f.depth_m.at<float>(v, u) = static_cast<float>((b - std::sqrt(disc)) / a);
      f.label.at<std::int16_t>(v, u) = 2;
    }
  return f;
}

}  // namespace

TEST(CameraPanel, FitsTheBallWithPerceptionsPipelineAndDrawsItWithItsTrack) {
  CameraPanel panel = CameraPanel::from_file(std::string(JUGGLER_SOURCE_DIR) + "/configs/perception.yaml");
  ASSERT_EQ(panel.cameras().size(), 3u);
  const Eigen::Vector3d ball(0.45, 0.05, 1.15);
  ViewState s;
  for (size_t i = 0; i < panel.cameras().size(); ++i) {
    const auto& cam = panel.cameras()[i];
    s.cameras[cam.name] = frame_of_ball(cam, static_cast<int>(i), ball, 0.02, 1'000'000);
  }
  s.estimates.utime = 1'000'000;
  s.estimates.balls.push_back(BallView{9, ball + Eigen::Vector3d(0.3, 0, 0)});  // another ball, farther away
  s.estimates.balls.push_back(BallView{5, ball + Eigen::Vector3d(0.01, 0, 0)});
  const cv::Mat img = panel.compose(s, 320, 240);
  ASSERT_EQ(img.cols, 3 * 320);
  ASSERT_EQ(img.rows, 3 * 240);
  ASSERT_EQ(panel.detections().size(), 1u);
  EXPECT_LT((panel.detections()[0].center - ball).norm(), 0.003);
  EXPECT_EQ(panel.detections()[0].num_cameras, 3);
  EXPECT_EQ(nearest_track(s.estimates, panel.detections()[0].center), 5);
  EXPECT_EQ(nearest_track(s.estimates, ball + Eigen::Vector3d(0, 0, 1)), -1);
  for (size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d uvz = panel.cameras()[i].project(ball);
    const int row = static_cast<int>(i) * 240 + static_cast<int>(uvz.y()), col = static_cast<int>(uvz.x());
    // the colour tile (no colour image here): the ball's pixels tinted magenta
    const cv::Vec3b& centre = img.at<cv::Vec3b>(row, col);
    EXPECT_GT(centre[0], 120) << "camera " << i;
    EXPECT_GT(centre[2], 120) << "camera " << i;
    EXPECT_LT(centre[1], 60) << "camera " << i;
    // the circle of the fitted sphere, green, around it on each of the three tiles
    for (int k = 0; k < 3; ++k) {
      const int radius = static_cast<int>(panel.cameras()[i].fx * 0.02 / uvz.z());
      int green = 0;
      for (int dr = -radius - 4; dr <= radius + 4; ++dr)
        for (int dc = -radius - 4; dc <= radius + 4; ++dc) {
          const cv::Vec3b& p = img.at<cv::Vec3b>(row + dr, k * 320 + col + dc);
          green += p[1] > 200 && p[0] < 80 && p[2] < 80;
        }
      EXPECT_GT(green, 2 * radius) << "camera " << i << " tile " << k;
    }
  }
  // the same frames again: not fitted again, the same spheres
  const auto before = panel.detections()[0].center;
  panel.compose(s);
  EXPECT_EQ(panel.detections()[0].center, before);
  // a camera with no frame is said so, the others still shown
  s.cameras.erase("left");
  EXPECT_NO_THROW(panel.compose(s));
}

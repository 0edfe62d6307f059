// The gripper as perception sees it: exclusion boxes around the WSG, holding inferred from the opening.
#include <gtest/gtest.h>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/perception/gripper.hpp"

using namespace juggler;
using namespace juggler::perception;

TEST(Gripper, BoxesCoverTheFingersButNotTheHeldBall) {
  const RobotDescription robot = load_robot("iiwa7");
  RobotKinematics kin(robot);
  JointVector q;
  q << 0, 0.5, 0, -1.0, 0, 0.8, 0;
  const Eigen::Isometry3d grasp = kin.grasp_pose(q);
  const auto& g = robot.gripper;
  const double opening_mm = 40;  // closed on a 40 mm ball
  const auto boxes = gripper_boxes(g, grasp, opening_mm);
  ASSERT_EQ(boxes.size(), 3u);
  auto inside = [&](const Eigen::Vector3d& p) {
    for (const auto& b : boxes)
      if (b.contains(p)) return true;
    return false;
  };
  // Points of the held ball's surface facing outwards (away from the fingers) are kept.
  const Eigen::Vector3d c = grasp.translation();
  for (const Eigen::Vector3d& dir :
       {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 0, 1)})
    EXPECT_FALSE(inside(c + 0.019 * (grasp.linear() * dir)));
  // The finger pads (just outside the ball along the grasp frame's x) and the palm are removed.
  EXPECT_TRUE(inside(c + grasp.linear() * Eigen::Vector3d(0.025, 0, 0)));
  EXPECT_TRUE(inside(c + grasp.linear() * Eigen::Vector3d(-0.025, 0, 0)));
  const Eigen::Vector3d palm_flange(0, 0, g.body_half_size.z());  // palm centre in the flange frame
  EXPECT_TRUE(inside(grasp * (palm_flange - g.grasp_point)));
}

TEST(Gripper, HoldingOnlyWhenSqueezingAtTheBallsWidth) {
  const Eigen::Isometry3d pose = Eigen::Translation3d(0.4, 0, 1.0) * Eigen::Isometry3d::Identity();
  const Eigen::Matrix<double, 6, 1> still = Eigen::Matrix<double, 6, 1>::Zero();
  auto holding = [&](double opening_mm, double force_n) {
    return gripper_state(pose, still, opening_mm, force_n, 0.02, 8, 2).holding;
  };
  EXPECT_TRUE(holding(39.0, 15));
  EXPECT_FALSE(holding(110.0, 0));   // open
  EXPECT_FALSE(holding(2.0, 40));    // closed on nothing, target 0
  EXPECT_FALSE(holding(34.0, 0));    // closed on nothing at a target near the ball's width: no grip force
  EXPECT_FALSE(holding(44.0, 0.1));  // closing, passing the ball's width
  // drake-schunk-driver: the force negated unless the fingers open, so a ball held still reads negative
  EXPECT_TRUE(holding(39.0, -15));
  EXPECT_FALSE(holding(44.0, -0.1));
  EXPECT_EQ(gripper_state(pose, still, 40.0, 15, 0.02, 8, 2).grasp_point_m, pose.translation());
}

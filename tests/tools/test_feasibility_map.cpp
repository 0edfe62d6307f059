// The map of what a cell needs: its grid's fingers close in the times the rows name, its columns scale the
// profile's accelerations, one real cell is the envelope's, and the heat map colours what exists.
#include <gtest/gtest.h>

#include "daemon/planner/planner_config.hpp"
#include "tools/feasibility_map/feasibility_map.hpp"

using namespace juggler;
using namespace juggler::feasibility_map;

namespace {
planner::PlannerConfig config() {
  planner::PlannerConfig cfg;
  planner::load_planner_config(planner::default_planner_config(), &cfg, nullptr, "manufacturer");
  cfg.traj.nlopt_max_time_s = 0.5;
  return cfg;
}
}  // namespace

TEST(FeasibilityMap, TheRowsCloseTheCatchInTheirTimeAndTheLastIsTheWsg50) {
  const auto cfg = config();
  const Grid g = default_grid(load_robot("iiwa7"), cfg);
  ASSERT_EQ(g.grippers.size(), 5u);
  ASSERT_EQ(g.arms.size(), 5u);
  for (const auto& row : g.grippers) {
    planner::GripperTiming t = cfg.gripper;
    t.motion = motion_for_closing(cfg, row.closing_s);
    EXPECT_NEAR(t.close_window_s(), row.closing_s, 1e-9) << row.label;
  }
  planner::GripperTiming wsg = cfg.gripper;
  wsg.motion = load_robot("iiwa7").gripper.motion;
  EXPECT_NEAR(g.grippers.back().closing_s, wsg.close_window_s(), 1e-12);
  EXPECT_THROW(motion_for_closing(cfg, 0.001), std::invalid_argument);  // below the 2 ms latency
  const RobotDescription x2 = cell_robot("iiwa7", g.arms[1], g.grippers[0], cfg);
  EXPECT_EQ(x2.profile.acceleration_rad_s2, 2 * load_robot("iiwa7").profile.acceleration_rad_s2);
}

TEST(FeasibilityMap, ACellIsTheEnvelopeOfItsRobot) {
  const auto cfg = config();
  Grid g = default_grid(load_robot("iiwa7"), cfg);
  g.arms.resize(1);                                            // manufacturer
  g.grippers.erase(g.grippers.begin(), g.grippers.end() - 1);  // the WSG 50
  g.max_balls = 1;
  planner::EnvelopeOptions eo;
  eo.dwell_step_s = 0.05;
  const auto cells = compute_map("iiwa7", g, cfg, eo);
  ASSERT_EQ(cells.size(), 1u);
  planner::Planner pl(load_robot("iiwa7"), cfg);
  const auto e = planner::search_pattern(pl, 1, eo);
  EXPECT_EQ(cells[0].patterns.at(0).exists, e.exists);
  EXPECT_DOUBLE_EQ(cells[0].patterns.at(0).apex_m, e.apex_m);
}

TEST(FeasibilityMap, TheHeatMapColoursWhatExistsAndGreysWhatDoesNot) {
  Grid g;
  g.arms = {{"a", "manufacturer", 1}, {"b", "manufacturer", 2}};
  g.grippers = {{"5 ms", 0.005}};
  g.max_balls = 1;
  planner::EnvelopeEntry none, some;
  none.balls = some.balls = 1;
  some.exists = true;
  some.apex_m = 0.5;
  some.binding = "velocity joint 2";
  none.blocked_by = "catch: acceleration limit of joint 6";
  const cv::Mat img = draw_map("t", g, {{0, 0, {none}}, {1, 0, {some}}});
  // the cells' top-left corners (the layout's constants): grey, then the deepest colour (the map's highest)
  const cv::Vec3b& grey = img.at<cv::Vec3b>(60 + 70 + 3, 10 + 130 + 3);
  const cv::Vec3b& deep = img.at<cv::Vec3b>(60 + 70 + 3, 10 + 130 + 150 + 3);
  EXPECT_EQ(grey, cv::Vec3b(200, 200, 200));
  EXPECT_EQ(deep, cv::Vec3b(230, 80, 40));
  EXPECT_EQ(short_limit("catch: acceleration limit of joint 6"), "accel j6");
  EXPECT_EQ(short_limit("velocity joint 2"), "speed j2");
  EXPECT_EQ(short_limit("balls pass 39.6 mm apart in the air"), "spacing");
}

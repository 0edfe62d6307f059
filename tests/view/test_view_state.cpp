// The viewer's pure parts: messages to the shown state (decoded through the processes' translators, garbage
// counted and dropped), the plan spliced as the controller splices it, the overlays' geometry (the hand path
// is the grasp point along the plan, flights end at the catch height, margins), and log playback on the robot
// clock, and the keys and drags of the window.
#include <gtest/gtest.h>

#include <filesystem>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <set>

#include "daemon/controller/translate.hpp"
#include "tests/view/view_messages.hpp"
#include "tools/view/controls.hpp"
#include "tools/view/log_player.hpp"
#include "tools/view/overlays.hpp"

using namespace juggler;
using namespace juggler::view;
using namespace viewtest;

TEST(ViewState, ArmGripperAndBallsFromTheirChannels) {
  StateFeed f(GripperDriverConfig{7.0, 0});  // a driver that reports base separation: 7 mm more than the gap
  JointVector q;
  q << 0.1, -0.2, 0.3, -1.2, 0.5, 0.6, -0.7;
  EXPECT_TRUE(feed(f, "IIWA_STATUS", status(1'000'000, q)));
  EXPECT_TRUE(feed(f, "SCHUNK_WSG_STATUS", wsg(1'000'000, 57.0)));
  EXPECT_TRUE(
      feed(f, "BALL_TRUTH", truth(1'000'000, {{0, {0.5, 0.1, 1.2}, {0, 0, -1}}, {2, {1, 1, 0}, {0, 0, 0}}})));
  const ViewState& s = f.state();
  EXPECT_EQ(s.utime, 1'000'000);
  EXPECT_TRUE(s.has_arm);
  EXPECT_TRUE(s.q.isApprox(q));
  EXPECT_NEAR(s.tau[0], 1.0, 1e-12) << "Drake's negation undone";
  EXPECT_DOUBLE_EQ(s.gap_mm, 50.0);
  ASSERT_EQ(s.drawn_balls().balls.size(), 2u);
  EXPECT_EQ(s.drawn_balls().source, "truth");
  EXPECT_EQ(s.drawn_balls().balls[1].id, 2);
  EXPECT_TRUE(s.drawn_balls().balls[0].in_flight);
  // a channel of another name, or a message of another type on the channel, is not taken
  EXPECT_FALSE(feed(f, "IIWA_STATUS_OTHER", status(2'000'000, q)));
  EXPECT_FALSE(feed(f, "IIWA_STATUS", wsg(2'000'000, 10)));
  EXPECT_EQ(f.state().utime, 1'000'000);
  EXPECT_EQ(f.state().rejected, 1) << "a known channel of another type is said";
  EXPECT_NE(f.state().last_rejection.find("not a iiwa_status_t"), std::string::npos)
      << f.state().last_rejection;
}

TEST(ViewState, EstimatesAreDrawnWhenTheTruthIsStaleOrAbsent) {
  StateFeed f;
  JointVector q = JointVector::Zero();
  feed(f, "IIWA_STATUS", status(1'000'000, q));
  juggler::ball_state_t est = estimate(1'000'000, {{7, {0.3, 0, 1.5}, {0, 0, 2}}});
  EXPECT_TRUE(feed(f, "BALL_STATE", est));
  EXPECT_EQ(f.state().drawn_balls().source, "perception");
  EXPECT_EQ(f.state().drawn_balls().balls.at(0).id, 7);
  feed(f, "BALL_TRUTH", truth(1'000'000, {{0, {0.3, 0, 1.5}, {0, 0, 2}}}));
  EXPECT_EQ(f.state().drawn_balls().source, "truth");
  feed(f, "IIWA_STATUS", status(2'000'000, q));  // the truth is 1 s old now
  EXPECT_EQ(f.state().drawn_balls().source, "perception");
}

TEST(ViewState, GarbageIsCountedAndDropped) {
  StateFeed f;
  JointVector q = JointVector::Constant(0.2);
  auto bytes = encode(status(1'000'000, q));
  bytes.resize(bytes.size() - 9);  // truncated
  EXPECT_FALSE(f.take("IIWA_STATUS", bytes.data(), bytes.size()));
  auto bad = status(1'000'000, q);
  bad.joint_position_measured[3] = NAN;  // decodes, but the controller's translator refuses it
  EXPECT_FALSE(feed(f, "IIWA_STATUS", bad));
  EXPECT_EQ(f.state().rejected, 2);
  EXPECT_FALSE(f.state().has_arm);
  EXPECT_NE(f.state().last_rejection.find("not finite"), std::string::npos) << f.state().last_rejection;
  EXPECT_FALSE(f.take("IIWA_STATUS", bytes.data(), 3));  // shorter than a fingerprint: ignored
}

TEST(ViewState, EventsBecomeMarkersAndThePlannedCatchIsKept) {
  StateFeed f;
  feed(f, "SIM_EVENT", event(1'000, juggler::sim_event_t::TYPE_CATCH, 0, {0.5, 0, 1}));
  feed(f, "SIM_EVENT", event(2'000, juggler::sim_event_t::TYPE_DROP, 1, {0.6, 0, 0}));
  EXPECT_FALSE(feed(f, "SIM_EVENT", event(3'000, juggler::sim_event_t::TYPE_BALL_CONTACT, 1, {0, 0, 0})));
  ASSERT_EQ(f.state().markers.size(), 2u);
  EXPECT_EQ(f.state().markers[0].kind, EventMarker::Kind::kCatch);
  EXPECT_EQ(f.state().markers[1].kind, EventMarker::Kind::kDrop);
  EXPECT_EQ(f.state().catches, 1);
  EXPECT_EQ(f.state().drops, 1);
  for (int i = 0; i < 100; ++i)
    feed(f, "SIM_EVENT", event(4'000 + i, juggler::sim_event_t::TYPE_RELEASE, 0, {0, 0, 1}));
  EXPECT_EQ(f.state().markers.size(), ViewState::kMaxMarkers);
  juggler::planner_status_t ps{};
  ps.next_catch_utime = 5'000'000;
  ps.next_catch_ball = 1;
  ps.next_catch_position[0] = 0.6, ps.next_catch_position[2] = 0.9;
  EXPECT_TRUE(feed(f, "PLANNER_STATUS", ps));
  EXPECT_TRUE(f.state().has_catch);
  EXPECT_EQ(f.state().next_catch.ball, 1);
  EXPECT_DOUBLE_EQ(f.state().next_catch.p.z(), 0.9);
}

TEST(ViewState, PlansAreSplicedAsTheControllerSplicesThem) {
  StateFeed f;
  JointVector a = JointVector::Zero(), b = JointVector::Constant(0.5), c = JointVector::Constant(-0.3);
  feed(f, "IIWA_STATUS", status(1'000'000, a));
  EXPECT_TRUE(feed(f, "PLAN", plan(1, 1'000'000, {{a, b, 1.0}})));  // 1 s .. 2 s: a to b
  JointVector q;
  ASSERT_TRUE(f.state().planned_q(1'000'000, &q));
  EXPECT_TRUE(q.isApprox(a, 1e-9));
  ASSERT_TRUE(f.state().planned_q(1'999'000, &q));
  EXPECT_NEAR(q[0], 0.5, 1e-3);
  EXPECT_FALSE(f.state().planned_q(2'500'000, &q));
  // a new plan from 1.5 s replaces the rest of the first
  JointVector mid;
  ASSERT_TRUE(f.state().planned_q(1'500'000, &mid));
  EXPECT_TRUE(feed(f, "PLAN", plan(2, 1'500'000, {{mid, c, 1.0}})));
  EXPECT_EQ(f.state().plan_id, 2);
  ASSERT_EQ(f.state().plan.size(), 2u);
  EXPECT_EQ(f.state().plan[0].end_utime, 1'500'000);
  ASSERT_TRUE(f.state().planned_q(2'499'000, &q));
  EXPECT_NEAR(q[3], -0.3, 1e-3);
  // segments long past are dropped
  std::vector<PlanSegment> in_force = f.state().plan;
  splice_plan(in_force, {}, 20'000'000, 5'000'000);
  EXPECT_TRUE(in_force.empty());
}

TEST(Overlays, TheHandPathIsTheGraspPointAlongThePlan) {
  StateFeed f;
  JointVector a = JointVector::Zero(), b;
  b << 0.4, 0.5, 0.1, -1.0, 0.2, 0.8, 0.3;
  feed(f, "IIWA_STATUS", status(1'000'000, a));
  feed(f, "PLAN", plan(1, 1'000'000, {{a, b, 1.0}}));
  OverlayBuilder builder(robot());
  const auto path = builder.hand_path(f.state(), 1'000'000, 2'000'000);
  ASSERT_GE(path.size(), 99u);
  RobotKinematics kin(robot());
  EXPECT_TRUE(path.front().second.isApprox(kin.grasp_pose(a).translation(), 1e-9));
  EXPECT_LT((path.back().second - kin.grasp_pose(b).translation()).norm(), 2e-3);
  // drawn: ahead of now in the path colour, as capsules joining consecutive points
  const auto prims = builder.build(f.state(), OverlayToggles{});
  int ahead = 0;
  for (const auto& p : prims) ahead += p.rgba == colors::kPathAhead;
  EXPECT_GE(ahead, 95) << "every 10 ms of the 1 s the plan covers ahead of now";
  OverlayToggles off;
  off.hand_path = false;
  for (const auto& p : builder.build(f.state(), off)) EXPECT_NE(p.rgba, colors::kPathAhead);
}

TEST(Overlays, AFlightEndsAtThePlannedCatchHeightOrTheFloor) {
  BallView b;
  b.p = {0.5, 0, 1.0};
  b.v = {0.2, 0, 2.0};
  b.in_flight = true;
  const auto pts = predicted_flight(b, 0.8, 3.0, 0.01);
  ASSERT_GT(pts.size(), 10u);
  EXPECT_NEAR(pts.back().z(), 0.8, 1e-9);
  double apex = 0;
  for (const auto& p : pts) apex = std::max(apex, p.z());
  EXPECT_NEAR(apex, 1.0 + 2.0 * 2.0 / (2 * 9.81), 2e-3);
  // seen from the state: the planned catch's height ends it, the floor otherwise
  StateFeed f;
  feed(f, "IIWA_STATUS", status(1'000'000, JointVector::Zero()));
  feed(f, "BALL_TRUTH", truth(1'000'000, {{0, {0.5, 0, 1.0}, {0, 0, -0.5}}}));
  OverlayParams params;
  params.floor_z = -0.5;
  OverlayBuilder builder(robot(), params);
  auto lowest_flight_point = [&]() {
    double z = 1e9;
    for (const auto& p : builder.build(f.state(), OverlayToggles{}))
      if (p.rgba == colors::kFlight) z = std::min({z, p.a.z(), p.b.z()});
    return z;
  };
  EXPECT_NEAR(lowest_flight_point(), -0.5 + 0.02, 1e-9);
  juggler::planner_status_t ps{};
  ps.next_catch_utime = 1'300'000;
  ps.next_catch_ball = 0;
  ps.next_catch_position[0] = 0.5, ps.next_catch_position[2] = 0.7;
  feed(f, "PLANNER_STATUS", ps);
  EXPECT_NEAR(lowest_flight_point(), 0.7, 1e-9);
  // also from the apex; a ball whose flight passes far from the catch point goes on to the floor
  feed(f, "BALL_TRUTH", truth(1'000'000, {{0, {0.5, 0, 1.0}, {0, 0, 0.01}}}));
  EXPECT_NEAR(lowest_flight_point(), 0.7, 1e-9);
  feed(f, "BALL_TRUTH", truth(1'000'000, {{0, {0.9, 0, 1.0}, {0.0, 0, -0.5}}}));
  EXPECT_NEAR(lowest_flight_point(), -0.5 + 0.02, 1e-9);
  // a ball at the hand (being caught or thrown) gets no predicted flight
  RobotKinematics kin(robot());
  const Eigen::Vector3d hand = kin.grasp_pose(JointVector::Zero()).translation();
  feed(f, "BALL_TRUTH", truth(1'000'000, {{0, {hand.x(), hand.y(), hand.z() - 0.01}, {0, 0, -0.5}}}));
  EXPECT_EQ(lowest_flight_point(), 1e9);
  int catch_points = 0;
  for (const auto& p : builder.build(f.state(), OverlayToggles{}))
    catch_points += p.rgba == colors::kCatchPoint;
  EXPECT_EQ(catch_points, 1);
}

TEST(Overlays, MarkersFadeAndEndAfterTheirLife) {
  StateFeed f;
  feed(f, "SIM_EVENT", event(1'000'000, juggler::sim_event_t::TYPE_CATCH, 0, {0.5, 0, 1}));
  OverlayBuilder builder(robot());
  auto marker_alpha = [&](int64_t now) {
    feed(f, "IIWA_STATUS", status(now, JointVector::Zero()));
    for (const auto& p : builder.build(f.state(), OverlayToggles{}))
      if (p.rgba[0] == colors::kCatch[0] && p.rgba[1] == colors::kCatch[1] && p.rgba[2] == colors::kCatch[2])
        return p.rgba[3];
    return -1.0f;
  };
  EXPECT_FLOAT_EQ(marker_alpha(1'000'000), 1.0f);
  EXPECT_LT(marker_alpha(2'500'000), 0.6f);
  EXPECT_EQ(marker_alpha(4'500'000), -1.0f);
}

TEST(Overlays, JointMarginsFallToZeroAtTheLimits) {
  StateFeed f;
  JointVector q = JointVector::Zero();
  q[1] = robot().joints[1].upper_rad;
  auto st = status(1, q);
  st.joint_velocity_estimated[2] = 0.5 * robot().profile.velocity_rad_s[2];
  st.joint_torque_measured[4] = -robot().profile.torque_nm[4];
  feed(f, "IIWA_STATUS", st);
  const auto m = joint_margins(f.state(), robot());
  EXPECT_NEAR(m[0].position, 1.0, 1e-12) << "mid-range";
  EXPECT_NEAR(m[1].position, 0.0, 1e-12);
  EXPECT_NEAR(m[2].velocity, 0.5, 1e-12);
  EXPECT_NEAR(m[4].torque, 0.0, 1e-12);
}

TEST(Overlays, TheKeyListNamesEveryToggleAndItsState) {
  OverlayToggles on;
  on.markers = false;
  std::string keys, what;
  key_help(on, {{"Space", "pause"}}, &keys, &what);
  EXPECT_EQ(std::count(keys.begin(), keys.end(), '\n'), static_cast<long>(toggle_keys().size()));
  EXPECT_NE(what.find("markers  [off]"), std::string::npos) << what;
  EXPECT_NE(what.find("planned hand path  [on]"), std::string::npos) << what;
  EXPECT_NE(keys.find("Space"), std::string::npos);
}

TEST(LogPlayer, PlaysOnTheRobotClockAndStartsOverWhenSentBack) {
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("juggler_view_player_" + std::to_string(getpid()) + ".lcmlog"))
                              .string();
  {
    lcm::LogFile out(log, "w");
    ASSERT_TRUE(out.good());
    int64_t wall = 0;
    auto write = [&](const std::string& ch, const std::vector<uint8_t>& bytes) {
      lcm::LogEvent e{};
      e.timestamp = wall += 3000;  // the logger's clock runs apart from the robot's
      e.channel = ch;
      e.datalen = static_cast<int32_t>(bytes.size());
      e.data = const_cast<uint8_t*>(bytes.data());
      out.writeEvent(&e);
    };
    for (int i = 0; i < 100; ++i) {
      const int64_t u = 5'000'000 + i * 10'000;
      write("IIWA_STATUS", encode(status(u, JointVector::Constant(0.01 * i))));
      write("BALL_TRUTH", encode(truth(u, {{0, {0, 0, 1.0 - 0.001 * i}, {0, 0, 0}}})));
    }
  }
  StateFeed f;
  LogPlayer player(log, f);
  EXPECT_EQ(player.first_utime(), 5'000'000);
  EXPECT_EQ(player.last_utime(), 5'990'000);
  player.advance_to(5'500'000);
  EXPECT_EQ(f.state().utime, 5'500'000);
  EXPECT_NEAR(f.state().q[0], 0.5, 1e-12);
  EXPECT_NEAR(f.state().truth.balls.at(0).p.z(), 0.95, 1e-12);
  player.advance_to(5'505'000);  // between two statuses: nothing newer than asked for
  EXPECT_EQ(f.state().utime, 5'500'000);
  player.advance_to(5'200'000);  // back: from the start again
  EXPECT_EQ(f.state().utime, 5'200'000);
  EXPECT_FALSE(player.at_end());
  player.advance_to(7'000'000);
  EXPECT_TRUE(player.at_end());
  EXPECT_EQ(f.state().utime, 5'990'000);
  std::filesystem::remove(log);

  PlaybackClock clock;
  clock.tick(0.5);
  EXPECT_DOUBLE_EQ(clock.t_s, 0.5);
  clock.faster();
  clock.tick(0.5);
  EXPECT_DOUBLE_EQ(clock.t_s, 1.5);
  clock.step(0.02);
  EXPECT_TRUE(clock.paused);
  clock.tick(1.0);
  EXPECT_DOUBLE_EQ(clock.t_s, 1.52);
  for (int i = 0; i < 20; ++i) clock.slower();
  EXPECT_DOUBLE_EQ(clock.speed, PlaybackClock::kMinSpeed);
}

TEST(Controls, KeysToggleOverlaysAndDriveThePlayback) {
  Controls c;
  EXPECT_TRUE(press_key(c, 'P', false));
  EXPECT_FALSE(c.on.hand_path);
  EXPECT_TRUE(press_key(c, 'P', true)) << "a held key";
  EXPECT_FALSE(c.on.hand_path) << "does not toggle again";
  press_key(c, 'L', false);
  EXPECT_FALSE(c.on.margins);
  press_key(c, keys::kSpace, false);
  EXPECT_TRUE(c.clock.paused);
  press_key(c, keys::kRight, false);
  press_key(c, keys::kRight, true);  // held: steps on
  EXPECT_DOUBLE_EQ(c.clock.t_s, 2 * c.step_s);
  press_key(c, keys::kUp, false);
  EXPECT_DOUBLE_EQ(c.clock.speed, 2);
  press_key(c, keys::kMinus, false);
  press_key(c, keys::kKpSubtract, false);
  EXPECT_DOUBLE_EQ(c.clock.speed, 0.5);
  press_key(c, keys::kBackspace, false);
  EXPECT_TRUE(c.restart);
  press_key(c, 'C', false);
  EXPECT_TRUE(c.cameras);
  EXPECT_FALSE(press_key(c, 'Z', false));
  EXPECT_FALSE(c.quit);
  press_key(c, keys::kEscape, false);
  EXPECT_TRUE(c.quit);
  // every toggle key is a letter the window can send, and no two share one
  std::set<char> seen;
  for (const auto& k : toggle_keys()) {
    EXPECT_TRUE(k.key >= 'A' && k.key <= 'Z');
    EXPECT_TRUE(seen.insert(k.key).second) << k.key;
    EXPECT_NE(k.key, 'Q');
    EXPECT_NE(k.key, 'C');
  }
}

TEST(Controls, DragsMoveTheCameraAsMujocosViewerDoes) {
  EXPECT_EQ(drag_action(true, false, false, false), mjMOUSE_ROTATE_V);
  EXPECT_EQ(drag_action(true, false, false, true), mjMOUSE_ROTATE_H);
  EXPECT_EQ(drag_action(false, true, false, false), mjMOUSE_MOVE_V);
  EXPECT_EQ(drag_action(false, true, false, true), mjMOUSE_MOVE_H);
  EXPECT_EQ(drag_action(false, false, true, false), mjMOUSE_ZOOM);
  EXPECT_EQ(drag_action(false, false, false, false), mjMOUSE_NONE);
}

TEST(Controls, TheStatusSaysWhatIsShownAndWhatWasRejected) {
  StateFeed f;
  std::string keys, values;
  status_text(f.state(), 0, nullptr, &keys, &values);
  EXPECT_NE(values.find("no IIWA_STATUS yet"), std::string::npos) << values;
  EXPECT_NE(values.find("live"), std::string::npos);
  feed(f, "IIWA_STATUS", status(2'000'000, JointVector::Zero()));
  feed(f, "BALL_TRUTH", truth(2'000'000, {{0, {0, 0, 1}, {0, 0, 0}}}));
  auto bad = status(2'000'000, JointVector::Zero());
  bad.joint_velocity_estimated[0] = INFINITY;
  feed(f, "IIWA_STATUS", bad);
  PlaybackClock clock;
  clock.paused = true;
  clock.speed = 0.5;
  status_text(f.state(), 1.25, &clock, &keys, &values);
  EXPECT_NE(values.find("1.250 s  (paused)"), std::string::npos) << values;
  EXPECT_NE(values.find("0.5x"), std::string::npos) << values;
  EXPECT_NE(values.find("1 (truth)"), std::string::npos) << values;
  EXPECT_NE(keys.find("rejected"), std::string::npos);
  EXPECT_NE(values.find("1 (IIWA_STATUS"), std::string::npos) << values;
  EXPECT_EQ(std::count(keys.begin(), keys.end(), '\n'), std::count(values.begin(), values.end(), '\n'));
}

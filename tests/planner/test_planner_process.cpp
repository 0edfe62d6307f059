// juggler-planner as a process over real udpm LCM: fed IIWA_STATUS of an arm at rest, IIWA_FRI_STATE and
// CONTROLLER_STATUS, it publishes no PLAN before the robot commands and the controller holds, then a PLAN
// that starts on the controller's hold pose (not the measured one) and moves to the catch posture (gripper
// opened), and PLANNER_STATUS.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <juggler/controller_status_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <thread>

#include "daemon/common/bspline.hpp"
#include "daemon/common/subprocess.hpp"

namespace {
struct Sink {
  int plans = 0, statuses = 0;
  juggler::plan_t first;
  void on_plan(const lcm::ReceiveBuffer*, const std::string&, const juggler::plan_t* m) {
    if (plans++ == 0) first = *m;
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const juggler::planner_status_t*) {
    ++statuses;
  }
};
}  // namespace

TEST(PlannerProcess, MovesToTheCatchPostureAndReports) {
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Sink sink;
  lcm.subscribe("PLAN", &Sink::on_plan, &sink);
  lcm.subscribe("PLANNER_STATUS", &Sink::on_status, &sink);
  const int pid = juggler::proc::start({JUGGLER_PLANNER_BIN, "--profile", "seed", "--duration", "5"});
  ASSERT_GT(pid, 0);
  juggler::iiwa_status_t s{};
  s.num_joints = 7;
  for (auto* v :
       {&s.joint_position_measured, &s.joint_velocity_estimated, &s.joint_position_commanded,
        &s.joint_position_ipo, &s.joint_torque_measured, &s.joint_torque_commanded, &s.joint_torque_external})
    v->assign(7, 0.0);
  s.joint_position_measured[1] = 0.2;
  juggler::controller_status_t c{};
  c.lifecycle = juggler::controller_status_t::LIFECYCLE_ACTIVE;
  c.mode = juggler::controller_status_t::MODE_HOLD;
  for (int j = 0; j < 7; ++j) c.desired_position_rad[j] = s.joint_position_measured[j];
  c.desired_position_rad[1] = 0.203;  // the controller holds 3 mrad above the sagging measured pose
  const auto t0 = std::chrono::steady_clock::now();
  int64_t utime = 1000000;
  int plans_before_active = -1;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(3000)) {
    const bool active = std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(1000);
    if (active && plans_before_active < 0) plans_before_active = sink.plans;
    c.robot_commanding = active;  // the controller says the robot follows it
    s.utime = c.utime = utime;
    utime += 5000;
    lcm.publish("CONTROLLER_STATUS", &c);
    lcm.publish("IIWA_STATUS", &s);
    lcm.handleTimeout(5);
  }
  juggler::proc::stop(pid);
  EXPECT_EQ(plans_before_active, 0);  // no PLAN while the robot is not commanding
  ASSERT_GE(sink.plans, 1);
  EXPECT_GE(sink.statuses, 5);
  const auto& p = sink.first;
  ASSERT_GE(p.num_segments, 1);
  const auto& seg = p.segments[0];
  EXPECT_GT(seg.start_utime, 1000000);
  juggler::BSpline::ControlPoints P(seg.num_control_points, 7);
  for (int r = 0; r < seg.num_control_points; ++r)
    for (int j = 0; j < 7; ++j) P(r, j) = seg.control_points[r][j];
  juggler::BSpline sp(seg.degree, seg.knots, P);
  const auto a = sp.evaluate(sp.t_begin(), 1);
  EXPECT_NEAR(a.q(1), 0.203, 1e-6);  // starts on the controller's hold pose, at rest
  EXPECT_LT(a.qd.norm(), 1e-6);
  ASSERT_GE(p.num_events, 1);
  EXPECT_EQ(p.events[0].kind, juggler::gripper_event_t::KIND_OPEN);
}

// juggler-planner as a process over real udpm LCM: fed IIWA_STATUS of an arm at rest, it publishes a PLAN
// that starts on the measured pose and moves to the catch posture (gripper opened), and PLANNER_STATUS.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <thread>

#include "bspline.hpp"

namespace {
struct Sink {
  int plans = 0, statuses = 0;
  juggler::plan_t first;
  void on_plan(const lcm::ReceiveBuffer*, const std::string&, const juggler::plan_t* m) {
    if (plans++ == 0) first = *m;
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const juggler::planner_status_t*) { ++statuses; }
};
}  // namespace

TEST(PlannerProcess, MovesToTheCatchPostureAndReports) {
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Sink sink;
  lcm.subscribe("PLAN", &Sink::on_plan, &sink);
  lcm.subscribe("PLANNER_STATUS", &Sink::on_status, &sink);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(JUGGLER_PLANNER_BIN, JUGGLER_PLANNER_BIN, "--profile", "seed", "--duration", "4", nullptr);
    _exit(127);
  }
  juggler::iiwa_status_t s{};
  s.num_joints = 7;
  for (auto* v : {&s.joint_position_measured, &s.joint_velocity_estimated, &s.joint_position_commanded,
                  &s.joint_position_ipo, &s.joint_torque_measured, &s.joint_torque_commanded, &s.joint_torque_external})
    v->assign(7, 0.0);
  s.joint_position_measured[1] = 0.2;
  const auto t0 = std::chrono::steady_clock::now();
  int64_t utime = 1000000;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(2500)) {
    s.utime = utime;
    utime += 5000;
    lcm.publish("IIWA_STATUS", &s);
    lcm.handleTimeout(5);
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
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
  EXPECT_NEAR(a.q(1), 0.2, 1e-6);  // starts on the measured pose, at rest
  EXPECT_LT(a.qd.norm(), 1e-6);
  ASSERT_GE(p.num_events, 1);
  EXPECT_EQ(p.events[0].kind, juggler::gripper_event_t::KIND_OPEN);
}

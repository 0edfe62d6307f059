// juggler-run's summary from a synthetic log: the catch point scored against the ball at the catch instant
// (ground truth taken back to it; a point announced only after its instant not scored), the release velocity
// against the plan at the release event's instant, both whatever ids the planner's ball source gives the
// balls (perception's track ids are not the simulator's).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <string>

#include "daemon/common/robot_description.hpp"
#include "tools/run/summary.hpp"

namespace {

class Log {
 public:
  explicit Log(const std::string& path) : file_(path, "w") {}
  //! Logged at wall time `utime` after the log's epoch (received as it was sent), unless `logged_us` says.
  template <class M>
  void put(const std::string& channel, int64_t utime, const M& m, int64_t logged_us = -1) {
    std::string buf(m.getEncodedSize(), '\0');
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    lcm::LogEvent e;
    e.eventnum = n_++;
    e.timestamp = 1'700'000'000'000'000 + (logged_us >= 0 ? logged_us : utime);
    e.channel = channel;
    e.datalen = static_cast<int32_t>(buf.size());
    e.data = buf.data();
    file_.writeEvent(&e);
  }

 private:
  lcm::LogFile file_;
  int64_t n_ = 0;
};

juggler::planner_status_t status(int64_t utime, int64_t catch_utime, const double p[3]) {
  juggler::planner_status_t s{};
  s.utime = utime;
  s.num_balls = 1;
  s.next_catch_utime = catch_utime;
  s.next_catch_ball = 7;  // a perception track id: not the simulator's ball 0
  for (int k = 0; k < 3; ++k) s.next_catch_position[k] = p[k];
  s.next_release_utime = 800'000;
  s.next_release_ball = 7;
  s.next_release_velocity[2] = 2.0;
  return s;
}

juggler::ball_truth_t truth(int64_t utime, const double p[3], double vz) {
  juggler::ball_truth_t b{};
  b.utime = utime;
  b.num_balls = 2;  // the other ball in the air, 0.3 m above: the ball scored is the one nearest the point
  b.id = {0, 1};
  b.position = {{p[0], p[1], p[2]}, {p[0], p[1], p[2] + 0.3}};
  b.velocity = {{0, 0, vz}, {0, 0, 1.0}};
  b.radius = {0.02, 0.02};
  b.phase = {juggler::ball_truth_t::PHASE_FLIGHT, juggler::ball_truth_t::PHASE_FLIGHT};
  return b;
}

}  // namespace

TEST(RunSummary, CatchPointAtItsInstantAndReleaseAtTheEvent) {
  const std::string path = "/tmp/juggler_test_run_summary_" + std::to_string(getpid()) + ".lcmlog";
  {
    Log log(path);
    const double pc[3] = {0.8, 0.0, 0.5};
    log.put("PLANNER_STATUS", 100'000, status(100'000, 500'000, pc));
    // first truth sample 0.6 ms after the catch instant, falling at 2 m/s, 3 mm beside the point
    const double at[3] = {0.8, 0.003, 0.5 - 2.0 * 0.0006};
    log.put("BALL_TRUTH", 499'000, truth(499'000, pc, -2.0));
    log.put("BALL_TRUTH", 500'600, truth(500'600, at, -2.0));
    // a catch point announced after its instant (a late re-plan): not scored, however far off
    const double late[3] = {0.9, 0.2, 0.5};
    log.put("PLANNER_STATUS", 700'000, status(700'000, 600'000, late));
    log.put("BALL_TRUTH", 700'500, truth(700'500, pc, -2.0));
    // the simulator reports the release 2 ms after the planned throw: the ball has lost 2 ms of g since
    juggler::sim_event_t ev{};
    ev.utime = 802'000;
    ev.type = juggler::sim_event_t::TYPE_RELEASE;
    ev.ball_id = 0;
    ev.other_id = -1;
    ev.velocity[2] = 2.0 - 9.81 * 0.002 + 0.02;  // 1 % above the plan
    ev.detail = "left the fingers";
    log.put("SIM_EVENT", 802'000, ev);
    // a release a beat after the one PLANNER_STATUS still names (the status not yet updated): not that throw,
    // so not scored (compared with it, this ball would be a 400 % error)
    ev.utime = 1'650'000;
    ev.velocity[2] = 1.5;
    log.put("SIM_EVENT", 1'650'000, ev);
  }
  const auto robot = juggler::load_robot("iiwa7", "manufacturer");
  const auto s = juggler::run::summarize_log(path, robot);
  unlink(path.c_str());
  EXPECT_TRUE(s.log_error.empty()) << s.log_error;
  EXPECT_NEAR(s.catch_position_error_rms_mm, 3.0, 1e-6);
  EXPECT_EQ(s.releases, 2);
  EXPECT_EQ(s.catches_scored, 1);
  EXPECT_EQ(s.releases_scored, 1);
  EXPECT_NEAR(s.release_velocity_error_rms_pct, 1.0, 1e-6);
  EXPECT_NEAR(s.release_timing.mean_ms, 2.0, 1e-9);  // the event 2 ms after the planned throw
  EXPECT_NEAR(s.release_timing.max_ms, 2.0, 1e-9);
  EXPECT_NEAR(s.release_timing.sd_ms, 0.0, 1e-9);
}

TEST(RunSummary, TheControllerPeriodIsTheLoggedIntervalBetweenCommandsAnsweringConsecutiveStatuses) {
  const std::string path = "/tmp/juggler_test_run_summary_period_" + std::to_string(getpid()) + ".lcmlog";
  {
    Log log(path);
    juggler::iiwa_command_t cmd{};
    cmd.num_joints = 7;
    cmd.joint_position.assign(7, 0.0);
    int64_t logged = 0;
    for (int k = 0; k < 200; ++k) {
      if (k == 150) continue;  // a status left unanswered: the interval over it is not one
      logged += k == 100 ? 5000 : k == 150 + 1 ? 2000 : 1000;  // one 5 ms stall
      cmd.utime = 1'000'000 + k * 1000;  // the driver's clock: not the log's, only its order counts
      log.put("IIWA_COMMAND", 0, cmd, logged);
    }
  }
  const auto robot = juggler::load_robot("iiwa7", "manufacturer");
  const auto s = juggler::run::summarize_log(path, robot);
  unlink(path.c_str());
  EXPECT_EQ(s.period_us_samples, 197);  // 198 intervals between 199 commands, less the one over k = 150
  EXPECT_EQ(s.period_us_p50, 1000);
  EXPECT_EQ(s.period_us_max, 5000);
  EXPECT_EQ(s.malformed, 0);
}

TEST(RunSummary, ABallThePlannerSawFallPastTheHandBreaksTheRunOfCatches) {
  // three catches, the planner declares a drop (the ball fell past the fingers onto the palm, which the
  // simulator counts as a catch), two catches more: at most three in a row, not six
  const std::string path = "/tmp/juggler_test_run_summary_drop_" + std::to_string(getpid()) + ".lcmlog";
  {
    Log log(path);
    const double pc[3] = {0.8, 0.0, 0.5};
    juggler::sim_event_t ev{};
    ev.type = juggler::sim_event_t::TYPE_CATCH;
    ev.other_id = -1;
    auto catch_at = [&](int64_t u) {
      ev.utime = u;
      log.put("SIM_EVENT", u, ev);
    };
    auto st = [&](int64_t utime, int64_t drops) {
      auto s = status(utime, 0, pc);
      s.drops_seen = drops;
      log.put("PLANNER_STATUS", utime, s);
    };
    st(50'000, 0);
    for (const int64_t u : {100'000, 200'000, 300'000}) catch_at(u);
    st(350'000, 1);
    for (const int64_t u : {400'000, 500'000, 600'000}) catch_at(u);  // the first: onto the palm
    st(650'000, 1);
  }
  const auto s = juggler::run::summarize_log(path, juggler::load_robot("iiwa7", "manufacturer"));
  unlink(path.c_str());
  EXPECT_EQ(s.catches, 6);
  EXPECT_EQ(s.drops, 0);  // no ball reached the floor
  EXPECT_EQ(s.planner_drops, 1);
  EXPECT_EQ(s.max_consecutive_catches, 3);
}

TEST(RunSummary, ARestartedProcessCountsOnFromWhatItsPredecessorCounted) {
  const std::string path = "/tmp/juggler_test_run_summary_restart_" + std::to_string(getpid()) + ".lcmlog";
  {
    Log log(path);
    const double pc[3] = {0.8, 0.0, 0.5};
    auto st = [&](int64_t utime, int64_t plans, int64_t failures) {
      auto s = status(utime, 0, pc);
      s.plans = plans;
      s.failures = failures;
      log.put("PLANNER_STATUS", utime, s);
    };
    st(100'000, 5, 1);
    st(200'000, 6, 1);
    st(300'000, 0, 0);  // the planner restarted: its counters start again
    st(400'000, 2, 0);
    juggler::sim_event_t ev{};
    ev.type = juggler::sim_event_t::TYPE_CATCH;
    ev.other_id = -1;
    for (const int64_t u : {150'000, 450'000}) {
      ev.utime = u;
      log.put("SIM_EVENT", u, ev);
    }
  }
  const auto s = juggler::run::summarize_log(path, juggler::load_robot("iiwa7", "manufacturer"));
  unlink(path.c_str());
  EXPECT_EQ(s.plans, 8);
  EXPECT_EQ(s.end.planner_plans, 8);
  EXPECT_EQ(s.planner_failures, 1);
  EXPECT_EQ(s.end.planner_restarts, 1);
  EXPECT_EQ(s.catch_utimes, (std::vector<int64_t>{150'000, 450'000}));
}

TEST(RunSummary, ALogThatCannotBeReadStillGivesEveryCountAndEveryMark) {
  // a run whose processes died before the logger wrote anything: the summary says so, with zero counts, and a
  // reader may look up every violation kind and every fault mark
  const auto s = juggler::run::summarize_log("/nonexistent/juggler_no_such_log.lcmlog",
                                             juggler::load_robot("iiwa7", "manufacturer"), {1000, 2000});
  EXPECT_FALSE(s.log_error.empty());
  EXPECT_EQ(s.limit_violations.at("velocity"), 0);
  EXPECT_EQ(s.limit_violations.at("torque"), 0);
  EXPECT_EQ(s.limit_violations.at("position"), 0);
  EXPECT_EQ(s.at_marks.size(), 2u);
}

// Integration: juggler-sim and juggler-controller as real processes over real udpm LCM (a private
// multicast port per test, so parallel runs on this machine do not cross). This program publishes the PLAN.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "daemon/controller/controller_node.hpp"
#include "daemon/controller/translate.hpp"
#include "tests/controller/helpers.hpp"
#include "tests/controller/process.hpp"

using namespace juggler;
using namespace juggler::controller;
using namespace juggler::test;
using namespace std::chrono_literals;

namespace {

std::string private_url() {
  static int n = 0;
  return "udpm://239.255.76.67:" + std::to_string(7800 + (getpid() * 7 + n++) % 150) + "?ttl=0";
}

// Everything this test sees on the bus.
struct Bus {
  struct Status {
    std::int64_t utime;
    JointVector q, qd;
  };
  struct Cmd {
    std::int64_t utime;
    int num_joints, num_torques;
    JointVector q, tau;
  };
  explicit Bus(const std::string& url) : lcm(with_receive_buffer(url)) {
    lcm.subscribe("IIWA_STATUS", &Bus::on_status, this);
    lcm.subscribe("IIWA_COMMAND", &Bus::on_command, this);
    lcm.subscribe("CONTROLLER_STATUS", &Bus::on_ctrl, this);
    lcm.subscribe("IIWA_FRI_STATE", &Bus::on_fri, this);
    thread = std::thread([this] {
      while (!stop) lcm.handleTimeout(20);
    });
  }
  ~Bus() {
    stop = true;
    thread.join();
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const iiwa_status_t* m) {
    std::lock_guard<std::mutex> l(mu);
    Status s{m->utime, JointVector::Zero(), JointVector::Zero()};
    for (int j = 0; j < kNumJoints && j < m->num_joints; ++j) {
      s.q(j) = m->joint_position_measured[j];
      s.qd(j) = m->joint_velocity_estimated[j];
    }
    statuses.push_back(s);
  }
  void on_command(const lcm::ReceiveBuffer*, const std::string&, const iiwa_command_t* m) {
    std::lock_guard<std::mutex> l(mu);
    Cmd c{m->utime, m->num_joints, m->num_torques, JointVector::Zero(), JointVector::Zero()};
    for (int j = 0; j < kNumJoints && j < m->num_joints; ++j) c.q(j) = m->joint_position[j];
    for (int j = 0; j < kNumJoints && j < m->num_torques; ++j) c.tau(j) = m->joint_torque[j];
    commands.push_back(c);
  }
  void on_ctrl(const lcm::ReceiveBuffer*, const std::string&, const controller_status_t* m) {
    std::lock_guard<std::mutex> l(mu);
    ctrl = *m;
    ++ctrl_count;
  }
  void on_fri(const lcm::ReceiveBuffer*, const std::string&, const fri_state_t* m) {
    std::lock_guard<std::mutex> l(mu);
    fri.push_back(*m);
  }
  // Waits (wall clock) until pred() holds under the lock.
  template <class F>
  bool wait_for(F pred, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> l(mu);
        if (pred()) return true;
      }
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  std::int64_t now() {
    std::lock_guard<std::mutex> l(mu);
    return statuses.empty() ? 0 : statuses.back().utime;
  }
  lcm::LCM lcm;
  std::mutex mu;
  std::vector<Status> statuses;
  std::vector<Cmd> commands;
  std::vector<fri_state_t> fri;
  controller_status_t ctrl{};
  int ctrl_count = 0;
  std::atomic<bool> stop{false};
  std::thread thread;
};

// A smooth trajectory through the workspace: every joint swings with peak speed `speed_fraction` of its
// profile limit (a common 4 rad/s angular frequency keeps the accelerations inside the limits), with
// smooth ramps at both ends; a degree-5 B-spline through the samples at the Greville abscissae.
SegmentInput swing(std::int64_t id, std::int64_t start_utime, const JointVector& q0,
                   const RobotDescription& rob, double duration_s, double speed_fraction) {
  const double w = 4.0, ramp = 1.2;
  const int n = static_cast<int>(duration_s / 0.02) + 6;
  SegmentInput s;
  s.segment_id = id;
  s.start_utime = start_utime;
  s.degree = 5;
  s.knots = BSpline::uniform_knots(5, n, duration_s);
  for (int i = 0; i < n; ++i) {
    double t = 0;
    for (int k = 1; k <= 5; ++k) t += s.knots[i + k] / 5;
    double env = std::clamp(std::min(t, duration_s - t) / ramp, 0.0, 1.0);
    env = env * env * env * (10 - 15 * env + 6 * env * env);
    std::array<double, kNumJoints> p;
    for (int j = 0; j < kNumJoints; ++j) {
      const double amp = speed_fraction * rob.profile.velocity_rad_s(j) / w;
      p[j] = q0(j) + env * amp * std::sin(w * t + 0.7 * j);
    }
    s.control_points.push_back(p);
  }
  // exactly at rest at both ends
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < kNumJoints; ++j) {
      s.control_points[i][j] = q0(j);
      s.control_points[n - 1 - i][j] = q0(j);
    }
  return s;
}

// The controller config with some keys replaced (a temporary file).
std::string config_with(const std::map<std::string, std::string>& repl) {
  std::ifstream in(JUGGLER_SOURCE_DIR "/configs/controller.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (const auto& [from, to] : repl) {
    const auto pos = text.find(from);
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
  }
  std::string path = ::testing::TempDir() + "/controller_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

struct Rig {
  std::string url = private_url();
  std::unique_ptr<Bus> bus;
  std::unique_ptr<Process> sim, ctrl;
  std::string sim_log;
  Rig(bool lockstep, const std::string& controller_config = "") {
    bus = std::make_unique<Bus>(url);
    const std::string log =
        ::testing::TempDir() + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    sim_log = log + "_sim.log";
    sim = std::make_unique<Process>("juggler-sim",
                                    std::vector<std::string>{lockstep ? "--lockstep" : "--realtime",
                                                             "--lcm-url", url, "--balls", "0", "--seed", "1"},
                                    sim_log);
    std::vector<std::string> args{"--lcm-url", url, "--rt", "ignore"};
    // A lockstep simulator waits for every answer, also while the controller does not command yet (its first
    // command waits timeouts.first_command_after_s): the controller joins lockstep as the scenarios start it.
    if (lockstep) args.push_back("--lockstep");
    if (!controller_config.empty()) args.insert(args.end(), {"--config", controller_config});
    ctrl = std::make_unique<Process>("juggler-controller", args, log + "_controller.log");
  }
  // Waits until the controller is active and the robot side commanding (start guard passed).
  bool wait_commanding() {
    return bus->wait_for(
        [&] {
          return bus->ctrl_count > 0 && bus->ctrl.lifecycle == controller_status_t::LIFECYCLE_ACTIVE &&
                 !bus->fri.empty() && bus->fri.back().session_state == fri_state_t::SESSION_COMMANDING_ACTIVE;
        },
        20s);
  }
  void publish(const PlanInput& p) {
    const plan_t m = to_lcm(p);
    bus->lcm.publish("PLAN", &m);
  }
};

}  // namespace

TEST(Integration, TracksASwingNearTheSpeedLimitsWithin1mradRms) {
  Rig rig(true);
  ASSERT_TRUE(rig.wait_commanding()) << "controller never became active with the simulator commanding";
  const auto rob = robot7();
  JointVector q0;
  {
    std::lock_guard<std::mutex> l(rig.bus->mu);
    for (int j = 0; j < kNumJoints; ++j) q0(j) = rig.bus->ctrl.desired_position_rad[j];
  }
  const std::int64_t start = rig.bus->now() + 300'000;
  const double duration = 5.0;
  PlanInput plan = one_segment_plan(1, swing(1, start, q0, rob, duration, 0.9));
  auto prepared = prepare_plan(plan, config(), rob);
  ASSERT_EQ(prepared->rejection, "");
  rig.publish(plan);
  const std::int64_t end = start + static_cast<std::int64_t>(duration * 1e6);
  // Mid-way, a malformed plan (decreasing knots) and a discontinuous one: both rejected with their reason,
  // the current plan kept.
  ASSERT_TRUE(rig.bus->wait_for(
      [&] { return !rig.bus->statuses.empty() && rig.bus->statuses.back().utime > start + 1'000'000; }, 30s));
  PlanInput bad = one_segment_plan(2, swing(2, rig.bus->now() + 100'000, q0, rob, 1.0, 0.5));
  std::swap(bad.segments[0].knots[8], bad.segments[0].knots[9]);
  rig.publish(bad);
  ASSERT_TRUE(rig.bus->wait_for([&] { return rig.bus->ctrl.plans_rejected >= 1; }, 10s));
  {
    std::lock_guard<std::mutex> l(rig.bus->mu);
    EXPECT_NE(rig.bus->ctrl.last_rejection.find("knots decrease"), std::string::npos)
        << rig.bus->ctrl.last_rejection;
  }
  rig.publish(
      one_segment_plan(3, rest_to_rest(3, rig.bus->now() + 100'000, q0, q0, 1.0)));  // from q0: a jump
  ASSERT_TRUE(rig.bus->wait_for([&] { return rig.bus->ctrl.plans_rejected >= 2; }, 10s));
  {
    std::lock_guard<std::mutex> l(rig.bus->mu);
    EXPECT_NE(rig.bus->ctrl.last_rejection.find("discontinuous splice"), std::string::npos)
        << rig.bus->ctrl.last_rejection;
    EXPECT_EQ(rig.bus->ctrl.active_segment_id, 1);
  }
  ASSERT_TRUE(rig.bus->wait_for(
      [&] { return !rig.bus->statuses.empty() && rig.bus->statuses.back().utime > end + 1'000'000; }, 60s))
      << "simulation did not reach the end of the plan";
  std::lock_guard<std::mutex> l(rig.bus->mu);
  EXPECT_EQ(rig.bus->ctrl.plans_accepted, 1) << rig.bus->ctrl.last_rejection;
  EXPECT_EQ(rig.bus->ctrl.faults, 0) << rig.bus->ctrl.last_fault;
  // Tracking error of the measured positions against the plan, over the whole plan.
  JointVector sq = JointVector::Zero(), peak_speed = JointVector::Zero();
  int n = 0;
  FILE* dbg = std::getenv("TRACK_CSV") ? std::fopen(std::getenv("TRACK_CSV"), "w") : nullptr;
  for (const auto& s : rig.bus->statuses) {
    if (s.utime < start || s.utime > end) continue;
    const auto d = prepared->segments[0].sample(s.utime);
    if (dbg) {
      std::fprintf(dbg, "%ld", (long)s.utime);
      for (int j = 0; j < 7; ++j) std::fprintf(dbg, ",%g,%g,%g", d.q(j) - s.q(j), d.qd(j), d.qdd(j));
      std::fprintf(dbg, "\n");
    }
    sq += (d.q - s.q).cwiseAbs2();
    peak_speed = peak_speed.cwiseMax(d.qd.cwiseAbs());
    ++n;
  }
  if (dbg) std::fclose(dbg);
  ASSERT_GT(n, 3500);
  const JointVector rms = (sq / n).cwiseSqrt();
  const JointVector speed_ratio = peak_speed.cwiseQuotient(rob.profile.velocity_rad_s);
  std::printf(
      "tracking RMS [mrad]: %s\npeak speed / limit: %s\n",
      [&] {
        std::ostringstream o;
        o << (rms * 1e3).transpose();
        return o.str();
      }()
          .c_str(),
      [&] {
        std::ostringstream o;
        o << speed_ratio.transpose();
        return o.str();
      }()
          .c_str());
  EXPECT_GT(speed_ratio.minCoeff(), 0.8);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LE(rms(j), 1e-3) << "joint " << j + 1;
  // Every status after activation answered by exactly one command of the same utime: 7 positions, 7 torques.
  std::map<std::int64_t, int> answers;
  for (const auto& c : rig.bus->commands) {
    EXPECT_EQ(c.num_joints, 7);
    EXPECT_EQ(c.num_torques, 7);
    ++answers[c.utime];
  }
  int unanswered = 0;
  std::string which;
  for (const auto& s : rig.bus->statuses)
    if (s.utime >= start && s.utime <= end && !answers.count(s.utime)) {
      ++unanswered;
      which += " " + std::to_string(s.utime);
    }
  if (unanswered) std::printf("statuses without a command seen here: %s\n", which.c_str());
  // udpm is UDP: this (not real-time) observer may drop a datagram under load. The simulator itself counts
  // every status the controller did not answer in time (lockstep timeouts): stopped first, it must report 0.
  EXPECT_LE(unanswered, n / 200) << unanswered << " statuses without a command seen here";
  rig.sim->stop();
  std::ifstream log(rig.sim_log);
  std::string line, summary;
  while (std::getline(log, line))
    if (line.find("lockstep timeouts") != std::string::npos) summary = line;
  std::printf("%s\n", summary.c_str());
  // (one timeout is the simulator's first status, published before the controller had subscribed)
  const auto at = summary.find(" lockstep timeouts");
  ASSERT_NE(at, std::string::npos) << summary;
  const auto from = summary.rfind(' ', at - 1);
  EXPECT_LE(std::stoi(summary.substr(from + 1, at - from - 1)), 1) << summary;
  // After the plan: at rest, holding.
  EXPECT_EQ(rig.bus->ctrl.mode, controller_status_t::MODE_HOLD);
  EXPECT_LT(rig.bus->statuses.back().qd.norm(), 1e-3);
}

TEST(Integration, StalePlanStopsSmoothlyAndHolds) {
  Rig rig(true, config_with({{"plan_stale_s: 10", "plan_stale_s: 0.5"}}));
  ASSERT_TRUE(rig.wait_commanding());
  const auto rob = robot7();
  JointVector q0;
  {
    std::lock_guard<std::mutex> l(rig.bus->mu);
    for (int j = 0; j < kNumJoints; ++j) q0(j) = rig.bus->ctrl.desired_position_rad[j];
  }
  const std::int64_t start = rig.bus->now() + 200'000;
  rig.publish(one_segment_plan(1, swing(1, start, q0, rob, 6.0, 0.5)));
  // No further plan: 0.5 s after it was accepted, the controller stops the arm and holds.
  ASSERT_TRUE(rig.bus->wait_for(
      [&] { return !rig.bus->statuses.empty() && rig.bus->statuses.back().utime > start + 2'500'000; }, 60s));
  std::lock_guard<std::mutex> l(rig.bus->mu);
  EXPECT_EQ(rig.bus->ctrl.mode, controller_status_t::MODE_HOLD);
  EXPECT_NE(rig.bus->ctrl.last_fault.find("stale plan"), std::string::npos) << rig.bus->ctrl.last_fault;
  // Held still for the last second.
  const auto& st = rig.bus->statuses;
  JointVector lo = st.back().q, hi = st.back().q;
  for (auto it = st.rbegin(); it != st.rend() && it->utime > st.back().utime - 1'000'000; ++it) {
    lo = lo.cwiseMin(it->q);
    hi = hi.cwiseMax(it->q);
  }
  EXPECT_LT((hi - lo).maxCoeff(), 1e-3);
}

TEST(Integration, KillNineEngagesTheBrakesWithinTheCommandTimeout) {
  Rig rig(false);  // real time: the simulator keeps its clock when the controller dies
  ASSERT_TRUE(rig.wait_commanding());
  std::this_thread::sleep_for(300ms);
  rig.ctrl->kill9();
  ASSERT_TRUE(
      rig.bus->wait_for([&] { return !rig.bus->fri.empty() && rig.bus->fri.back().brakes_engaged; }, 3s))
      << "brakes never engaged";
  std::lock_guard<std::mutex> l(rig.bus->mu);
  const std::int64_t last_cmd = rig.bus->commands.back().utime;
  const fri_state_t* engaged = nullptr;
  for (const auto& f : rig.bus->fri)
    if (f.brakes_engaged && f.utime > last_cmd) {
      engaged = &f;
      break;
    }
  ASSERT_NE(engaged, nullptr);
  // The simulator's own age of the newest command it accepted, when the brakes engaged; and, as seen from
  // here, robot time since the last command this observer received (it may have missed the last few).
  const double after_ms = (engaged->utime - last_cmd) * 1e-3;
  std::printf("brakes engaged at command age %.1f ms (simulator), %.1f ms after the last command seen here\n",
              engaged->command_age_ms, after_ms);
  EXPECT_LE(engaged->command_age_ms, 50.0 + 2.0);  // fri.command_timeout_ms + the detecting period(s)
  EXPECT_GE(engaged->command_age_ms, 50.0);
  EXPECT_LE(after_ms, 50.0 + 10.0);
}

// The controller joins the group every other process uses: --lcm-url / the config's url, else
// $LCM_DEFAULT_URL, else LCM's default; udpm gets the 2 MiB receive buffer.
TEST(Url, FollowsLcmDefaultUrlWhenNoneIsGiven) {
  const char* old = std::getenv("LCM_DEFAULT_URL");
  const std::string saved = old ? old : "";
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.99:7699?ttl=0", 1);
  EXPECT_EQ(with_receive_buffer(""), "udpm://239.255.76.99:7699?ttl=0&recv_buf_size=2097152");
  EXPECT_EQ(with_receive_buffer("udpm://239.255.76.98:7698"),
            "udpm://239.255.76.98:7698?recv_buf_size=2097152");
  EXPECT_EQ(with_receive_buffer("memq://"), "memq://");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(with_receive_buffer(""), "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152");
  if (old) setenv("LCM_DEFAULT_URL", saved.c_str(), 1);
}

// Faults as real processes over udpm LCM (a private port per test): juggler-sim --lockstep with dropped
// packets, juggler-inject at 2 kHz on every channel, and juggler-replay-check on an lcm-logger recording.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/sim_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "daemon/common/subprocess.hpp"
#include "daemon/controller/controller_node.hpp"
#include "daemon/controller/translate.hpp"
#include "tests/controller/helpers.hpp"  // tests/controller: plans
#include "tests/controller/process.hpp"  // tests/controller: child processes

using namespace juggler;
using namespace juggler::controller;
using namespace juggler::test;
using namespace std::chrono_literals;

namespace {

std::string private_url() {
  return "udpm://239.255.76.67:" + std::to_string(8000 + getpid() % 150) + "?ttl=0";
}

// Decodes a message only when it is exactly one well-formed Msg (the bus carries injected garbage).
template <typename Msg>
bool safe_decode(const lcm::ReceiveBuffer* rbuf, Msg& m) {
  try {
    return m.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) == static_cast<int>(rbuf->data_size);
  } catch (const std::exception&) {
    return false;
  }
}

// What the test sees: the simulator's and the controller's health, the FRI state and the arm's positions.
struct Observer {
  explicit Observer(const std::string& url) : lcm(with_receive_buffer(url)) {
    lcm.subscribe("SIM_STATUS", &Observer::on_sim, this);
    lcm.subscribe("CONTROLLER_STATUS", &Observer::on_ctrl, this);
    lcm.subscribe("IIWA_FRI_STATE", &Observer::on_fri, this);
    lcm.subscribe("IIWA_STATUS", &Observer::on_status, this);
    thread = std::thread([this] {
      while (!stop) lcm.handleTimeout(20);
    });
  }
  ~Observer() {
    stop = true;
    thread.join();
  }
  void on_sim(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    sim_status_t m;
    if (!safe_decode(rbuf, m) || m.steps < 0 || !std::isfinite(m.realtime_factor) || m.num_rejected > 20)
      return;
    std::lock_guard<std::mutex> l(mu);
    sim = m;
    ++sim_count;
  }
  void on_ctrl(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    controller_status_t m;
    if (!safe_decode(rbuf, m) || m.lifecycle < 0 || m.lifecycle > 3 ||
        !std::isfinite(m.tracking_error_rad[0]))
      return;
    std::lock_guard<std::mutex> l(mu);
    ctrl = m;
    ++ctrl_count;
  }
  void on_fri(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    // LCM 1.3.1's generated decoder trusts a string length's sign: INT_MIN reads 2 GB past the buffer.
    const auto* p = static_cast<const std::uint8_t*>(rbuf->data);
    if (rbuf->data_size < 25) return;
    const std::int32_t len =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(p[21]) << 24 | p[22] << 16 | p[23] << 8 | p[24]);
    if (len < 1 || len > static_cast<std::int32_t>(rbuf->data_size) - 25) return;
    fri_state_t m;
    if (!safe_decode(rbuf, m) || m.session_state < 0 || m.session_state > 4 ||
        !std::isfinite(m.command_age_ms))
      return;
    std::lock_guard<std::mutex> l(mu);
    fri = m;
    brakes_seen_after_active |= commanding && m.brakes_engaged;
    commanding |= m.session_state == fri_state_t::SESSION_COMMANDING_ACTIVE;
  }
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    char why[kReasonLength];
    iiwa_status_t m;
    RobotState s;
    if (!check_status_bytes(rbuf->data, static_cast<int>(rbuf->data_size), why, sizeof why) ||
        !safe_decode(rbuf, m) || !from_lcm(m, s, why, sizeof why) || s.utime > 1'000'000'000)
      return;
    std::lock_guard<std::mutex> l(mu);
    if (s.utime >= utime) {
      utime = s.utime;
      q = s.q;
    }
  }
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
  int64_t rejected(const std::string& channel) {
    for (int i = 0; i < sim.num_rejected; ++i)
      if (sim.rejected_channel[i] == channel) return sim.rejected_count[i];
    return -1;
  }

  lcm::LCM lcm;
  std::mutex mu;
  sim_status_t sim{};
  controller_status_t ctrl{};
  fri_state_t fri{};
  int sim_count = 0, ctrl_count = 0;
  bool commanding = false, brakes_seen_after_active = false;
  int64_t utime = -1;
  JointVector q = JointVector::Zero();
  std::atomic<bool> stop{false};
  std::thread thread;
};

std::string log_base() {
  return ::testing::TempDir() + "/faults_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// juggler-sim --lockstep and juggler-controller on a private port, observed.
struct Rig {
  std::string url = private_url();
  std::unique_ptr<Observer> bus;
  std::unique_ptr<Process> sim, ctrl;
  explicit Rig(std::vector<std::string> sim_args = {}) {
    bus = std::make_unique<Observer>(url);
    std::vector<std::string> a{"--lockstep", "--lcm-url", url, "--balls", "0", "--seed", "1"};
    a.insert(a.end(), sim_args.begin(), sim_args.end());
    sim = std::make_unique<Process>("juggler-sim", a, log_base() + "_sim.log");
    ctrl = std::make_unique<Process>(
        "juggler-controller", std::vector<std::string>{"--lcm-url", url, "--rt", "ignore", "--lockstep"},
        log_base() + "_controller.log");
  }
  bool wait_commanding() {
    return bus->wait_for([&] { return bus->ctrl_count > 0 && bus->ctrl.lifecycle == 2 && bus->commanding; },
                         20s);
  }
  // A rest-to-rest move of every joint by `delta_rad` from the held pose, starting 0.3 s from now.
  JointVector publish_move(double delta_rad, double duration_s, int64_t* end_utime) {
    JointVector q0;
    int64_t now;
    {
      std::lock_guard<std::mutex> l(bus->mu);
      for (int j = 0; j < kNumJoints; ++j) q0(j) = bus->ctrl.desired_position_rad[j];
      now = bus->utime;
    }
    JointVector q1 = q0.array() + delta_rad;
    const int64_t start = now + 300'000;
    const plan_t m = to_lcm(one_segment_plan(1, rest_to_rest(1, start, q0, q1, duration_s)));
    bus->lcm.publish("PLAN", &m);
    *end_utime = start + static_cast<int64_t>(duration_s * 1e6);
    return q1;
  }
  bool wait_sim_time(int64_t utime, std::chrono::seconds timeout) {
    return bus->wait_for([&] { return bus->utime >= utime && bus->sim.utime >= utime; }, timeout);
  }
};

// Runs a program to completion; returns its exit status and output (stdout and stderr).
int run(const std::vector<std::string>& argv, std::string& out) {
  int rc = 0;
  out += juggler::proc::capture(argv, &rc, true);
  return rc;
}

}  // namespace

TEST(Faults, DroppedPacketsInLockstepCostOnlyMissedCycles) {
  Rig rig({"--drop-fraction", "0.01"});
  ASSERT_TRUE(rig.wait_commanding()) << "controller never became active with the simulator commanding";
  int64_t end = 0;
  const JointVector q1 = rig.publish_move(0.2, 2.0, &end);
  ASSERT_TRUE(rig.wait_sim_time(end + 1'000'000, 60s)) << "the lockstep clock stalled";
  std::this_thread::sleep_for(300ms);  // a fresh SIM_STATUS and CONTROLLER_STATUS
  std::lock_guard<std::mutex> l(rig.bus->mu);
  const auto& s = rig.bus->sim;
  const auto& c = rig.bus->ctrl;
  std::printf(
      "sim: %lld statuses dropped, %lld commands dropped, %lld lockstep timeouts, %lld commands accepted\n"
      "controller: %lld cycles, %lld missed, %lld faults, plans accepted %lld\n",
      (long long)s.statuses_dropped, (long long)s.commands_dropped, (long long)s.lockstep_timeouts,
      (long long)s.commands_accepted, (long long)c.cycles, (long long)c.missed_cycles, (long long)c.faults,
      (long long)c.plans_accepted);
  // about 1 % of ~4000 periods each way
  EXPECT_GT(s.statuses_dropped, 10);
  EXPECT_GT(s.commands_dropped, 10);
  EXPECT_LE(s.lockstep_timeouts, 1) << "a dropped packet made the barrier wait";
  EXPECT_GE(c.missed_cycles, s.statuses_dropped / 2) << "lost statuses are missed cycles";
  EXPECT_EQ(c.faults, 0) << c.last_fault;
  EXPECT_EQ(c.lifecycle, controller_status_t::LIFECYCLE_ACTIVE);
  EXPECT_EQ(c.activations, 1) << "a lost status re-latched the pose";
  EXPECT_EQ(c.plans_accepted, 1) << c.last_rejection;
  EXPECT_FALSE(rig.bus->brakes_seen_after_active) << "the brakes engaged";
  EXPECT_LT((rig.bus->q - q1).cwiseAbs().maxCoeff(), 2e-3) << "the move did not arrive";
}

TEST(Faults, InjectionAtHighRateCrashesNothingAndIsCounted) {
  Rig rig;
  ASSERT_TRUE(rig.wait_commanding());
  int64_t end = 0;
  const JointVector q1 = rig.publish_move(0.3, 4.0, &end);
  std::string out;
  const int rc = run({bin_dir() + "/juggler-inject", "--lcm-url", rig.url, "--seconds", "3", "--rate", "2000",
                      "--seed", "5"},
                     out);
  std::printf("%s", out.c_str());
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(rig.wait_sim_time(end + 500'000, 60s)) << "the lockstep clock stalled";
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(rig.sim->running()) << "juggler-sim died";
  EXPECT_TRUE(rig.ctrl->running()) << "juggler-controller died";
  std::lock_guard<std::mutex> l(rig.bus->mu);
  auto& b = *rig.bus;
  const auto& c = b.ctrl;
  std::printf(
      "sim rejected: IIWA_COMMAND %lld, SCHUNK_WSG_COMMAND %lld, SIM_CONTROL %lld, LOCKSTEP_ACK %lld; "
      "lockstep timeouts %lld\ncontroller: messages rejected %lld, plans rejected %lld, plans accepted %lld, "
      "faults %lld, activations %lld, missed cycles %lld\n",
      (long long)b.rejected("IIWA_COMMAND"), (long long)b.rejected("SCHUNK_WSG_COMMAND"),
      (long long)b.rejected("SIM_CONTROL"), (long long)b.rejected("LOCKSTEP_ACK"),
      (long long)b.sim.lockstep_timeouts, (long long)c.messages_rejected, (long long)c.plans_rejected,
      (long long)c.plans_accepted, (long long)c.faults, (long long)c.activations, (long long)c.missed_cycles);
  // 6000 messages over 18 channels: about 330 on each
  for (const char* ch : {"IIWA_COMMAND", "SCHUNK_WSG_COMMAND", "SIM_CONTROL", "LOCKSTEP_ACK"})
    EXPECT_GT(b.rejected(ch), 100) << ch;
  EXPECT_GT(c.messages_rejected, 200);  // IIWA_STATUS and SCHUNK_WSG_STATUS garbage
  EXPECT_GT(c.plans_rejected, 100);
  EXPECT_EQ(c.plans_accepted, 1) << c.last_rejection;
  EXPECT_EQ(c.faults, 0) << c.last_fault;
  EXPECT_EQ(c.activations, 1) << "garbage re-latched the pose";
  EXPECT_EQ(c.lifecycle, controller_status_t::LIFECYCLE_ACTIVE);
  EXPECT_LE(b.sim.lockstep_timeouts, 1);
  EXPECT_FALSE(b.brakes_seen_after_active) << "the brakes engaged";
  EXPECT_LT((b.q - q1).cwiseAbs().maxCoeff(), 2e-3) << "the move was not tracked to its end";
}

TEST(Faults, ReplayCheckPassesOnARecordedRunAndFailsOnACorruptedCommand) {
  const std::string url = private_url(), log = log_base() + ".lcmlog";
  std::remove(log.c_str());
  pid_t logger = -1;
  {
    // a 2 MB receive buffer: with the default (~200 kB, 0.17 s of this bus) a logger starved for a moment
    // can lose the one PLAN of the run; and real time (FIFO 70, below the controller's loop and its LCM
    // thread) when permitted: at the ordinary policy, behind the controller's two real-time threads, it still
    // lost it in 1 of 6 runs (its own LCM queue overflows, not the socket)
    const std::string url_arg = "--lcm-url=" + url + "&recv_buf_size=2097152";
    juggler::proc::StartOptions o;
    o.fifo_priority = 70;
    logger = juggler::proc::start({"/usr/bin/lcm-logger", "-f", url_arg, log}, o);
    ASSERT_GT(logger, 0);
  }
  std::this_thread::sleep_for(500ms);  // subscribed before the controller's first command
  int64_t end = 0;
  {
    Rig rig;
    ASSERT_TRUE(rig.wait_commanding());
    rig.publish_move(0.2, 1.5, &end);
    ASSERT_TRUE(rig.wait_sim_time(end + 300'000, 60s));
    kill(logger, SIGINT);
    waitpid(logger, nullptr, 0);
  }
  std::string out;
  const std::string check = bin_dir() + "/juggler-replay-check";
  EXPECT_EQ(run({check, log}, out), 0) << out;
  std::printf("%s", out.c_str());
  EXPECT_NE(out.find("identical: OK"), std::string::npos) << out;
  EXPECT_NE(out.find("1 accepted"), std::string::npos) << "the plan was not replayed: " << out;

  // The same log with one torque of one command (in the middle of the move) changed by 1e-6 Nm.
  const std::string bad = log_base() + "_corrupted.lcmlog";
  {
    // Only a command whose status the logger caught is compared (UDP may lose a few on a loaded machine).
    std::set<int64_t> logged_status;
    {
      lcm::LogFile scan(log, "r");
      ASSERT_TRUE(scan.good());
      while (const lcm::LogEvent* e = scan.readNextEvent()) {
        iiwa_status_t st;
        if (e->channel == "IIWA_STATUS" && st.decode(e->data, 0, e->datalen) > 0)
          logged_status.insert(st.utime);
      }
    }
    lcm::LogFile in(log, "r"), outlog(bad, "w");
    ASSERT_TRUE(in.good() && outlog.good());
    int n = 0, changed = 0;
    while (const lcm::LogEvent* e = in.readNextEvent()) {
      lcm::LogEvent copy = *e;
      std::vector<std::uint8_t> bytes(static_cast<const std::uint8_t*>(e->data),
                                      static_cast<const std::uint8_t*>(e->data) + e->datalen);
      iiwa_command_t m;
      if (e->channel == "IIWA_COMMAND" && m.decode(e->data, 0, e->datalen) > 0 && m.utime >= end - 750'000 &&
          !changed && logged_status.count(m.utime)) {
        ++n;
        m.joint_torque[3] += 1e-6;
        bytes.resize(static_cast<std::size_t>(m.getEncodedSize()));
        m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
        changed = 1;
      }
      copy.data = bytes.data();
      copy.datalen = static_cast<int32_t>(bytes.size());
      ASSERT_EQ(outlog.writeEvent(&copy), 0);
    }
    ASSERT_EQ(changed, 1);
  }
  out.clear();
  EXPECT_EQ(run({check, bad}, out), 1) << out;
  std::printf("%s", out.c_str());
  EXPECT_NE(out.find("DIFFERENT: 1 commands over the tolerance"), std::string::npos) << out;
}

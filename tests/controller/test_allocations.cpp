// After activation the control loop never allocates: malloc and friends are replaced in this binary and
// count calls made by the counting thread while thousands of cycles run, from status bytes to command bytes
// (decode, plan splice, spline, inverse dynamics, safety, gripper events, faults, CONTROLLER_STATUS, encode),
// and then through the real ControllerNode loop over LCM.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "daemon/controller/control_law.hpp"
#include "daemon/controller/controller_node.hpp"
#include "daemon/controller/translate.hpp"
#include "tests/controller/helpers.hpp"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
thread_local bool t_counting = false;   // this thread's allocations are counted ...
std::atomic<bool> g_counting_on{true};  // ... while this is set
std::atomic<long> g_allocations{0};
inline void count() {
  if (t_counting && g_counting_on.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(size_t a, size_t n) {
  count();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
  count();
  *out = __libc_memalign(a, n);
  return *out ? 0 : 12;
}
}

using namespace juggler;
using namespace juggler::controller;
using namespace juggler::test;

namespace {

// The status bytes the simulator would send.
std::vector<std::uint8_t> status_bytes(std::int64_t utime, const JointVector& q, const JointVector& qd) {
  iiwa_status_t m;
  m.utime = utime;
  m.num_joints = kNumJoints;
  m.joint_position_measured.assign(q.data(), q.data() + kNumJoints);
  m.joint_velocity_estimated.assign(qd.data(), qd.data() + kNumJoints);
  for (auto* v : {&m.joint_position_commanded, &m.joint_position_ipo, &m.joint_torque_measured,
                  &m.joint_torque_commanded, &m.joint_torque_external})
    v->assign(kNumJoints, 0.0);
  std::vector<std::uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace

TEST(Allocations, NoneInThousandsOfCyclesAfterActivation) {
  auto cfg = config();
  cfg.kp(6) = 4000;  // joint 7's torque limit will be hit now and then: the fault path is counted too
  Controller c(cfg, robot7());
  iiwa_status_t in;
  in.num_joints = kNumJoints;
  for (auto* v : {&in.joint_position_measured, &in.joint_velocity_estimated, &in.joint_position_commanded,
                  &in.joint_position_ipo, &in.joint_torque_measured, &in.joint_torque_commanded,
                  &in.joint_torque_external})
    v->assign(kNumJoints, 0.0);
  iiwa_command_t out = make_command_message();
  controller_status_t report = make_status_message();
  std::vector<std::uint8_t> cmd_buf(4096);
  RobotState s;
  Command cmd;

  JointVector target = home();
  target(0) += 0.6;
  target(6) += 1.0;
  // Two plans prepared beforehand (the intake thread's job), submitted inside the counted loop.
  PlanInput p1 = one_segment_plan(1, rest_to_rest(1, 100'000, home(), target, 2.0));
  p1.held_mass_kg = 0.024;
  p1.events.push_back(GripperEvent{600'000, 40, 30, 0, true, false});
  p1.events.push_back(GripperEvent{1'700'000, 100, 30, 0, false, false});
  PreparedPlan* plan1 = prepare_plan(p1, cfg, robot7()).release();
  PreparedPlan* plan2 =
      prepare_plan(one_segment_plan(2, rest_to_rest(2, 2'100'000, target, home(), 2.0)), cfg, robot7())
          .release();
  PreparedPlan* bad =
      prepare_plan(one_segment_plan(3, rest_to_rest(3, 1'000'000, home(), target, 2.0)), cfg, robot7())
          .release();
  ASSERT_EQ(plan1->rejection, "");

  // Pre-encode all status bytes (the simulator's side), with a small tracking error and a wobble.
  const int cycles = 6000;
  std::vector<std::vector<std::uint8_t>> bytes;
  {
    // reference trajectory for the measured state: controller desired from a dry run
    Controller dry(cfg, robot7());
    Command dc;
    dry.update(state(1000, home()), dc);
    auto d1 = prepare_plan(p1, cfg, robot7());
    auto d2 =
        prepare_plan(one_segment_plan(2, rest_to_rest(2, 2'100'000, target, home(), 2.0)), cfg, robot7());
    dry.submit(d1.get());
    for (int i = 0; i < cycles; ++i) {
      const std::int64_t t = 1000 + 1000 * i;
      if (i == 1500) dry.submit(d2.get());
      JointVector meas = dc.q_rad;
      meas(6) += 0.012 * std::sin(i * 0.05);
      bytes.push_back(status_bytes(t, meas, dry.desired().qd));
      dry.update(state(t, meas, dry.desired().qd), dc);
    }
    dry.deactivate(Mode::kHold);
    PreparedPlan* r;
    while (dry.take_retired(r)) {
    }
  }
  // Activation happens outside the counted region.
  in.decode(bytes[0].data(), 0, static_cast<int>(bytes[0].size()));
  char why[kReasonLength];
  ASSERT_TRUE(from_lcm(in, s, why, sizeof why));
  ASSERT_TRUE(c.update(s, cmd));
  ASSERT_TRUE(c.submit(plan1));

  std::vector<PreparedPlan*> retired;
  retired.reserve(16);
  GripperCommand grip[8];
  int gripper_sent = 0;
  g_allocations = 0;
  t_counting = true;
  for (int i = 1; i < cycles; ++i) {
    if (i == 1000) c.submit(bad);  // rejected: discontinuous (the caller keeps it)
    if (i == 1500) c.submit(plan2);
    in.decode(bytes[i].data(), 0, static_cast<int>(bytes[i].size()));
    from_lcm(in, s, why, sizeof why);
    c.update(s, cmd);
    to_lcm(cmd, out);
    out.encode(cmd_buf.data(), 0, static_cast<int>(cmd_buf.size()));
    const int n = c.take_gripper_commands(grip, 8);
    for (int k = 0; k < n; ++k) {
      schunk_wsg_command_t g{};
      to_lcm(grip[k], g);
      g.encode(cmd_buf.data(), 0, static_cast<int>(cmd_buf.size()));
      ++gripper_sent;
    }
    if (i % 20 == 0) {
      to_lcm(c.status(), LoopTiming{}, report);
      report.encode(cmd_buf.data(), 0, static_cast<int>(cmd_buf.size()));
      c.reset_interval();
    }
    PreparedPlan* r = nullptr;
    while (c.take_retired(r)) retired.push_back(r);  // capacity reserved: no allocation
  }
  t_counting = false;
  const long allocations = g_allocations.load();
  EXPECT_EQ(allocations, 0);
  // The run did exercise what it claims to.
  EXPECT_EQ(c.status().plans_accepted, 2);
  EXPECT_EQ(c.status().plans_rejected, 1);
  EXPECT_EQ(gripper_sent, 2);
  EXPECT_GT(c.status().faults, 0);
  EXPECT_EQ(c.status().mode, Mode::kHold);
  EXPECT_GE(retired.size(), 1u);
  for (auto* r : retired) delete r;
  delete bad;
  c.deactivate(Mode::kHold);
  PreparedPlan* r = nullptr;
  while (c.take_retired(r)) delete r;
}

TEST(Allocations, NoneInTheRealLoopOverLcm) {
  // The process's loop thread (poll, lcm_handle, decode, control, encode, lcm_publish, CONTROLLER_STATUS),
  // fed 1 kHz statuses by another thread over udpm on a private port; counted after 500 warm-up cycles.
  auto cfg = config();
  cfg.lcm_url = "udpm://239.255.76.67:" + std::to_string(7600 + getpid() % 150) + "?ttl=0";
  // This test counts allocations, not staleness: a publisher thread descheduled for 50 ms on a loaded VM
  // must not turn into a (correct) stale-status re-activation here. Staleness has its own tests.
  cfg.status_timeout_ms = 2000;
  ControllerNode node(cfg, robot7());
  node.start_intake();
  std::atomic<bool> stop{false};
  g_counting_on = false;
  g_allocations = 0;
  std::thread loop([&] {
    t_counting = true;
    node.run(stop);
    t_counting = false;
  });
  lcm::LCM pub(cfg.lcm_url);
  ASSERT_TRUE(pub.good());
  // The first statuses go out at the period without waiting: the controller holds its first command for
  // timeouts.first_command_after_s (0.5 s) and answers none of them. After that the feeder runs in step with
  // the loop: status k goes out once the command answering status k-1 is back (or after 1 s: a lost
  // datagram), so a descheduled thread on a loaded machine costs time, never cycles.
  std::int64_t answered_utime = -1;
  struct Answer {
    std::int64_t* utime;
    void on(const lcm::ReceiveBuffer* rb, const std::string&) {
      if (rb->data_size >= 16) *utime = status_utime(rb->data);
    }
  } answer{&answered_utime};
  pub.subscribe("IIWA_COMMAND", &Answer::on, &answer);
  JointVector q = home();
  const int held = static_cast<int>(cfg.first_command_after_s * 1e6 / cfg.period_us) + 100;
  const int cycles = held + 3000;
  int answered = 0;
  for (int i = 0; i < cycles; ++i) {
    if (i == held + 500) g_counting_on = true;
    const std::int64_t utime = 1000 + 1000 * i;
    const auto bytes = status_bytes(utime, q, JointVector::Zero());
    pub.publish("IIWA_STATUS", bytes.data(), static_cast<unsigned>(bytes.size()));
    if (i < held) {
      std::this_thread::sleep_for(std::chrono::microseconds(1000));
      continue;
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
    while (answered_utime != utime && std::chrono::steady_clock::now() < deadline) pub.handleTimeout(10);
    if (answered_utime == utime) ++answered;
  }
  g_counting_on = false;
  stop = true;
  loop.join();
  EXPECT_EQ(g_allocations.load(), 0);
  // Every status was answered (a datagram lost on loopback is the only excuse): the loop really ran.
  EXPECT_GE(answered, cycles - held - 10);
  EXPECT_GE(node.controller().status().cycles, answered);
  EXPECT_EQ(node.controller().status().activations, 1);  // never went stale while fed
  g_counting_on = true;
}

TEST(Allocations, NoneInTheControlLawWithTheRobotsDampingRatio) {
  // The Torque cell compensates the robot's pose-dependent damping: KDL's joint-space inertia every cycle.
  const auto cfg = load_controller_config_file(JUGGLER_SOURCE_DIR "/configs/cells/torque.yaml");
  ASSERT_GT(cfg.robot_damping_ratio, 0);
  ControlLaw law(robot7(), cfg);
  JointSample des;
  des.q = home();
  des.qd = JointVector::Constant(0.3);
  RobotState meas;
  meas.q = home();
  JointVector sum = JointVector::Zero();
  law.torque(des, meas, false);  // warm-up
  g_allocations = 0;
  g_counting_on = true;
  t_counting = true;
  for (int i = 0; i < 2000; ++i) {
    meas.q(1) = home()(1) + 1e-4 * i;
    sum += law.torque(des, meas, i % 2 == 0);
  }
  t_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(sum.allFinite());
}

TEST(Allocations, CounterSeesAllocations) {
  t_counting = true;
  auto* p = new std::vector<int>(100);
  t_counting = false;
  EXPECT_GE(g_allocations.load(), 1);
  delete p;
  g_allocations = 0;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

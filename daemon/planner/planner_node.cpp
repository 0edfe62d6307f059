// juggler-planner's node: the LCM edge of the juggle supervisor (juggle_supervisor.hpp), which does the
// planning. Subscribes what a real cell's bus carries: IIWA_STATUS (the driver), CONTROLLER_STATUS and
// BALL_STATE (of the configured source: "perception", or "truth" relayed by the lab), every message checked;
// translates each into a supervisor input and its outputs into PLAN (spline segments in the robot clock,
// gripper events) and BALL_FEED_REQUEST; publishes PLANNER_STATUS and, when started for lockstep,
// LOCKSTEP_ACK.
#include "daemon/planner/planner_node.hpp"

#include <poll.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <juggler/controller_status_t.hpp>
#include <juggler/lockstep_ack_t.hpp>

#include "daemon/bus/checked_subscriptions.hpp"
#include "daemon/bus/datagram_receiver.hpp"
#include "daemon/common/stats.hpp"
#include "daemon/planner/juggle_supervisor.hpp"
#include "daemon/planner/translate.hpp"

namespace juggler::planner {

namespace {

constexpr int64_t kFeedNoticeUs =
    5000;  // [us] a ball asked for leaves the feeder this long after the request

ControllerReport from_lcm(const controller_status_t& m) {
  ControllerReport r;
  r.active = m.lifecycle == controller_status_t::LIFECYCLE_ACTIVE;
  r.holding = m.mode == controller_status_t::MODE_HOLD;
  r.q_finite = true;
  for (int k = 0; k < 7; ++k) {
    r.q(k) = m.desired_position_rad[k];
    r.q_finite = r.q_finite && std::isfinite(r.q(k));
  }
  r.activations = m.activations;
  r.robot_commanding = m.robot_commanding;
  r.plans_rejected = m.plans_rejected;
  r.rejected_plan_id = m.rejected_plan_id;
  r.last_rejection = m.last_rejection;
  r.last_message_rejection = m.last_message_rejection;
  return r;
}

planner_status_t to_lcm(const SupervisorStatus& st, int64_t utime) {
  planner_status_t s{};
  s.utime = utime;
  s.pattern = st.pattern;
  s.num_balls = st.balls;
  s.plans = st.plans;
  s.failures = st.failures;
  s.drops_seen = st.drops_seen;
  s.solve_ms_last = st.solve_ms.empty() ? 0 : st.solve_ms.back();
  s.solve_ms_p50 = stats::percentile(st.solve_ms, 0.5);
  s.solve_ms_p99 = stats::percentile(st.solve_ms, 0.99);
  s.next_catch_utime = to_utime(st.next_catch_s);
  s.next_catch_ball = st.next_catch_ball;
  for (int k = 0; k < 3; ++k) s.next_catch_position[k] = st.next_catch_p(k);
  s.next_release_utime = st.to_release ? to_utime(st.next_release_s) : 0;
  s.next_release_ball = st.to_release ? st.next_release_ball : -1;
  for (int k = 0; k < 3; ++k) s.next_release_velocity[k] = st.to_release ? st.next_release_v(k) : 0.0;
  s.margin_velocity = st.margins[0];
  s.margin_acceleration = st.margins[1];
  s.margin_torque = st.margins[2];
  s.ball_states_rejected = st.ball_states_rejected;
  s.last_message = st.last_message;
  return s;
}

}  // namespace

struct NodeOnBus::Impl {
  Impl(lcm::LCM& bus, const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc,
       const NodeOptions& opt)
      : lcm(bus),
        supervisor(robot, cfg, pc),
        ball_mass_kg(cfg.ball_mass_kg),
        ack(opt.lockstep_ack),
        source(pc.ball_source),
        own_socket(opt.own_socket && bus::DatagramReceiver::supports(pc.lcm_url)),
        filter(own_socket ? nullptr : std::make_unique<bus::ReceiveFilter>(bus, pc.lcm_url)),
        subs(bus, filter.get()) {
    if (own_socket) subs.set_dispatch_only();
    if (ack && !opt.lockstep_lcm_url.empty() && opt.lockstep_lcm_url != pc.lcm_url) {
      ack_own = std::make_unique<lcm::LCM>(opt.lockstep_lcm_url);
      if (!ack_own->good())
        throw std::runtime_error("LCM not available on the lockstep bus " + opt.lockstep_lcm_url);
    }
  }

  // One input in, its outputs out on the bus: feed requests first, then plans.
  void step(const SupervisorInput& in) {
    const auto out = supervisor.step(in);
    for (const auto& f : out.feeds) {
      // The feeder is given notice: the time named is ahead of the request, so the request is there before
      // it (in lockstep the launch then falls on the same instant every run).
      auto m = to_lcm(f, ++feed_id, utime + kFeedNoticeUs);
      lcm.publish("BALL_FEED_REQUEST", &m);
    }
    for (const auto& p : out.plans) {
      auto m = to_lcm(p.plan, p.id, &segment_id, utime, ball_mass_kg);
      lcm.publish("PLAN", &m);
    }
  }

  void on_status(const iiwa_status_t& m) {
    ArmState s;
    const auto why = from_lcm(m, &s);
    if (!why.empty()) {
      spdlog::warn("{}", why);
      return;
    }
    // utime -1: the driver's clock filter has not settled; no robot time to plan on yet (still acknowledged)
    if (s.utime >= 0) {
      utime = s.utime;
      step(ArmClock{s.utime});
    }
    if (!ack) return;
    lockstep_ack_t a;
    a.utime = s.utime;
    a.participant = "planner";
    (ack_own ? *ack_own : lcm).publish("LOCKSTEP_ACK", &a);
  }

  // Ball states of the configured source only (perception's and relayed truth may share the channel).
  void on_balls(const ball_state_t& m) {
    if (m.source == source) step(BallsSeen{from_lcm(m)});
  }

  void publish_status() {
    auto s = to_lcm(supervisor.status(), utime);
    lcm.publish("PLANNER_STATUS", &s);
  }

  lcm::LCM& lcm;
  std::unique_ptr<lcm::LCM>
      ack_own;  // lockstep on a lab bus of its own: LOCKSTEP_ACK goes there (publish only)
  JuggleSupervisor supervisor;
  double ball_mass_kg;
  bool ack;
  std::string source;
  int64_t utime = 0, segment_id = 1, feed_id = 0;
  bool own_socket;
  std::unique_ptr<bus::ReceiveFilter> filter;  // through LCM: only the channels subscribed wake the planner
  juggler::bus::CheckedSubscriptions subs;
  std::unique_ptr<bus::DatagramReceiver> direct;  // its own socket: the channels read by the planner's thread
};

NodeOnBus::NodeOnBus(lcm::LCM& lcm, const RobotDescription& robot, const PlannerConfig& cfg,
                     const ProcessConfig& pc, const NodeOptions& opt)
    : impl_(std::make_unique<Impl>(lcm, robot, cfg, pc, opt)) {
  // Checked subscriptions: a malformed message is counted and dropped, never decoded into the planner.
  auto& subs = impl_->subs;
  Impl* n = impl_.get();
  subs.add<iiwa_status_t>(
      "IIWA_STATUS", [n](const iiwa_status_t& m, const std::string&) { n->on_status(m); }, 1);
  subs.add<controller_status_t>(
      "CONTROLLER_STATUS", [n](const controller_status_t& m, const std::string&) { n->step(from_lcm(m)); });
  subs.add<ball_state_t>(
      "BALL_STATE", [n](const ball_state_t& m, const std::string&) { n->on_balls(m); }, 2);
  if (n->own_socket) n->direct = std::make_unique<bus::DatagramReceiver>(pc.lcm_url, subs.channels());
}

void NodeOnBus::handle(int timeout_ms) {
  Impl& n = *impl_;
  if (!n.direct) {
    n.lcm.handleTimeout(timeout_ms);
    return;
  }
  pollfd p{n.direct->fd(), POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) return;
  n.subs.begin_burst();
  lcm_recv_buf_t rb{};
  const char* channel = nullptr;
  while (n.direct->read(rb, channel)) {
    lcm::ReceiveBuffer b{rb.data, rb.data_size, rb.recv_utime};
    n.subs.dispatch(channel, &b, !n.ack);  // lockstep: every message, in order
  }
}

NodeOnBus::~NodeOnBus() = default;

void NodeOnBus::publish_status() { impl_->publish_status(); }

const std::vector<std::string>& NodeOnBus::channels() const { return impl_->subs.channels(); }

std::string NodeOnBus::receive_filter() const {
  return impl_->direct ? impl_->direct->describe() : impl_->filter->describe();
}

void run_node(lcm::LCM& lcm, const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc,
              const NodeOptions& opt) {
  NodeOptions own = opt;
  own.own_socket = true;  // the process's bus: read by this thread itself where it is udpm
  NodeOnBus node(lcm, robot, cfg, pc, own);
  std::string chs;
  for (const auto& c : node.channels()) chs += " " + c;
  spdlog::info("juggler-planner: {} {} profile, balls from {}; subscribes{}", robot.model, pc.profile,
               pc.ball_source, chs);
  spdlog::info("juggler-planner: {}", node.receive_filter());
  const auto t0 = std::chrono::steady_clock::now();
  auto last_status = t0;
  while (true) {
    node.handle(10);
    const auto t = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(t - last_status).count() >= pc.status_period_s) {
      node.publish_status();
      last_status = t;
    }
    if (opt.duration_s > 0 && std::chrono::duration<double>(t - t0).count() > opt.duration_s) break;
  }
}

}  // namespace juggler::planner

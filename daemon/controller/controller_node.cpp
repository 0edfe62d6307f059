#include "daemon/controller/controller_node.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <juggler/lockstep_ack_t.hpp>
#include <stdexcept>

#include "daemon/common/lcm_url.hpp"
#include "daemon/common/realtime.hpp"
#include "daemon/common/stats.hpp"

namespace juggler::controller {

std::int64_t monotonic_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

void LoopStats::add_period(double us) {
  if (np_ < kN) period_[np_++] = us;
}
void LoopStats::add_compute(double us) {
  if (nc_ < kN) compute_[nc_++] = us;
}

namespace {
// Percentile p (0..1) of the first n values (reorders them; no allocation).
double percentile(std::array<double, 512>& v, int n, double p) {
  return stats::percentile_in_place(v.begin(), v.begin() + n, p);
}
}  // namespace

LoopTiming LoopStats::take() {
  LoopTiming t;
  t.period_us_max = np_ ? *std::max_element(period_.begin(), period_.begin() + np_) : 0;
  t.compute_us_max = nc_ ? *std::max_element(compute_.begin(), compute_.begin() + nc_) : 0;
  t.period_us_p99 = percentile(period_, np_, 0.99);
  t.period_us_p50 = percentile(period_, np_, 0.5);
  t.compute_us_p99 = percentile(compute_, nc_, 0.99);
  t.compute_us_p50 = percentile(compute_, nc_, 0.5);
  np_ = nc_ = 0;
  return t;
}

std::string with_receive_buffer(const std::string& url) { return lcm_url::with_receive_buffer(url, 2 << 20); }

ControllerNode::ControllerNode(const ControllerConfig& config, const RobotDescription& robot)
    : config_(config),
      robot_(robot),
      controller_(config, robot),
      lcm_(with_receive_buffer(config.lcm_url)),
      intake_lcm_(with_receive_buffer(config.lcm_url)),
      command_msg_(make_command_message()),
      report_msg_(make_status_message()),
      gate_(config.first_command_after_s, config.period_us) {
  if (!lcm_.good() || !intake_lcm_.good())
    throw std::runtime_error("LCM failed to start on '" +
                             (config.lcm_url.empty() ? std::string("default URL") : config.lcm_url) +
                             "' (a multicast route is needed: ip route add 224.0.0.0/4 dev lo)");
  // Size the status message once so decoding a well-formed status never allocates.
  status_msg_.num_joints = kNumJoints;
  for (auto* v : {&status_msg_.joint_position_measured, &status_msg_.joint_velocity_estimated,
                  &status_msg_.joint_position_commanded, &status_msg_.joint_position_ipo,
                  &status_msg_.joint_torque_measured, &status_msg_.joint_torque_commanded,
                  &status_msg_.joint_torque_external})
    v->assign(kNumJoints, 0.0);
  if (config.lockstep && !config.lockstep_lcm_url.empty() && config.lockstep_lcm_url != config.lcm_url) {
    ack_lcm_ = std::make_unique<lcm::LCM>(config.lockstep_lcm_url);
    if (!ack_lcm_->good())
      throw std::runtime_error("LCM failed to start on the lockstep bus '" + config.lockstep_lcm_url + "'");
  }
  lockstep_ack_t ack;
  ack.utime = 0;
  ack.participant = "controller";
  ack_bytes_.resize(static_cast<std::size_t>(ack.getEncodedSize()));
  ack.encode(ack_bytes_.data(), 0, static_cast<int>(ack_bytes_.size()));
  // Each receive socket hears only its own channels: the bus's other messages (ball states, commands, the
  // controller's own status) wake no thread here.
  {
    const ThreadPriorityBelow below(19);  // the intake's LCM thread at the intake's priority
    intake_filter_ = std::make_unique<bus::ReceiveFilter>(intake_lcm_, with_receive_buffer(config.lcm_url));
  }
  intake_filter_->allow(kPlanChannel);
  // On udpm the loop reads its statuses from a socket of its own: one wake-up a status, no LCM thread
  // between the socket and the loop (lcm_ then only publishes). Elsewhere (memq) through LCM.
  if (bus::DatagramReceiver::supports(config.lcm_url)) {
    direct_ = std::make_unique<bus::DatagramReceiver>(with_receive_buffer(config.lcm_url),
                                                      std::vector<std::string>{kStatusChannel, kWsgChannel});
  } else {
    filter_ = std::make_unique<bus::ReceiveFilter>(lcm_, with_receive_buffer(config.lcm_url));
    filter_->allow(kStatusChannel);
    filter_->allow(kWsgChannel);
    lcm_subscribe(lcm_.getUnderlyingLCM(), kStatusChannel, &ControllerNode::on_status, this);
    lcm_subscribe(lcm_.getUnderlyingLCM(), kWsgChannel, &ControllerNode::on_wsg, this);
  }
  channels_ = {kStatusChannel, kWsgChannel, kPlanChannel};
}

ControllerNode::~ControllerNode() {
  intake_stop_ = true;
  if (intake_.joinable()) intake_.join();
  PreparedPlan* p = nullptr;
  while (to_loop_.pop(p)) delete p;
  while (from_loop_.pop(p)) delete p;
  while (controller_.take_retired(p)) delete p;
}

void ControllerNode::start_intake() {
  intake_ = std::thread([this] {
    // Below the loop but above ordinary work when permitted: a starved reader would lose a PLAN to a full
    // receive buffer (without its kernel filter the intake socket also gets every status and command).
    // (created by the loop's thread after its real-time set-up: its CPU pinning is not the intake's)
    sched_param sp{};
    sp.sched_priority = std::max(1, config_.rt_priority - 20);
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    cpu_set_t any;
    CPU_ZERO(&any);
    for (int c = 0; c < CPU_SETSIZE && c < static_cast<int>(sysconf(_SC_NPROCESSORS_CONF)); ++c)
      CPU_SET(c, &any);
    pthread_setaffinity_np(pthread_self(), sizeof any, &any);
    intake_loop();
  });
}

namespace {
constexpr std::int64_t kSupersedeUs =
    10'000'000;  //!< [us] a waiting status is superseded by one this much newer at most
}  // namespace

void ControllerNode::on_status(const lcm_recv_buf_t* rbuf, const char*, void* self) {
  auto* n = static_cast<ControllerNode*>(self);
  char why[kReasonLength];
  // Kept for the end of the wake-up only when it is a well-formed status that is newer than the one kept, by
  // less than kSupersedeUs, and a plausible robot state; anything else (malformed, older, far off) is handled
  // at once as it always was.
  const int size = static_cast<int>(rbuf->data_size);
  if (rbuf->data_size > n->status_in_.size() || !check_status_bytes(rbuf->data, size, why, sizeof why))
    return n->handle_status(rbuf);
  // The first status after a wall-clock gap longer than timeouts.status_ms: this process stalled (stopped,
  // starved) and what queued up meanwhile is history. run() then drains until the stream is live.
  if (n->last_status_wall_us_ &&
      monotonic_us() - n->last_status_wall_us_ > 1000 * n->config_.status_timeout_ms)
    n->catching_up_ = true;
  const std::int64_t t = status_utime(rbuf->data);
  if (n->status_in_size_ >= 0) {
    // only a status that is a robot state supersedes the one waiting (garbage would leave it unanswered)
    const std::int64_t ahead = t - status_utime(n->status_in_.data());
    if (ahead <= 0 || ahead > kSupersedeUs || n->status_msg_.decode(rbuf->data, 0, size) != size ||
        !from_lcm(n->status_msg_, n->state_, why, sizeof why) ||
        !n->controller_.plausible(n->state_, why, sizeof why))
      return n->handle_status(rbuf);
    n->controller_.count_backlog_status();  // the one waiting is superseded: never answered
  }
  std::memcpy(n->status_in_.data(), rbuf->data, rbuf->data_size);
  n->status_in_size_ = size;
}

void ControllerNode::on_wsg(const lcm_recv_buf_t* rbuf, const char*, void* self) {
  auto* n = static_cast<ControllerNode*>(self);
  schunk_wsg_status_t m{};
  if (m.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) != static_cast<int>(rbuf->data_size)) {
    n->controller_.reject_message(
        "SCHUNK_WSG_STATUS: cannot decode (wrong type, truncated or trailing bytes)");
  } else if (!std::isfinite(m.actual_position_mm) || !std::isfinite(m.actual_force) ||
             !std::isfinite(m.actual_speed_mm_per_s) || m.utime < 0) {
    n->controller_.reject_message("SCHUNK_WSG_STATUS: non-finite value or negative utime");
  } else {
    n->wsg_msg_ = m;
  }
}

void ControllerNode::handle_status(const lcm_recv_buf_t* rbuf) {
  const std::int64_t t0 = monotonic_us();
  char why[kReasonLength] = "IIWA_STATUS: cannot decode (wrong type or truncated)";
  // Checked before the generated decoder sees it (which would allocate any num_joints, or throw).
  if (!check_status_bytes(rbuf->data, static_cast<int>(rbuf->data_size), why, sizeof why) ||
      status_msg_.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0 ||
      !from_lcm(status_msg_, state_, why, sizeof why)) {
    controller_.reject_message(why);
    return;  // garbage is not a status: it neither feeds the watchdog nor counts as a cycle
  }
  const bool was_open = gate_.open();
  if (!gate_.on_status(state_.utime)) {
    // Not commanding yet: the driver's start guard, or its clock not synced (a restarted driver: what was
    // planned for the old one is dropped; the controller holds the measured pose when the gate opens again).
    if (was_open) controller_.deactivate(Mode::kHold);
    last_status_utime_ = -1;
    last_status_wall_us_ = 0;
    ack_lockstep(state_.utime);
    return;
  }
  if (controller_.unconfirmed_leap(state_.utime, last_status_utime_))
    return;  // nor does one implausible status
  // The robot follows commands (the driver's interpolator position is finite) or not: a robot that stops
  // following (brakes, a fault) drops the plan; the controller holds the measured pose once it follows again.
  controller_.set_robot_commanding(state_.commanding);
  // Missed cycles: periods without a status, from the wall-clock gap (a late status) or from the robot
  // clock's gap (a lost status; in lockstep the wall gap can be short), whichever is larger. In lockstep a
  // long wall gap is the simulation's pace (nothing moved meanwhile), not a missed cycle: the robot clock
  // alone counts.
  std::int64_t missed = 0;
  if (last_status_wall_us_) {
    const double gap = static_cast<double>(t0 - last_status_wall_us_);
    stats_.add_period(gap);
    if (!config_.lockstep) missed = std::llround(gap / config_.period_us) - 1;
  }
  if (last_status_utime_ >= 0 && state_.utime > last_status_utime_)
    missed = std::max<std::int64_t>(
        missed, std::llround((state_.utime - last_status_utime_) / config_.period_us) - 1);
  for (std::int64_t i = 0; i < missed && i < 1000000; ++i) controller_.count_missed_cycle();
  // A status after a gap the timer did not see (this process starved, its timer with it): stale all the same.
  // The robot braked meanwhile (FRI command timeout) while the plan ran on; tracking it now would jerk the
  // arm toward where the plan has got to. Deactivated here, this status re-activates the controller holding
  // the measured pose. (Never in lockstep: watchdog() is off there.)
  if (last_status_wall_us_ && controller_.watchdog(t0, last_status_wall_us_))
    controller_.reject_message(
        "IIWA_STATUS: stale (a status gap longer than timeouts.status_ms); holding where the arm is");
  else if (config_.lockstep && controller_.robot_clock_gap(state_.utime, last_status_utime_))
    controller_.reject_message(
        "IIWA_STATUS: the robot clock jumped beyond timeouts.status_ms (this process stalled); holding where "
        "the arm is");
  last_status_wall_us_ = t0;
  if (!controller_.update(state_, command_)) return;
  last_status_utime_ = state_.utime;
  // Lockstep: CONTROLLER_STATUS on the robot's clock, and before the command that lets time move on, so that
  // the planner reads it at the same instant in every run (on the wall clock it would land anywhere).
  if (config_.lockstep &&
      (last_report_utime_ < 0 ||
       state_.utime - last_report_utime_ >= static_cast<std::int64_t>(1e6 / config_.status_rate_hz))) {
    last_report_utime_ = state_.utime;
    last_report_wall_us_ = t0;
    publish_status();
  }
  // A gripper command due at this instant goes out before the arm's: the arm's command is the answer that
  // lets a lockstep simulation step on, and the gripper's must be in by then (rare: a few a second).
  const int ng = controller_.take_gripper_commands(grip_.data(), static_cast<int>(grip_.size()));
  for (int i = 0; i < ng; ++i) {
    schunk_wsg_command_t g{};
    to_lcm(grip_[i], g);
    const int m = g.encode(buf_.data(), 0, static_cast<int>(buf_.size()));
    if (m > 0)
      lcm_publish(lcm_.getUnderlyingLCM(), "SCHUNK_WSG_COMMAND", buf_.data(), static_cast<unsigned>(m));
  }
  to_lcm(command_, command_msg_);
  const int n = command_msg_.encode(buf_.data(), 0, static_cast<int>(buf_.size()));
  if (n > 0) lcm_publish(lcm_.getUnderlyingLCM(), "IIWA_COMMAND", buf_.data(), static_cast<unsigned>(n));
  stats_.add_compute(static_cast<double>(monotonic_us() - t0));
  // Plans handed over by the intake thread are spliced after the command went out (they take effect from
  // the next status on), so a splice never delays a command.
  PreparedPlan* p = nullptr;
  while (to_loop_.pop(p))
    if (!controller_.submit(p)) from_loop_.push(p);
  while (controller_.take_retired(p)) from_loop_.push(p);
}

void ControllerNode::ack_lockstep(std::int64_t utime) {
  if (!config_.lockstep) return;
  // utime is the first member after the 8-byte fingerprint: big-endian in place, no re-encoding
  for (int i = 0; i < 8; ++i)
    ack_bytes_[8 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(utime) >> (56 - 8 * i));
  lcm_publish((ack_lcm_ ? *ack_lcm_ : lcm_).getUnderlyingLCM(), "LOCKSTEP_ACK", ack_bytes_.data(),
              static_cast<unsigned>(ack_bytes_.size()));
}

void ControllerNode::publish_status() {
  to_lcm(controller_.status(), stats_.take(), report_msg_);
  controller_.reset_interval();
  const int n = report_msg_.encode(buf_.data(), 0, static_cast<int>(buf_.size()));
  if (n > 0) lcm_publish(lcm_.getUnderlyingLCM(), "CONTROLLER_STATUS", buf_.data(), static_cast<unsigned>(n));
}

void ControllerNode::on_timer(std::int64_t now_us) {
  if (last_status_wall_us_ && controller_.watchdog(now_us, last_status_wall_us_))
    controller_.reject_message(
        "IIWA_STATUS: stale (no status for longer than timeouts.status_ms); stopped commanding");
  PreparedPlan* p = nullptr;
  while (controller_.take_retired(p)) from_loop_.push(p);
  // (lockstep: from the statuses while they come, here only after a second without one)
  const std::int64_t every = config_.lockstep && last_report_utime_ >= 0
                                 ? 1000000
                                 : static_cast<std::int64_t>(1e6 / config_.status_rate_hz);
  if (now_us - last_report_wall_us_ >= every) {
    last_report_wall_us_ = now_us;
    publish_status();
  }
}

int ControllerNode::run(const std::atomic<bool>& stop) {
  const int tfd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK);
  if (tfd < 0) throw std::runtime_error("timerfd_create failed");
  itimerspec its{};
  const long period_ns = static_cast<long>(config_.period_us * 1000);
  its.it_interval.tv_sec = period_ns / 1000000000;
  its.it_interval.tv_nsec = period_ns % 1000000000;
  its.it_value = its.it_interval;
  timerfd_settime(tfd, 0, &its, nullptr);
  pollfd fds[2] = {{direct_ ? direct_->fd() : lcm_.getFileno(), POLLIN, 0}, {tfd, POLLIN, 0}};
  while (!stop.load(std::memory_order_relaxed)) {
    const int r = poll(fds, 2, 100);
    if (r < 0) continue;  // EINTR (signals)
    if (fds[0].revents & POLLIN) {
      // Every message already in the socket first, then only the newest IIWA_STATUS is answered: normally
      // there is one; after a stall (this process stopped or starved) the older ones are history, their robot
      // has moved on, and answering each in turn left the commands ~0.4 s behind the robot (a move then drove
      // joint 2 into a speed fault). The skipped ones show as the robot clock's gap (missed cycles, a
      // re-latch past the status timeout).
      take_message();
      pollfd more{fds[0].fd, POLLIN, 0};
      for (int k = 0; k < 100000 && poll(&more, 1, 0) > 0 && (more.revents & POLLIN); ++k)
        if (!take_message()) break;
      if (catching_up_) catch_up(fds[0].fd);
      if (status_in_size_ >= 0) {
        lcm_recv_buf_t rb{};
        rb.data = status_in_.data();
        rb.data_size = static_cast<uint32_t>(status_in_size_);
        status_in_size_ = -1;
        handle_status(&rb);
      }
    }
    if (fds[1].revents & POLLIN) {
      std::uint64_t expirations = 0;
      if (read(tfd, &expirations, sizeof expirations) < 0) expirations = 0;
      on_timer(monotonic_us());
    }
  }
  close(tfd);
  return 0;
}

void ControllerNode::catch_up(int fd) {
  // Back from a stall, the statuses that queued up reach this thread as fast as it reads them (through LCM:
  // as fast as LCM's receive thread reads them from the socket), so an empty socket for a moment is no sign
  // of the live stream. A real driver
  // applies any command that comes, however old the status it answers (drake-iiwa-driver has no expiry), so
  // none may go out for the backlog: keep only the newest until no status has come for half a period (the
  // live stream comes one a period; in lockstep the simulator waits for this answer), for at most
  // timeouts.status_ms.
  catching_up_ = false;
  const std::int64_t end = monotonic_us() + static_cast<std::int64_t>(1000 * config_.status_timeout_ms);
  const long quiet_ns = static_cast<long>(config_.period_us * 500);
  pollfd more{fd, POLLIN, 0};
  while (monotonic_us() < end) {
    const timespec ts{quiet_ns / 1000000000, quiet_ns % 1000000000};
    if (ppoll(&more, 1, &ts, nullptr) <= 0 || !(more.revents & POLLIN)) break;
    take_message();
  }
}

bool ControllerNode::take_message() {
  if (!direct_) return lcm_handle(lcm_.getUnderlyingLCM()) == 0;
  lcm_recv_buf_t rb{};
  const char* channel = nullptr;
  if (!direct_->read(rb, channel)) return false;
  if (std::strcmp(channel, kStatusChannel) == 0)
    on_status(&rb, channel, this);
  else
    on_wsg(&rb, channel, this);
  return true;
}

void ControllerNode::intake_loop() {
  struct Handler {
    ControllerNode* node;
    long rejected = 0;
    void on_plan(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      auto prepared = std::make_unique<PreparedPlan>();
      plan_t msg;
      const std::string bad = check_plan_bytes(rbuf->data, static_cast<int>(rbuf->data_size));
      int decoded = -1;
      if (bad.empty()) {
        try {
          decoded = msg.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size));
        } catch (const std::exception&) {
          decoded = -1;
        }
      }
      prepared->reason = RejectReason::kMalformed;
      if (!bad.empty()) {
        prepared->plan_id = -1;  // not decodable: no id to report
        prepared->rejection = bad;
      } else if (decoded < 0) {
        prepared->plan_id = -1;
        prepared->rejection = "PLAN: cannot decode (wrong type or truncated)";
      } else {
        PlanInput in;
        const auto why = from_lcm(msg, in);
        if (!why.empty()) {
          prepared->plan_id = msg.plan_id;
          prepared->rejection = why;
        } else {
          prepared = prepare_plan(in, node->config_, node->robot_);
        }
      }
      if (!prepared->rejection.empty() && (++rejected <= 10 || rejected % 1000 == 0))
        spdlog::warn("rejected #{}: {}", rejected, prepared->rejection);
      PreparedPlan* raw = prepared.release();
      if (!node->to_loop_.push(raw)) {
        spdlog::warn("plan {} dropped: hand-over queue full", raw->plan_id);
        delete raw;
      }
    }
  } handler{this};
  intake_lcm_.subscribe(kPlanChannel, &Handler::on_plan, &handler);
  while (!intake_stop_) {
    intake_lcm_.handleTimeout(10);
    PreparedPlan* p = nullptr;
    while (from_loop_.pop(p)) delete p;
    const auto path = controller_.fault_recorder().write_pending(config_.fault_dump_dir);
    if (!path.empty()) spdlog::error("fault: the last cycles are in {}", path);
  }
}

}  // namespace juggler::controller

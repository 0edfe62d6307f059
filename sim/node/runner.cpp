#include "sim/node/runner.hpp"

#include <poll.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace juggler::sim {
namespace {

constexpr const char* kArmCommand = "IIWA_COMMAND";
constexpr const char* kWsgCommand = "SCHUNK_WSG_COMMAND";
constexpr const char* kControl = "SIM_CONTROL";
constexpr const char* kAck = "LOCKSTEP_ACK";
constexpr const char* kFeed = "BALL_FEED_REQUEST";

double seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

Runner::Runner(Engine& engine, const std::string& lcm_url, const std::string& lab_url,
               const ClockConfig& clock)
    : engine_(engine),
      lcm_url_(lcm_url),
      lcm_(lcm_url),
      out_(lcm_url),
      lab_in_(&lcm_),
      lab_out_(&out_),
      clock_(clock),
      iiwa_msg_(make_iiwa_status()) {
  if (!lcm_.good() || !out_.good())
    throw std::runtime_error("LCM is not available at '" + lcm_url +
                             "' (udpm needs a multicast route: ip route add 224.0.0.0/4 dev lo)");
  if (!lab_url.empty() && lab_url != lcm_url) {
    lab_own_in_ = std::make_unique<lcm::LCM>(lab_url);
    lab_own_out_ = std::make_unique<lcm::LCM>(lab_url);
    if (!lab_own_in_->good() || !lab_own_out_->good())
      throw std::runtime_error("LCM is not available at the lab bus '" + lab_url + "'");
    lab_in_ = lab_own_in_.get();
    lab_out_ = lab_own_out_.get();
  }
  robot_filter_ = std::make_unique<bus::ReceiveFilter>(lcm_, lcm_url);
  if (lab_own_in_) lab_filter_ = std::make_unique<bus::ReceiveFilter>(*lab_own_in_, lab_url);
  for (const char* ch : {kArmCommand, kWsgCommand}) robot_filter_->allow(ch);
  for (const char* ch : {kControl, kAck}) lab_filter().allow(ch);
  lcm_.subscribe(kArmCommand, &Runner::on_arm_command, this);
  lcm_.subscribe(kWsgCommand, &Runner::on_wsg_command, this);
  lab_in_->subscribe(kControl, &Runner::on_control, this);
  lab_in_->subscribe(kAck, &Runner::on_ack, this);
  if (clock_.lockstep)
    for (const auto& name : clock_.participants) participants_.push_back(Participant{name});
  for (const char* ch : {kArmCommand, kWsgCommand, kControl, kAck}) stats_.rejected[ch] = 0;
}

void Runner::set_inprocess_responder(std::function<ArmCommand(const ArmStatus&)> responder) {
  responder_ = std::move(responder);
  participants_.erase(std::remove_if(participants_.begin(), participants_.end(),
                                     [](const Participant& p) { return p.name == "controller"; }),
                      participants_.end());
}

void Runner::reject(const std::string& channel, const std::string& reason) {
  const int64_t n = ++stats_.rejected[channel];
  stats_.last_rejection = channel + ": " + reason;
  if (n <= 10 || n % 1000 == 0)
    std::fprintf(stderr, "juggler-sim: rejected %s #%lld: %s\n", channel.c_str(), static_cast<long long>(n),
                 reason.c_str());
}

void Runner::answered(Participant& p, int64_t utime) {
  p.answered_utime = std::max(p.answered_utime, utime);
  if (!p.joined || p.absent)
    std::fprintf(stderr, "juggler-sim: lockstep participant '%s' %s at t = %.3f s\n", p.name.c_str(),
                 p.joined ? "is back" : "joined", engine_.utime() * 1e-6);
  p.joined = true;
  p.absent = false;
  p.misses = 0;
}

void Runner::count_arm_command(const std::string& why) {
  if (why.empty()) {
    ++stats_.commands_accepted;
  } else if (engine_.last_ignored() == Engine::Ignored::kStartGuard) {
    ++stats_.commands_guarded;  // drake-iiwa-driver ignores these silently; not a malformed command
  } else if (engine_.last_ignored() == Engine::Ignored::kLate) {
    if (++stats_.commands_late <= 3 ||
        stats_.commands_late % 1000 == 0)  // a stalled client sends them by the hundred
      std::fprintf(stderr, "juggler-sim: ignored late IIWA_COMMAND #%lld: %s\n",
                   static_cast<long long>(stats_.commands_late), why.c_str());
  } else {
    reject(kArmCommand, why);
  }
}

void Runner::on_arm_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  ArmCommand cmd;
  std::string why = decode_arm_command(rbuf->data, static_cast<int>(rbuf->data_size), cmd);
  if (!why.empty()) return reject(channel, why);
  // It answers the status now out (its utime: sim time, or the emulated driver's host clock, -1 at first).
  const bool answers_now = status_out_ && cmd.utime == iiwa_msg_.utime;
  const auto& faults = engine_.config().faults;
  if (drop_packet(engine_.config().seed, DropStream::kCommand, cmd.utime, faults.drop_command_fraction)) {
    // Fault knob: lost on the way in. The controller did answer, so lockstep does not wait for it.
    ++stats_.commands_dropped;
    if (answers_now) {
      answered_now_ = true;
      for (auto& p : participants_)
        if (p.name == "controller") answered(p, engine_.utime());
    }
    return;
  }
  count_arm_command(engine_.submit_arm_command(cmd));
  if (!answers_now) {
    // A controller no longer waited for is back with its first command, whatever status it answers: running
    // on without it, the simulator is ahead of any answer it can give (it would never match the status now
    // out), so from the next status on it is waited for again. (utime -1: nothing answered yet.)
    for (auto& p : participants_)
      if (p.name == "controller" && p.absent) answered(p, -1);
  }
  if (answers_now) {
    answered_now_ = true;
    const Clock::time_point sent_at = pacer_ ? pacer_->last_sent_at() : published_at_;
    if (stats_.answer_us.size() < answer_us_capacity_)
      stats_.answer_us.push_back(static_cast<float>(1e6 * seconds(Clock::now() - sent_at)));
    for (auto& p : participants_)
      if (p.name == "controller") answered(p, engine_.utime());
  }
}

void Runner::on_wsg_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  WsgCommand cmd;
  std::string why = decode_wsg_command(rbuf->data, static_cast<int>(rbuf->data_size), cmd);
  if (why.empty()) why = engine_.submit_wsg_command(cmd);
  if (!why.empty()) reject(channel, why);
}

std::vector<std::string> Runner::receive_filters() const {
  std::vector<std::string> out{robot_filter_->describe()};
  if (lab_filter_) out.push_back(lab_filter_->describe());
  return out;
}

void Runner::enable_feeder() {
  robot_filter_->allow(kFeed);
  lcm_.subscribe(kFeed, &Runner::on_feed_request, this);
  stats_.rejected[kFeed] = 0;
}

void Runner::on_control(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  ControlRequest req;
  const std::string why = decode_control(rbuf->data, static_cast<int>(rbuf->data_size), req);
  if (!why.empty()) return reject(channel, why);
  take_control(channel, req);
}

// A ball asked for by the planner: the feeder launches it as a SIM_CONTROL LAUNCH (at its utime in lockstep).
void Runner::on_feed_request(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  ControlRequest req;
  const std::string why = decode_feed_request(rbuf->data, static_cast<int>(rbuf->data_size), req);
  if (!why.empty()) return reject(channel, why);
  take_control(channel, req);
}

void Runner::take_control(const std::string& channel, const ControlRequest& req) {
  std::string why =
      engine_.check_control(req);  // refuse bad requests now, not when (if ever) their time comes
  if (!why.empty()) return reject(channel, why);
  if (clock_.lockstep && req.utime > engine_.utime()) {
    if (scheduled_.size() >= 1000) return reject(channel, "1000 requests already scheduled");
    // applied at that sim time (deterministic); after those scheduled for the same time
    const auto at =
        std::upper_bound(scheduled_.begin(), scheduled_.end(), req,
                         [](const ControlRequest& a, const ControlRequest& b) { return a.utime < b.utime; });
    scheduled_.insert(at, req);
    return;
  }
  apply_control(req);
}

void Runner::apply_control(const ControlRequest& req) {
  if (req.type == ControlType::kPause) paused_ = true;
  if (req.type == ControlType::kResume) paused_ = false;
  const std::string why = engine_.control(req);
  if (!why.empty()) reject(kControl, why);
  publish_events();
}

void Runner::apply_due_controls() {
  std::size_t n = 0;
  while (n < scheduled_.size() && scheduled_[n].utime <= engine_.utime()) apply_control(scheduled_[n++]);
  scheduled_.erase(scheduled_.begin(), scheduled_.begin() + static_cast<std::ptrdiff_t>(n));
}

void Runner::on_ack(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  int64_t utime = 0;
  std::string name;
  const std::string why = decode_ack(rbuf->data, static_cast<int>(rbuf->data_size), utime, name);
  if (!why.empty()) return reject(channel, why);
  // An answer by the utime of the status now out (the emulated driver's clock: host time, -1 while it
  // settles) answers this instant; any other is sim time (cameras' frames). The controller answers here only
  // while it does not command (the driver's start guard, its clock not synced); its commands answer
  // otherwise.
  const bool answers_now = status_out_ && utime == iiwa_msg_.utime;
  if (!answers_now && utime < 0) return reject(channel, "negative utime " + std::to_string(utime));
  for (auto& p : participants_)
    if (p.name == name) return answered(p, answers_now ? engine_.utime() : utime);
  if (clock_.lockstep) reject(channel, "unknown participant '" + name + "'");
}

template <class Msg>
void Runner::send_robot(const char* channel, const Msg& msg) {
  if (!pacer_) {
    out_.publish(channel, &msg);
    return;
  }
  StatusPacer::Message m{channel, std::vector<uint8_t>(static_cast<std::size_t>(msg.getEncodedSize()))};
  msg.encode(m.bytes.data(), 0, static_cast<int>(m.bytes.size()));
  frame_.push_back(std::move(m));
}

void Runner::start_status_clock() {
  status_lcm_ = std::make_unique<lcm::LCM>(lcm_url_);
  if (!status_lcm_->good()) throw std::runtime_error("LCM is not available at '" + lcm_url_ + "'");
  RealtimeRequest rt;
  rt.priority = clock_.realtime_priority;
  rt.enforce = clock_.realtime_enforce;
  const auto period = std::chrono::microseconds(engine_.period_us());
  pacer_ = std::make_unique<StatusPacer>(
      [this](const StatusPacer::Message& m) {
        status_lcm_->publish(m.channel, m.bytes.data(), static_cast<unsigned int>(m.bytes.size()));
      },
      period, rt);
  std::fprintf(stderr, "juggler-sim: status clock %s\n", pacer_->start(Clock::now() + period).c_str());
  // The schedule starts once the thread is up: its set-up (locking the process's memory) takes tens of ms.
  pacer_->rebase(Clock::now() + period);
}

void Runner::publish_outputs() {
  to_lcm(engine_.arm_status(), iiwa_msg_);
  to_lcm(engine_.wsg_status(), wsg_msg_);
  published_at_ = Clock::now();
  answered_now_ = false;
  if (drop_decided_utime_ != engine_.utime()) {  // one decision per status time (re-publishing keeps it)
    drop_decided_utime_ = engine_.utime();
    if (drop_packet(engine_.config().seed, DropStream::kStatus, engine_.utime(),
                    engine_.config().faults.drop_status_fraction)) {
      dropped_utime_ = engine_.utime();
      ++stats_.statuses_dropped;
    }
  }
  status_out_ = !status_dropped_now() && engine_.publishes_status();
  if (status_out_) {
    send_robot("IIWA_STATUS", iiwa_msg_);
    if (engine_.emulates_driver()) {  // drake-iiwa-driver publishes its clock telemetry after every status
      telemetry_msg_.host_utime = engine_.driver().host_utime();
      telemetry_msg_.iiwa_utime = engine_.driver().robot_utime();
      telemetry_msg_.estimated_dt_host_minus_iiwa = engine_.driver().estimated_offset_us();
      send_robot("IIWA_STATUS_TELEMETRY", telemetry_msg_);
    }
  }
  if (engine_.wsg_status_due()) send_robot("SCHUNK_WSG_STATUS", wsg_msg_);
  if (pacer_) {  // the statuses leave at this period's deadline, on the status clock's thread
    pacer_->submit(std::move(frame_));
    frame_.clear();
    stats_.overruns = pacer_->late();
  }
  if (publish_truth_) {
    to_lcm(engine_.utime(), engine_.balls(), truth_msg_);
    lab_out_->publish("BALL_TRUTH", &truth_msg_);
  }
  if (publish_truth_states_) {
    to_ball_states(engine_.utime(), engine_.balls(), truth_states_msg_);
    out_.publish("BALL_STATE", &truth_states_msg_);
  }
  publish_fri_state(false);
  publish_events();
  if (responder_) {
    count_arm_command(engine_.submit_arm_command(responder_(engine_.arm_status())));
    answered_now_ = true;
  }
}

void Runner::publish_events() {
  for (const auto& e : engine_.take_events()) {
    to_lcm(e, event_msg_);
    lab_out_->publish("SIM_EVENT", &event_msg_);
  }
}

void Runner::publish_fri_state(bool force) {
  const FriState& s = engine_.fri_state();
  const bool changed = s.session != last_fri_.session || s.quality != last_fri_.quality ||
                       s.mode != last_fri_.mode || s.brakes != last_fri_.brakes || s.fault != last_fri_.fault;
  if (!force && !changed && last_fri_utime_ >= 0 && engine_.utime() - last_fri_utime_ < 10000) return;
  to_lcm(s, fri_msg_);
  fri_msg_.utime = engine_.utime();
  lab_out_->publish("IIWA_FRI_STATE", &fri_msg_);
  last_fri_ = s;
  last_fri_utime_ = engine_.utime();
}

void Runner::publish_sim_status(bool force) {
  const auto now = Clock::now();
  if (!force && now - last_sim_status_wall_ < std::chrono::milliseconds(100)) return;
  sim_status_t m;
  m.utime = engine_.utime();
  m.lockstep = clock_.lockstep;
  m.paused = paused_;
  const double wall = seconds(now - last_sim_status_wall_);
  m.realtime_factor = wall > 0 ? (engine_.utime() - last_sim_status_utime_) * 1e-6 / wall : 0;
  m.steps = engine_.steps();
  m.overruns = stats_.overruns;
  m.commands_accepted = stats_.commands_accepted;
  m.commands_guarded = stats_.commands_guarded;
  m.commands_late = stats_.commands_late;
  m.lockstep_timeouts = stats_.lockstep_timeouts;
  m.statuses_dropped = stats_.statuses_dropped;
  m.commands_dropped = stats_.commands_dropped;
  m.releases_perturbed = engine_.releases_perturbed();
  for (const auto& [ch, n] : stats_.rejected) {
    m.rejected_channel.push_back(ch);
    m.rejected_count.push_back(n);
  }
  m.num_rejected = static_cast<int32_t>(m.rejected_channel.size());
  m.last_rejection = stats_.last_rejection;
  lab_out_->publish("SIM_STATUS", &m);
  last_sim_status_wall_ = now;
  last_sim_status_utime_ = engine_.utime();
}

int Runner::handle_ready(const timespec* timeout) {
  pollfd p[2] = {{lcm_.getFileno(), POLLIN, 0}, {lab_in_->getFileno(), POLLIN, 0}};
  const nfds_t n = lab_in_ == &lcm_ ? 1 : 2;
  if (ppoll(p, n, timeout, nullptr) <= 0) return 0;
  int handled = 0;
  if (p[0].revents & POLLIN) handled += lcm_.handle() == 0;
  if (n == 2 && (p[1].revents & POLLIN)) handled += lab_in_->handle() == 0;
  return handled;
}

bool Runner::serve_until(Clock::time_point deadline, const bool* done) {
  for (;;) {
    if (stop_) return false;
    if (done && *done) return true;
    const auto now = Clock::now();
    if (now >= deadline) return true;
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count();
    const timespec ts{static_cast<time_t>(left / 1000000000), static_cast<long>(left % 1000000000)};
    handle_ready(&ts);
  }
}

bool Runner::pace_while_absent(Clock::duration period) {
  bool absent = false;
  for (const auto& p : participants_) absent |= p.absent;
  if (!absent) {
    absent_pace_ = {};
    return true;
  }
  // No longer waited for, a participant is back when it answers again; it lives on the wall clock (a
  // controller catching up after a stall waits for a quiet moment in the stream), and a simulation racing
  // ahead at the machine's speed would leave it behind for seconds of simulated time. So until it is back
  // time runs as on the robot: one period a period.
  if (absent_pace_ == Clock::time_point{}) absent_pace_ = Clock::now();
  absent_pace_ += period;
  return serve_until(absent_pace_);
}

bool Runner::all_answered() const {
  for (const auto& p : participants_)
    if (!p.absent && p.answered_utime < engine_.utime()) return false;
  return true;
}

void Runner::wait_for_answers() {
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(clock_.lockstep_timeout_s));
  if (status_dropped_now() || (all_answered() && engine_.utime() % (10 * engine_.period_us()) == 0)) {
    // A dropped status (fault knob) is answered by nobody: step on as if the answers were missing.
    // Nobody to wait for: still take SIM_CONTROL and commands, without blocking (every 10 periods).
    const timespec zero{0, 0};
    int budget = 256;
    while (!stop_ && budget-- > 0 && handle_ready(&zero) > 0) {
    }
    return;
  }
  auto deadline = Clock::now() + timeout;
  while (!stop_ && !all_answered()) {
    const auto now = Clock::now();
    if (now >= deadline) {
      bool waiting_for_join = false;
      for (const auto& q : participants_) waiting_for_join |= !q.joined && q.answered_utime < engine_.utime();
      if (waiting_for_join) {  // nobody has answered yet: wait on, re-publishing the status for late joiners
        publish_outputs();
        publish_sim_status(false);
        deadline = Clock::now() + timeout;
        continue;
      }
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count();
    const timespec ts{static_cast<time_t>(left / 1000000000), static_cast<long>(left % 1000000000)};
    handle_ready(&ts);
  }
  for (auto& p : participants_) {
    if (p.absent || p.answered_utime >= engine_.utime()) continue;
    ++stats_.lockstep_timeouts;
    if (++p.misses >= clock_.lockstep_drop_after) {
      p.absent = true;
      std::fprintf(stderr, "juggler-sim: lockstep participant '%s' missed %d answers; not waiting for it\n",
                   p.name.c_str(), p.misses);
    }
  }
}

int Runner::run() {
  const auto start = Clock::now();
  const int64_t start_utime = engine_.utime();
  last_sim_status_wall_ = start;
  last_sim_status_utime_ = start_utime;
  const int64_t end_utime =
      clock_.duration_s > 0 ? start_utime + static_cast<int64_t>(clock_.duration_s * 1e6) : -1;
  const auto margin = std::chrono::microseconds(clock_.realtime_step_margin_us);
  const auto period = std::chrono::microseconds(engine_.period_us());
  if (!clock_.lockstep) start_status_clock();
  while (!stop_) {
    if (paused_) {
      publish_sim_status(false);
      if (!serve_until(Clock::now() + std::chrono::milliseconds(5))) break;
      if (pacer_) pacer_->rebase(Clock::now() + period);
      continue;
    }
    const auto p0 = Clock::now();
    publish_outputs();
    publish_sim_status(false);
    stats_.publish_s += seconds(Clock::now() - p0);
    if (end_utime >= 0 && engine_.utime() >= end_utime) break;
    if (clock_.lockstep) {
      bool joining = false;
      for (const auto& p : participants_) joining |= !p.joined && !p.absent;
      const auto w0 = Clock::now();
      wait_for_answers();
      (joining ? stats_.join_wait_s : stats_.wait_s) += seconds(Clock::now() - w0);
      if (!pace_while_absent(period)) break;
    } else if (!serve_until(pacer_->deadline_ahead(0) - margin, &answered_now_)) {
      break;  // real time: the period's physics starts once the controller has answered, or at the margin
    }
    apply_due_controls();
    if (paused_) continue;
    const auto s0 = Clock::now();
    engine_.step_period();
    ++stats_.periods;
    const auto s1 = Clock::now();
    stats_.physics_s += seconds(s1 - s0);
    // CAMERA HOOK: after a physics period, render every camera whose frame is due at engine_.utime()
    // (sim time, each camera's rate_hz) and publish CAMERA_<name>; sim/cameras/ wires itself in here.
    if (camera_hook_) {
      camera_hook_(engine_.utime());
      stats_.cameras_s += seconds(Clock::now() - s1);
    }
    publish_events();
  }
  if (pacer_) {
    pacer_->stop(!stop_);  // at the end of the run's duration the last statuses still leave
    stats_.overruns = pacer_->late();
    stats_.status_clock = pacer_->timing();
  }
  publish_fri_state(true);
  publish_sim_status(true);
  stats_.wall_s = seconds(Clock::now() - start);
  stats_.sim_s = (engine_.utime() - start_utime) * 1e-6;
  return 0;
}

}  // namespace juggler::sim

// The juggler-sim process loop: publishes the engine's outputs on LCM, takes commands, and advances the
// engine on a real-time or a lockstep clock (protocol in docs/sim.md).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "daemon/bus/receive_filter.hpp"
#include "sim/engine/engine.hpp"
#include "sim/node/status_pacer.hpp"
#include "sim/node/translate.hpp"

namespace juggler::sim {

//! Counters of one run.
struct RunStats {
  int64_t periods = 0;               //!< FRI periods stepped
  double wall_s = 0;                 //!< [s] wall time of run()
  double sim_s = 0;                  //!< [s] sim time advanced
  int64_t overruns = 0;              //!< real time: statuses ready only after their deadline (sent late)
  StatusPacer::Timing status_clock;  //!< real time: how the status clock kept its deadlines
  int64_t lockstep_timeouts = 0;     //!< lockstep: answers that did not come within the wait timeout
  int64_t commands_accepted = 0;
  int64_t commands_guarded = 0;  //!< ignored by the start command guard
  int64_t commands_late = 0;     //!< ignored: they answer a status older than fri.command_max_age_ms
  int64_t statuses_dropped = 0;  //!< IIWA_STATUS not sent (faults.drop_status_fraction)
  int64_t commands_dropped = 0;  //!< IIWA_COMMAND received and ignored (faults.drop_command_fraction)
  std::map<std::string, int64_t> rejected;  //!< per channel
  std::string last_rejection;
  std::vector<float> answer_us;  //!< lockstep: wall time from status publish to the controller's answer
  double wait_s = 0;             //!< [s] wall time spent waiting for lockstep answers, once all had joined
  //! [s] lockstep: wall time waiting for the participants' first answers (their processes starting); not in
  //! wait_s
  double join_wait_s = 0;
  //! Simulated seconds per wall second once every participant had joined (the pace of the run itself).
  double steady_realtime_factor() const {
    const double w = wall_s - join_wait_s;
    return w > 0 ? sim_s / w : 0;
  }
  double physics_s = 0;  //!< [s] wall time in the engine's periods (physics and the emulated drivers)
  double publish_s = 0;  //!< [s] wall time encoding and publishing (or handing over) each period's outputs
  double cameras_s = 0;  //!< [s] wall time in the camera hook (rendering, in lockstep)
};

//! Runs an Engine on an LCM bus.
class Runner {
 public:
  //! Two buses. The robot bus (`lcm_url`, "" = default) carries what a real cell has: the drivers' channels
  //! (IIWA_STATUS, IIWA_STATUS_TELEMETRY, SCHUNK_WSG_STATUS out; IIWA_COMMAND, SCHUNK_WSG_COMMAND in), the
  //! cameras, the relayed true balls (BALL_STATE) and BALL_FEED_REQUEST. The lab bus (`lab_url`; "" or the
  //! same URL: one bus for both) carries what exists only because the world is simulated: SIM_STATUS,
  //! SIM_EVENT, BALL_TRUTH, IIWA_FRI_STATE out; SIM_CONTROL and LOCKSTEP_ACK in. Each bus has a subscribing
  //! instance and a publish-only one (measured: publishing through an instance with a receive socket costs
  //! about twice as much). Throws std::runtime_error if LCM is not available.
  Runner(Engine& engine, const std::string& lcm_url, const std::string& lab_url, const ClockConfig& clock);

  //! Answers every status in-process instead of a controller over LCM (benchmarks).
  void set_inprocess_responder(std::function<ArmCommand(const ArmStatus&)> responder);
  //! Keep the first n answer times in stats().answer_us.
  void record_answer_times(std::size_t n) { answer_us_capacity_ = n; }
  //! Publish BALL_TRUTH every period (default true).
  void set_publish_ball_truth(bool on) { publish_truth_ = on; }
  //! Also publish the true balls as BALL_STATE (source "truth") every period: the lab's ground-truth adapter.
  void set_publish_truth_states(bool on) { publish_truth_states_ = on; }
  //! Serve BALL_FEED_REQUEST: launch each requested ball (the lab's ball feeder; SIM_CONTROL LAUNCH
  //! semantics).
  void enable_feeder();
  //! Called after every physics period with the sim time [us] (the CAMERA HOOK; sim/cameras renders there).
  void set_camera_hook(std::function<void(int64_t utime)> hook) { camera_hook_ = std::move(hook); }
  //! Runs until the configured duration of sim time or request_stop(); returns 0.
  int run();
  //! Async-signal-safe stop request.
  void request_stop() { stop_ = true; }
  const RunStats& stats() const { return stats_; }
  //! What its receive sockets let through in the kernel (daemon/bus/receive_filter.hpp).
  std::vector<std::string> receive_filters() const;
  //! The robot bus's publish-only LCM instance (thread-safe publishing; cameras publish through it).
  lcm::LCM& publisher() { return out_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Participant {
    std::string name;
    int64_t answered_utime = -1;
    int misses = 0;
    bool joined = false;  // answered at least once (before that, the sim waits without a timeout)
    bool absent = false;  // dropped after lockstep_drop_after consecutive timeouts
  };

  void on_arm_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_wsg_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_control(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_feed_request(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void take_control(const std::string& channel, const ControlRequest& req);
  void on_ack(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void reject(const std::string& channel, const std::string& reason);
  //! Counts the outcome of one submit_arm_command: accepted, ignored (start guard, late) or rejected.
  void count_arm_command(const std::string& why);
  void answered(Participant& p, int64_t utime);
  void apply_control(const ControlRequest& req);
  void apply_due_controls();
  void publish_outputs();
  //! A robot-bus output of this period: into the status clock's frame in real time, published now in
  //! lockstep.
  template <class Msg>
  void send_robot(const char* channel, const Msg& msg);
  void start_status_clock();
  void publish_events();
  void publish_fri_state(bool force);
  void publish_sim_status(bool force);
  //! Handles LCM until `deadline` or, if `done` is given, until *done turns true; false if stop requested.
  bool serve_until(Clock::time_point deadline, const bool* done = nullptr);
  //! Waits up to `timeout` (nullptr: none) for a message on either bus and handles what is ready, one message
  //! per bus; returns how many it handled.
  int handle_ready(const timespec* timeout);
  bool all_answered() const;
  //! Lockstep: while a participant is not waited for, waits out the period on the wall clock (1x); false on
  //! a stop request.
  bool pace_while_absent(Clock::duration period);
  bool status_dropped_now() const { return dropped_utime_ == engine_.utime(); }
  bool status_out_ = false;  // the IIWA_STATUS of this period went out (not dropped, the driver runs)
  void wait_for_answers();

  Engine& engine_;
  std::string lcm_url_;
  lcm::LCM lcm_;                                        // robot bus: subscriptions
  lcm::LCM out_;                                        // robot bus: publishing only
  std::unique_ptr<lcm::LCM> lab_own_in_, lab_own_out_;  // the lab bus when it has a URL of its own
  lcm::LCM* lab_in_;   // lab bus: subscriptions (lcm_ when both buses are one)
  lcm::LCM* lab_out_;  // lab bus: publishing only (out_ when both buses are one)
  // Only the channels the simulator reads wake its receive threads (its own statuses and ball streams not).
  std::unique_ptr<bus::ReceiveFilter> robot_filter_, lab_filter_;
  bus::ReceiveFilter& lab_filter() { return lab_filter_ ? *lab_filter_ : *robot_filter_; }
  ClockConfig clock_;
  std::function<ArmCommand(const ArmStatus&)> responder_;
  std::function<void(int64_t)> camera_hook_;
  std::vector<Participant> participants_;
  std::vector<ControlRequest> scheduled_;  // SIM_CONTROL with a future utime (lockstep)
  std::atomic<bool> stop_{false};
  bool paused_ = false;
  bool publish_truth_ = true, publish_truth_states_ = false;
  std::size_t answer_us_capacity_ = 0;
  Clock::time_point published_at_;        // lockstep: when this period's status was published
  std::unique_ptr<lcm::LCM> status_lcm_;  // real time: the status clock's own publish-only instance
  std::unique_ptr<StatusPacer> pacer_;    // real time: sends the statuses at their deadlines
  StatusPacer::Frame frame_;              // real time: this period's robot-bus statuses, being built
  bool answered_now_ = false;             // the controller has answered the status now out
  Clock::time_point absent_pace_{};       // lockstep with a participant absent: the next period's wall time
  Clock::time_point last_sim_status_;
  int64_t last_sim_status_utime_ = 0;
  Clock::time_point last_sim_status_wall_;
  int64_t last_fri_utime_ = -1;
  int64_t drop_decided_utime_ = -1;  // the status of this utime has had its drop decision
  int64_t dropped_utime_ = -1;       // the status of this utime was dropped (nobody is waited for then)
  FriState last_fri_;
  ball_state_t truth_states_msg_;
  RunStats stats_;

  iiwa_status_t iiwa_msg_;
  schunk_wsg_status_t wsg_msg_;
  ball_truth_t truth_msg_;
  fri_state_t fri_msg_;
  iiwa_status_telemetry_t telemetry_msg_{};
  sim_event_t event_msg_;
};

}  // namespace juggler::sim

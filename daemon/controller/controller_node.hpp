// The juggler-controller process loop: one thread poll()s its status socket (on udpm read by the loop
// itself, daemon/bus/datagram_receiver.hpp; else LCM's file descriptor) and a timerfd (the
// watchdog at the fixed rate); each IIWA_STATUS is answered with one IIWA_COMMAND of the same utime.
// PLAN messages are decoded and prepared by a second, non-real-time intake thread (its own LCM instance,
// whose kernel filter passes PLAN alone) and handed over through lock-free SPSC queues; that thread also
// frees retired plans and writes fault dumps.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon/bus/datagram_receiver.hpp"
#include "daemon/bus/receive_filter.hpp"
#include "daemon/controller/command_gate.hpp"
#include "daemon/controller/controller.hpp"
#include "daemon/controller/spsc_queue.hpp"
#include "daemon/controller/translate.hpp"

namespace juggler::controller {

//! Wall-clock statistics over fixed rings (real-time safe).
class LoopStats {
 public:
  void add_period(double us);   //!< status-to-status period [us]
  void add_compute(double us);  //!< status receipt to command sent [us]
  LoopTiming take();            //!< percentiles of the interval, then reset

 private:
  static constexpr int kN = 512;
  std::array<double, kN> period_{}, compute_{};
  int np_ = 0, nc_ = 0;
};

//! The process: LCM wiring, the loop thread and the intake thread.
class ControllerNode {
 public:
  //! Throws std::runtime_error when LCM cannot start.
  ControllerNode(const ControllerConfig& config, const RobotDescription& robot);
  ~ControllerNode();
  //! Starts the intake thread (call before apply_realtime so it does not inherit SCHED_FIFO).
  void start_intake();
  //! Runs the loop in the calling thread until `stop` becomes true; returns the exit code.
  int run(const std::atomic<bool>& stop);
  Controller& controller() { return controller_; }
  //! The channels this process subscribes to (a robot-side process hears only what a real cell carries).
  const std::vector<std::string>& channels() const { return channels_; }
  //! What its two receive sockets let through in the kernel (daemon/bus/receive_filter.hpp).
  std::vector<std::string> receive_filters() const {
    return {direct_ ? direct_->describe() : filter_->describe(), intake_filter_->describe()};
  }

 private:
  static void on_status(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  static void on_wsg(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  void handle_status(const lcm_recv_buf_t* rbuf);
  void on_timer(std::int64_t now_us);
  void publish_status();
  //! After a stall: drains the statuses that queued up, keeping the newest (see the definition).
  void catch_up(int fd);
  //! Lockstep: answers a status it does not command on (the gate is closed) with LOCKSTEP_ACK.
  void ack_lockstep(std::int64_t utime);
  void intake_loop();
  //! Handles one status or gripper status if one is queued (through LCM: waits for one); false if none.
  bool take_message();

  static constexpr const char* kPlanChannel = "PLAN";
  static constexpr const char* kStatusChannel = "IIWA_STATUS";
  static constexpr const char* kWsgChannel = "SCHUNK_WSG_STATUS";
  std::vector<std::string> channels_;
  ControllerConfig config_;
  RobotDescription robot_;
  Controller controller_;
  lcm::LCM lcm_;
  lcm::LCM intake_lcm_;
  std::unique_ptr<bus::DatagramReceiver> direct_;               // udpm: the loop reads its statuses itself
  std::unique_ptr<bus::ReceiveFilter> filter_, intake_filter_;  // only their channels wake them
  iiwa_status_t status_msg_;
  iiwa_command_t command_msg_;
  schunk_wsg_status_t wsg_msg_{};
  controller_status_t report_msg_;
  RobotState state_;
  Command command_;
  std::array<std::uint8_t, 4096> buf_{};
  //! the newest IIWA_STATUS of a wake-up, answered once the socket is drained (older ones are history)
  std::array<std::uint8_t, 4096> status_in_{};
  int status_in_size_ = -1;
  bool catching_up_ = false;  //!< a status came after a stall: drain the backlog before answering (catch_up)
  std::array<GripperCommand, 8> grip_{};
  LoopStats stats_;
  CommandGate gate_;
  std::unique_ptr<lcm::LCM>
      ack_lcm_;  // lockstep on a lab bus of its own: LOCKSTEP_ACK goes there (publish only)
  std::vector<std::uint8_t>
      ack_bytes_;  // lockstep: LOCKSTEP_ACK from "controller", encoded once, utime patched
  std::int64_t last_status_wall_us_ = 0;
  std::int64_t last_status_utime_ = -1;  // [us] robot clock of the newest status answered
  std::int64_t last_report_wall_us_ = 0;
  std::int64_t last_report_utime_ = -1;  // lockstep: the robot time of the last CONTROLLER_STATUS
  SpscQueue<PreparedPlan*, 16> to_loop_;
  SpscQueue<PreparedPlan*, 64> from_loop_;
  std::atomic<bool> intake_stop_{false};
  std::thread intake_;
};

//! The LCM URL with a 2 MiB receive buffer for udpm (empty: $LCM_DEFAULT_URL, else LCM's default).
std::string with_receive_buffer(const std::string& url);

//! Monotonic wall clock [us] (CLOCK_MONOTONIC).
std::int64_t monotonic_us();

}  // namespace juggler::controller

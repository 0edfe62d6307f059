// juggler-planner's node on the LCM bus: subscriptions (checked), the planning state machine, PLAN and
// PLANNER_STATUS out. The math it calls (Planner, trajopt, ballistics) knows no LCM.
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "daemon/planner/planner_config.hpp"

namespace juggler::planner {

//! What the command line picks beyond the configuration.
struct NodeOptions {
  bool lockstep_ack = false;     //!< answer every IIWA_STATUS with LOCKSTEP_ACK (participant "planner")
  double duration_s = 0;         //!< [s] wall time to run (0: until killed)
  std::string lockstep_lcm_url;  //!< the lab bus for LOCKSTEP_ACK (empty: the planner's bus)
  bool own_socket = false;  //!< on udpm, read the channels from a socket of its own (one wake-up a message)
};

//! The planner attached to `lcm`: its checked subscriptions and its state. Handling `lcm` drives it (PLAN,
//! LOCKSTEP_ACK and launches go out on `lcm`); publish_status() sends PLANNER_STATUS. A replay drives it on
//! memq://.
class NodeOnBus {
 public:
  NodeOnBus(lcm::LCM& lcm, const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc,
            const NodeOptions& opt);
  ~NodeOnBus();
  NodeOnBus(const NodeOnBus&) = delete;
  NodeOnBus& operator=(const NodeOnBus&) = delete;
  void publish_status();
  //! The channels it subscribes: what a real cell's bus carries, no simulator channel.
  const std::vector<std::string>& channels() const;
  //! How it reads the bus: its own socket, or LCM's and what that lets through in the kernel.
  std::string receive_filter() const;
  //! Handles what has come, waiting at most `timeout_ms` for the first message.
  void handle(int timeout_ms);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! Runs the planner on `lcm` (good()) with the robot, configuration and process settings given; returns after
//! `opt.duration_s` of wall time, or never. Throws on a start-up error.
void run_node(lcm::LCM& lcm, const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc,
              const NodeOptions& opt);

}  // namespace juggler::planner

// LCM <-> engine translation for juggler-sim. Decoding never throws and never trusts sizes: a bad message
// gives a reason string naming what was wrong.
#pragma once

#include <juggler/ball_feed_request_t.hpp>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/iiwa_status_telemetry_t.hpp>
#include <juggler/lockstep_ack_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_control_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>
#include <string>
#include <vector>

#include "sim/engine/sim_types.hpp"

namespace juggler::sim {

//! IIWA_COMMAND bytes -> ArmCommand; "" or the reason (fingerprint, sizes, truncation).
std::string decode_arm_command(const void* data, int size, ArmCommand& out);
//! SCHUNK_WSG_COMMAND bytes -> WsgCommand; "" or the reason.
std::string decode_wsg_command(const void* data, int size, WsgCommand& out);
//! SIM_CONTROL bytes -> ControlRequest; "" or the reason.
std::string decode_control(const void* data, int size, ControlRequest& out);
//! BALL_FEED_REQUEST bytes -> a launch at the request's utime (the lab's ball feeder); "" or the reason.
std::string decode_feed_request(const void* data, int size, ControlRequest& out);
//! LOCKSTEP_ACK bytes -> (utime, participant); "" or the reason.
std::string decode_ack(const void* data, int size, int64_t& utime, std::string& participant);

//! Fills a pre-sized (7 joints) iiwa_status_t; allocation-free once sized.
void to_lcm(const ArmStatus& s, iiwa_status_t& out);
//! A 7-joint iiwa_status_t with every array sized.
iiwa_status_t make_iiwa_status();
void to_lcm(const WsgStatus& s, schunk_wsg_status_t& out);
void to_lcm(const FriState& s, fri_state_t& out);
void to_lcm(int64_t utime, const std::vector<BallState>& balls, ball_truth_t& out);
void to_lcm(const SimEvent& e, sim_event_t& out);
//! The true balls as BALL_STATE (source "truth", no covariance): those in flight and in the gripper (the
//! lab's ground-truth adapter: a robot-side reader sees what perception would give, exactly).
void to_ball_states(int64_t utime, const std::vector<BallState>& balls, ball_state_t& out);

//! An iiwa_command_t from an ArmCommand (for responders and tests).
iiwa_command_t to_lcm(const ArmCommand& c);

}  // namespace juggler::sim

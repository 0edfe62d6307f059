// LCM <-> controller core translation (the process's edge). Status/command/WSG/CONTROLLER_STATUS translation
// is real-time safe once the messages are sized by the make_* functions; PLAN translation allocates (intake
// thread only).
#pragma once

#include <juggler/controller_status_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/plan_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>

#include "daemon/controller/controller_types.hpp"
#include "daemon/controller/plan.hpp"

namespace juggler::controller {

//! Loop timing over one report interval (wall clock), filled by the process.
struct LoopTiming {
  double period_us_p50 = 0, period_us_p99 = 0, period_us_max = 0;     //!< [us] status-to-status
  double compute_us_p50 = 0, compute_us_p99 = 0, compute_us_max = 0;  //!< [us] status receipt to command sent
};

//! Real-time: IIWA_STATUS -> RobotState; false with the reason in `why` on wrong sizes, a negative utime
//! or a non-finite value in any field.
bool from_lcm(const iiwa_status_t& m, RobotState& out, char* why, int why_len);
//! Real-time: checks IIWA_STATUS bytes before decoding (fingerprint, num_joints = 7, exact length), so the
//! generated decoder never allocates or throws; false with the reason in `why`.
bool check_status_bytes(const void* data, int size, char* why, int why_len);
//! utime of a status that passed check_status_bytes (read from its bytes, nothing decoded).
std::int64_t status_utime(const void* data);
//! Not real-time: checks PLAN bytes before decoding (fingerprint, every count fits the remaining bytes), so
//! the generated decoder never allocates more than the message holds; "" or the reason.
std::string check_plan_bytes(const void* data, int size);
//! An IIWA_COMMAND sized for torque mode (7 positions, 7 torques).
iiwa_command_t make_command_message();
//! Real-time: Command -> IIWA_COMMAND (sized by make_command_message).
void to_lcm(const Command& c, iiwa_command_t& m);
//! Real-time: GripperCommand -> SCHUNK_WSG_COMMAND.
void to_lcm(const GripperCommand& g, schunk_wsg_command_t& m);
//! A CONTROLLER_STATUS whose strings have room for any reason (no allocation when filled).
controller_status_t make_status_message();
//! Real-time: ControllerStatus + timing -> CONTROLLER_STATUS (sized by make_status_message).
void to_lcm(const ControllerStatus& s, const LoopTiming& t, controller_status_t& m);
//! Not real-time: PLAN -> PlanInput; "" or the reason it cannot be read (e.g. an unknown event kind).
std::string from_lcm(const plan_t& m, PlanInput& out);
//! Not real-time: PlanInput -> PLAN (test programs and tools publish plans with it).
plan_t to_lcm(const PlanInput& in);

}  // namespace juggler::controller

// The FRI session of the simulated robot, as drake-iiwa-driver sees it: MONITORING_READY until commands
// arrive steadily, then COMMANDING_ACTIVE; a command timeout or a fault puts the brakes on and returns to
// MONITORING_READY. Pure logic on sim time; no physics, no LCM.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "sim/engine/sim_config.hpp"
#include "sim/engine/sim_types.hpp"

namespace juggler::sim {

//! Session state machine and connection quality.
class FriSession {
 public:
  explicit FriSession(const FriConfig& cfg);

  //! Back to MONITORING_READY with the brakes on; the start guard runs again from now; clears faults.
  void reset(int64_t now_us);
  //! A valid command arrived at sim time now; "" if it may be used, else why not (start guard, fault).
  std::string on_command(int64_t now_us, CommandMode mode);

  //! What update() changed.
  struct Transition {
    bool activated = false;  //!< entered COMMANDING_ACTIVE (brakes released)
    bool timed_out = false;  //!< command timeout: brakes on, back to MONITORING_READY
    bool changed = false;    //!< session state, mode or quality changed
  };
  //! Once per period before stepping; `fresh`: a command was accepted since the last update.
  Transition update(int64_t now_us, bool fresh);
  //! Latched fault (until reset): brakes on, MONITORING_READY.
  void fault(Fault f, const std::string& detail);

  bool active() const { return state_.session == Session::kCommandingActive; }
  bool brakes() const { return state_.brakes; }
  //! A fault that holds until a reset (speed, range, a second commander), not one that clears on commands.
  bool latched() const {
    return state_.fault == Fault::kJointSpeed || state_.fault == Fault::kJointLimit ||
           state_.fault == Fault::kSecondCommander || state_.fault == Fault::kDriverExited;
  }
  const FriState& state() const { return state_; }

 private:
  FriConfig cfg_;
  FriState state_;
  int64_t guard_until_us_ = 0;
  int64_t last_command_us_ = -1;
  int steady_ = 0;
  std::array<bool, 100> window_{};  // command seen in each of the last 100 periods
  int window_pos_ = 0, window_count_ = 0;
};

}  // namespace juggler::sim

// drake-schunk-driver, emulated: the LCM client between SCHUNK_WSG_COMMAND / SCHUNK_WSG_STATUS and the
// WSG 50. At start it homes the fingers (closed, then open) before it listens to LCM; then it loops: one
// pass, a 50 ms sleep. A pass takes the newest command (or the all-zero one if none came yet), decides from
// the gripper's last pushed state (20 ms updates) whether to send the gripper a new move, and publishes a
// status in base separation with the force negated unless the fingers open. Pure logic on sim time; no
// physics, no LCM.
#pragma once

#include <cstdint>
#include <string>

#include "sim/engine/sim_types.hpp"

namespace juggler::sim {

//! Who stands between SCHUNK_WSG_COMMAND / SCHUNK_WSG_STATUS and the simulated WSG.
enum class WsgDriverModel : int8_t {
  kIdeal = 0,  //!< the simulator's own: every command taken at once, the true finger gap published
  kDrake = 1,  //!< drake-schunk-driver's behaviour, as emulated by WsgDriver
};
//! "ideal" | "drake_schunk_driver"; false for anything else.
bool parse_wsg_driver_model(const std::string& name, WsgDriverModel& out);

//! The simulated gripper's true state, in the simulator's convention.
struct GripperState {
  double gap_mm = 0;      //!< [mm] between the fingers
  double force_n = 0;     //!< [N] squeezing force (>= 0)
  double speed_mm_s = 0;  //!< [mm/s] opening rate
};

//! drake-schunk-driver's constants, the WSG 50's limits as it reads them, and the emulation's own knobs.
struct WsgDriverConfig {
  WsgDriverModel model = WsgDriverModel::kIdeal;  //!< whether the engine puts this driver in the loop
  int64_t loop_period_us = 50000;                 //!< [us] sleep after each pass (stock usleep(50000))
  int64_t gripper_update_period_us =
      20000;                          //!< [us] the WSG pushes width/speed/force this often; 0: every step
  double force_deadband_n = 5;        //!< [N] resend when |commanded - measured force| exceeds this
  double stroke_mm = 110;             //!< [mm] commanded base separation capped here (WSG 50 stroke)
  double max_force_n = 120;           //!< [N] commanded force capped here (WSG 50 overdrive force)
  double max_speed_mm_s = 420;        //!< [mm/s] every move runs at this speed (WSG 50 maximum)
  double base_offset_mm = 7;          //!< [mm] base separation minus finger gap (~110 vs ~103, hard fingers)
  int64_t host_clock_offset_us = 0;   //!< [us] host clock minus sim time (status utime is the host clock)
  bool home_at_start = true;          //!< home (close, then open) before listening to LCM
  int64_t home_timeout_us = 4000000;  //!< [us] the driver waits this long for each homing reply, then goes on
  // Emulation choices (not in the driver): when the gripper would reply to a homing move, and its force.
  int64_t home_settle_us = 100000;  //!< [us] a homing leg is done after the fingers rested this long
  double home_rest_speed_mm_s = 1;  //!< [mm/s] |speed| at or below this is at rest
  double home_force_n = 40;         //!< [N] force of the homing moves (the gripper's own default)
  //! The gripper's pushed speed is its opening's change since the previous push over that interval (an
  //! encoder difference), not the instantaneous rate: the simulated fingers squeezing a ball vibrate in the
  //! soft contacts at up to 150 mm/s over micrometres, which the WSG's speed at rest on a ball (0) does not
  //! show.
  bool speed_from_pushes = true;
  //! [mm/s] ... rounded to this (0: unrounded): a squeezed ball's fingers creep, and a WSG at rest reports 0.
  double speed_resolution_mm_s = 0.1;
};

//! A move the gripper must now servo to (a WSG pre-position, clamp on block).
struct WsgMove {
  double target_gap_mm = 0;  //!< [mm] finger gap (may be below the stroke: the gripper blocks)
  double force_n = 0;        //!< [N] force limit (the WSG itself clamps it to its 5..80 N without overdrive)
  double speed_mm_s = 0;     //!< [mm/s]
};

//! The emulated driver process. Not thread-safe; the engine calls everything.
class WsgDriver {
 public:
  explicit WsgDriver(const WsgDriverConfig& cfg);

  //! A fresh driver process: it homes again (if configured) from the next step; command forgotten.
  void restart();

  //! LCM intake at any time: kept as the newest (arrival order, utime unread) unless the driver is not yet
  //! listening (homing), when it is lost. Returns whether it was kept.
  bool on_command(const WsgCommand& c);

  //! What one step did.
  struct Pass {
    bool homing = false;  //!< still homing: no status, commands are lost
    bool ran = false;     //!< a loop pass ran: `status` is what it publishes
    WsgStatus status;     //!< position = base separation, force < 0 unless speed > 0, utime = host clock
    bool moved = false;   //!< a move was sent to the gripper (a homing leg or a command): `move` holds it
    WsgMove move;
  };
  //! Every simulator period, with the sim time and the gripper's true state at that time. The first call
  //! starts the driver process.
  Pass step(int64_t now_us, const GripperState& g);

  bool homing() const { return phase_ == Phase::kHomeClose || phase_ == Phase::kHomeOpen; }
  //! The command the next pass acts on.
  const WsgCommand& command() const { return command_; }
  //! [mm] base separation of the move the gripper is executing, as the driver remembers it.
  double executing_target_mm() const { return executing_target_mm_; }

 private:
  enum class Phase : int8_t { kStart, kHomeClose, kHomeOpen, kRunning };
  WsgMove home_leg(int64_t now_us, double base_mm);  // enters a homing leg towards this base separation
  void run_pass(int64_t now_us, Pass* p);

  WsgDriverConfig cfg_;
  Phase phase_ = Phase::kStart;
  WsgCommand command_;
  double executing_target_mm_ = 0;
  GripperState seen_;  // the gripper's last pushed update
  int64_t next_update_us_ = -1;
  int64_t pushed_us_ = -1;  // when seen_ was pushed
  int64_t next_pass_us_ = 0;
  int64_t leg_start_us_ = 0, rest_since_us_ = -1;
};

}  // namespace juggler::sim

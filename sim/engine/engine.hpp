// The simulator engine: MuJoCo world + the robot side of FRI (the session state, joint impedance with gravity
// compensation, saturation, brakes, speed fault), the WSG 50 servo, the balls and their events.
// Knows nothing of LCM or of the wall clock: time advances only through step_period().
#pragma once

#include <array>
#include <random>
#include <string>
#include <vector>

#include "sim/engine/fri_session.hpp"
#include "sim/engine/iiwa_driver.hpp"
#include "sim/engine/sim_config.hpp"
#include "sim/engine/sim_types.hpp"
#include "sim/engine/wsg_driver.hpp"
#include "sim/model/sim_model.hpp"

namespace juggler::sim {

//! One simulated robot cell. Not thread-safe; one owner calls everything.
class Engine {
 public:
  explicit Engine(const SimConfig& cfg);  //!< builds the model; throws on a bad config

  //! Sim time of the current state [us] (the utime of the status that describes it).
  int64_t utime() const { return utime_; }
  int64_t period_us() const { return cfg_.clock.period_us; }
  int64_t steps() const { return steps_; }

  //! Offers an IIWA_COMMAND; returns "" if accepted, else the reason (start guard, late, non-finite, range).
  std::string submit_arm_command(const ArmCommand& cmd);
  //! Why the last arm command not taken was ignored rather than rejected as malformed.
  enum class Ignored { kNo, kStartGuard, kLate };
  //! kStartGuard: refused only by the start guard; kLate: it answers a status older than
  //! fri.command_max_age_ms.
  Ignored last_ignored() const { return last_ignored_; }
  //! Offers a SCHUNK_WSG_COMMAND; returns "" if accepted, else the reason. Through the emulated
  //! drake-schunk-driver a well-formed command is "" even when the homing driver does not hear it (counted).
  std::string submit_wsg_command(const WsgCommand& cmd);
  //! Applies a SIM_CONTROL request (RESET, LAUNCH, PERTURB, LAUNCH_TO_GRIPPER); "" or the reason.
  std::string control(const ControlRequest& req);
  //! The checks of control() that do not depend on the state (so a request can be refused before it is
  //! scheduled for a later sim time); "" or the reason.
  std::string check_control(const ControlRequest& req) const;

  //! Advances one FRI period (period_us / timestep physics steps) using the latest commands.
  void step_period();

  const ArmStatus& arm_status() const { return arm_status_; }
  const WsgStatus& wsg_status() const { return wsg_status_; }
  //! SCHUNK_WSG_STATUS goes out for the current instant: every clock.wsg_status_period_us (ideal), or when
  //! the emulated drake-schunk-driver ran a pass (its loop; none while it homes).
  bool wsg_status_due() const { return wsg_status_due_; }
  //! The WSG's LCM client is drake-schunk-driver emulated (wsg_driver.model drake_schunk_driver).
  bool emulates_wsg_driver() const { return cfg_.wsg_driver.model == WsgDriverModel::kDrake; }
  const WsgDriver& wsg_driver() const { return wsg_driver_; }
  //! SCHUNK_WSG_COMMANDs the emulated driver did not hear (it was homing, not yet subscribed).
  int64_t wsg_commands_lost() const { return wsg_commands_lost_; }
  const FriState& fri_state() const { return session_.state(); }
  //! The FRI client: drake-iiwa-driver emulated (driver.model drake_iiwa_driver) or the simulator's ideal
  //! one.
  bool emulates_driver() const { return cfg_.driver.model == DriverModel::kDrake; }
  //! The emulated driver (its clock, telemetry, exit reason); meaningful when emulates_driver().
  const IiwaDriver& driver() const { return driver_; }
  //! Statuses are published: the ideal client always, the emulated driver until it exits.
  bool publishes_status() const { return !emulates_driver() || driver_.running(); }
  const std::vector<BallState>& balls() const { return balls_; }
  //! Events since the last take_events().
  std::vector<SimEvent> take_events();

  //! [m] grasp point (held ball centre) in the world.
  Eigen::Vector3d grasp_point() const;
  //! [m/s] velocity of the grasp point.
  Eigen::Vector3d grasp_velocity() const;
  //! Releases whose ball velocity was perturbed (faults.release_velocity_sigma > 0).
  int64_t releases_perturbed() const { return releases_perturbed_; }
  //! The configuration this engine was built with.
  const SimConfig& config() const { return cfg_; }

  // Direct access for tests and the camera hook (read-mostly).
  const mjModel* model() const { return m_.get(); }
  mjModel* mutable_model() { return m_.get(); }
  mjData* data() { return d_.get(); }
  const ModelIndex& index() const { return ix_; }

 private:
  void reset_state();
  void physics_substep();
  JointVector gravity_torque(std::array<double, 2>& finger_gravity);
  void apply_arm_control(const JointVector& g);
  void apply_wsg_control(const std::array<double, 2>& finger_gravity);
  //! The WSG's true state and what its LCM client publishes for it at the current instant.
  void update_wsg_status();
  void lock_arm();
  //! The emulated driver exited: brakes on (the robot's app ends with the FRI connection), a FAULT event.
  void driver_exited();
  //! The Torque app's joint damping: damping ratio x 2 sqrt(K M_ii) at the current pose.
  JointVector app_damping() const;
  void check_speed_fault();
  //! Latches `f` (brakes on, the arm held where it is) and emits FAULT and BRAKES events naming `detail`.
  void latch_fault(Fault f, const std::string& detail);
  void scan_contacts();
  void update_balls();
  void update_status();
  void check_arm_floor();
  void emit(EventType type, int ball, int other, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel,
            const std::string& detail);
  int free_ball() const;
  void place_ball(int id, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel);
  Eigen::Vector3d ball_pos(int i) const;
  Eigen::Vector3d ball_vel(int i) const;
  JointVector arm_q() const;
  JointVector arm_qd() const;

  SimConfig cfg_;
  ModelPtr m_;
  DataPtr d_;
  ModelIndex ix_;
  int substeps_ = 1;
  int64_t utime_ = 0;
  int64_t steps_ = 0;
  std::mt19937_64 rng_;
  std::mt19937_64
      fault_rng_;  // release perturbations (own stream: turning faults on keeps launches identical)
  int64_t releases_perturbed_ = 0;

  FriSession session_;
  IiwaDriver driver_;
  DriverCommand driver_cmd_;                     // what the emulated driver sends the robot this period
  ArmCommand cmd_;                               // latest accepted command
  bool cmd_fresh_ = false;                       // a command arrived since the last step
  JointVector q_hold_;                           // set-point before the first command / while braked
  JointVector tau_motor_ = JointVector::Zero();  // last applied (saturated) joint torque
  JointVector tau_overlay_ = JointVector::Zero();
  JointVector q_prev_status_;
  Ignored last_ignored_ = Ignored::kNo;
  int64_t last_answered_utime_ = -1;  //!< [us] the status the newest accepted command answered

  WsgDriver wsg_driver_;
  WsgMove wsg_move_;  // what the gripper servos to: the command (ideal) or the driver's last move
  bool wsg_status_due_ = false;
  int64_t wsg_commands_lost_ = 0;
  FingerPath wsg_path_{0.055, 0, false};  // the finger servo's reference (the gripper profile's)
  std::array<double, 2> finger_force_{};  // [N] servo force per finger (without gravity compensation)

  std::vector<BallState> balls_;
  struct BallTrack {
    bool touch_left = false, touch_right = false, touch_floor = false, touch_arm = false;
    bool prev_touch_arm = false;
    int rest_periods = 0, off_periods = 0;
    Eigen::Vector3d rest_from =
        Eigen::Vector3d::Zero();                      //!< [m] ball - grasp point when both fingers took it
    int since_left = 1 << 20, since_right = 1 << 20;  // periods since the ball last touched each finger
  };
  std::vector<BallTrack> track_;
  std::vector<char> ball_contact_prev_, ball_contact_now_;  // num_balls^2 pair flags
  bool arm_floor_prev_ = false;
  std::vector<int> geom_ball_;                            // geom id -> ball index, -1 for other geoms
  Eigen::Vector3d grasp_prev_ = Eigen::Vector3d::Zero();  // grasp point at the start of the period

  ArmStatus arm_status_;
  WsgStatus wsg_status_;
  std::vector<SimEvent> events_;
};

}  // namespace juggler::sim

// How a gripper's fingers move to a commanded opening: the gripper profile that the simulator's finger servo
// and the planner's catch and release windows share. Pure math; openings are finger to finger, forces per
// finger.
#pragma once

#include <string>

namespace juggler {

//! What a finger servo is given to follow.
enum class FingerReference {
  kTrapezoid,  //!< a speed- and acceleration-limited path to the target (the WSG 50's own motion control)
  kStep,       //!< the target itself, at once (a position PD with no speed cap, as Drake's WSG model)
};

//! One gripper profile (configs/robots/wsg50.yaml `profiles`).
struct FingerMotion {
  std::string name = "wsg50";
  FingerReference reference = FingerReference::kTrapezoid;
  double speed_mm_s = 420;    //!< [mm/s] trapezoid: opening rate limit
  double accel_mm_s2 = 5000;  //!< [mm/s^2] trapezoid: opening acceleration limit
  double kp_n_m = 5000;       //!< [N/m] servo gain on each finger's position (half the opening)
  double kd_ns_m = 30;        //!< [N s/m] servo damping on each finger's speed
  //! [N] force each finger's drive has while the fingers move; 0: the commanded grip force. The commanded
  //! force limits the squeeze once the servo's path has reached its target.
  double drive_force_n = 0;
  double force_max_n = 80;  //!< [N] the largest grip force a command may ask for

  //! [s] time for a free finger pair of `finger_mass_kg` each, at rest at `from_mm`, commanded to
  //! `target_mm` with `force_n`, to reach `to_mm` (between the two; a step reference reaches the target
  //! itself to 0.5 mm). Trapezoid: the reference's time (accelerating, then at full speed; the servo's lag is
  //! not counted); step: the servo integrated at 10 us. Infinity if it never gets there.
  double travel_time_s(double from_mm, double to_mm, double target_mm, double force_n,
                       double finger_mass_kg) const;
  //! [mm/s] the opening rate when it reaches `to_mm` (same motion as travel_time_s).
  double speed_at_mm_s(double from_mm, double to_mm, double target_mm, double force_n,
                       double finger_mass_kg) const;
};

//! The reference a finger servo follows, per finger (half the opening), stepped at the physics' rate.
struct FingerPath {
  double half_m = 0;    //!< [m] reference half opening
  double vel_mps = 0;   //!< [m/s] its rate
  bool moving = false;  //!< false once the reference has reached its target
  //! One step of dt toward target_half_m (already within the stroke), with the move's speed limit
  //! speed_mm_s (trapezoid only; at most the profile's).
  void step(const FingerMotion& m, double target_half_m, double speed_mm_s, double dt_s);
  //! [N] the servo force on one finger at half opening h [m] moving at v [m/s]: PD on the path, limited to
  //! the drive force while the path moves and to the grip force `force_n` once it has arrived.
  double force(const FingerMotion& m, double h_m, double v_mps, double force_n) const;
};

}  // namespace juggler

// The planner's book of balls: every ball state it is told (ground truth or perception's tracks), checked,
// combined with the flight the hand threw (or a launcher sent) the ball on, and where a caught ball sits in
// the hand. It answers which ball comes down to the hand next, whether its state is good enough to plan a
// catch from, and which ball lies in the hand. No LCM, no arm: the hand's pose comes in with the
// observations.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "daemon/planner/ball_gate.hpp"
#include "daemon/planner/ballistics.hpp"

namespace juggler::planner {

//! One ball observation (from BALL_STATE).
struct BallObservation {
  int id = -1;
  int64_t utime = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  //! covariance of (p, v) (BALL_STATE's; zero for ground truth, or when a state carries none)
  Matrix6d P = Matrix6d::Zero();
  bool in_flight = false;  //!< free flight (not held, not dropped / idle)
  bool held = false;       //!< in the gripper (BALL_STATE held)
};

//! What the book checks and how far it trusts a thrown or launched flight (configs/planner.yaml, process).
struct BallBookConfig {
  bool perception = false;  //!< states from perception (with covariance): priors and seats on
  double max_future_s = 0.005, max_age_s = 0.2, max_ball_speed_mps = 15, workspace_radius_m = 4;
  double settle_sigma_m = 0.003;
  //! [m, m/s, m, m/s] spread of a thrown ball's flight about the planned one at its catch (x, y and then z:
  //! position, velocity); 0: measured flights alone
  Eigen::Vector4d release_prior_sigma{0.003, 0.03, 0.015, 0.1};
  Eigen::Vector4d launch_prior_sigma{0.005, 0.05, 0.005,
                                     0.05};  //!< the same for a launched ball, at the launcher
};

//! The flight the hand threw (or a launcher sent) a ball on: a state of ball `id` at t_s belongs to it after
//! the throw and before its catch. `flight` is stated where its spread P is known: a throw at its nominal
//! catch (the hand's aim correction makes the ball arrive there), a launch at the launcher.
struct BallPrior {
  BallFlight flight;
  Matrix6d P = Matrix6d::Zero();
  double t_from_s = 0, t_until_s = 0;              //!< [s] the throw / launch; a little after the catch
  int id = -1;                                     //!< -1: any (a launched ball has no track yet)
  Eigen::Vector3d seat = Eigen::Vector3d::Zero();  //!< [m] a throw: moved by the ball's seat in the hand
  bool seated = false;                             //!< that was done (at the first state after the throw)
};

class BallBook {
 public:
  //! The hand at t_s: grasp point and closing axis (unit, world) of the plan in force.
  using HandAt = std::function<void(double t_s, Eigen::Vector3d* grasp, Eigen::Vector3d* closing_axis)>;

  explicit BallBook(const BallBookConfig& config) : cfg_(config) {}

  //! Takes a message's observations at robot time now_s (checks off until the first arm status: has_clock).
  //! Returns the last rejection's reason ("ball <id> rejected: ...") or "".
  std::string take(const std::vector<BallObservation>& obs, double now_s, bool has_clock, const HandAt& hand);

  //! Forgets the balls in flight and in the hand (a start over, a simulator reset); forget_priors the flights
  //! thrown.
  void forget_balls();
  void forget_priors() { priors_.clear(); }

  //! A planned throw of ball `id` at t_release_s onto `flight` (stated at its catch, t_catch_s): its prior. A
  //! re-planned throw replaces the one it moves; the newest four are kept.
  void add_throw_prior(int id, double t_release_s, const BallFlight& at_catch, double t_catch_s);
  //! A launch asked for at now_s: any new track until t_until_s may be it.
  void add_launch_prior(const BallFlight& from_launcher, double t_until_s);
  //! The newest prior of ball `id` at t_s (or of any ball, for a launch), or nullptr.
  const BallPrior* prior_for(int id, double t_s) const;

  //! The ball in flight descending to height zc soonest after now_s + 20 ms; false when none.
  bool next_ball(double zc, double now_s, int* id, double* t_catch_s) const;
  //! The ball within in_hand_m of the grasp point (in flight, or reported held within held_recent_s), or -1.
  int ball_in_hand(const Eigen::Vector3d& grasp, double now_s, double in_hand_m, double held_recent_s) const;
  //! A catch at t_catch_s may be planned from ball `id`'s state (settled_for_catch; ground truth: always).
  bool settled(int id, double t_catch_s, double now_s, double lead_s) const;
  //! The balls that fell past the hand: newest state below z_below_m and above z_band_floor_m (the band a
  //! missed ball falls through just after the hand; below it a ball has been counted already, or lies on the
  //! floor), falling. They leave the book, and each is reported once: not again (a bounce) until a state of
  //! it is seen at or above z_below_m again or in the gripper.
  std::vector<int> take_fallen(double z_below_m, double z_band_floor_m);
  //! 1-sigma [m] of ball `id`'s predicted position at t_catch_s (0: ground truth).
  double catch_sigma(int id, double t_catch_s) const;

  bool has(int id) const { return balls_.count(id) > 0; }
  const BallFlight& flight(int id) const { return balls_.at(id); }  //!< combined with its prior
  const BallFlight* measured(int id) const;                         //!< the newest measured state alone
  //! The newest fusion of ball `id` with a thrown flight: squared Mahalanobis distance, -1 none, -2 too far.
  double fused_d2(int id) const;
  long rejected() const { return rejected_; }

 private:
  void place_by_seat(int id, double t_s);
  BallBookConfig cfg_;
  std::map<int, BallFlight> balls_;     //!< each ball in flight: its newest state combined with its prior
  std::map<int, Matrix6d> cov_;         //!< covariance of each ball's newest state (none: ground truth)
  std::map<int, BallFlight> held_;      //!< balls in the gripper: where and when last reported
  std::map<int, BallFlight> measured_;  //!< each ball's newest measured state alone
  std::vector<BallPrior> priors_;
  SeatTracker seats_;
  std::map<int, double> fused_d2_;
  std::set<int> fallen_;             //!< reported fallen, not seen back up since
  double fallen_line_z_ = INFINITY;  //!< [m] z_below_m of the newest take_fallen
  double prior_rejected_for_ = -1;
  long rejected_ = 0;
};

//! Covariance of (position, velocity) with these sigmas across (x, y) and along z: [p_xy, v_xy, p_z, v_z].
Matrix6d spread(const Eigen::Vector4d& sigma);

}  // namespace juggler::planner

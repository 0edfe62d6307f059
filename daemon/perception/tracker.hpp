// Multi-ball tracking: association with gating, stable ids, a ballistic Kalman filter per ball
// (state position + velocity, known gravity), and balls held in the gripper.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "daemon/perception/detector.hpp"

namespace juggler::perception {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Track;

//! Tracker parameters.
struct TrackerParams {
  double gravity_mps2 = 9.81;        //!< [m/s^2] along world -z
  double accel_noise_mps2 = 0.3;     //!< [m/s^2] white-acceleration process noise (drag, spin, model error)
  double min_meas_sigma_m = 0.0007;  //!< [m] floor of the measurement sigma per axis
  double gate_chi2 = 25.0;           //!< Mahalanobis gate (3 dof) for association
  double gate_distance_m = 0.2;      //!< [m] and a Euclidean gate
  double reacquire_dv_mps = 6.0;  //!< [m/s] a ball off its gate within this velocity change of its prediction
                                  //!< (times the time since it was seen) is re-found (a bounce) ...
  double reacquire_max_gap_s = 0.1;      //!< [s] ... if it was seen this recently
  int confirm_hits = 3;                  //!< detections before a track is published
  double max_coast_s = 0.3;              //!< [s] without detections before a free track is dropped
  double init_velocity_sigma_mps = 4.0;  //!< [m/s] of a new track
  //! [m/s] velocity sigma of a ball when the gripper lets it go: the hand's velocity when the grip is seen
  //! to open is not the ball's when the pads let go (the hand is still throwing), so the flight's first
  //! detections, not the hand, must set the velocity
  double release_velocity_sigma_mps = 0.5;
  //! [m] and its position sigma: the held ball sits where its detections put it in the hand, and those are
  //! biased while the fingers hide part of it (seen: 4 mm); a tight prior turns the first flight detections'
  //! disagreement into a velocity error the filter then believes
  double release_position_sigma_m = 0.005;
  double held_radius_m = 0.04;       //!< [m] a track this close to a closed gripper's grasp point is held
  int quality_window = 30;           //!< frame sets over which quality is counted
  double publish_max_coast_s = 0.1;  //!< [s] tracks coasting longer are kept but not published
  double floor_z_m = 0.0;            //!< [m] a predicted ball stops on the floor (no falling through it)
  double ball_radius_m = 0.02;       //!< [m] for the floor
  //! True if `t` is worth publishing at `utime` [us]: confirmed and seen recently (or held).
  bool publishable(const Track& t, std::int64_t utime) const;
};

//! What perception knows of the gripper (from the robot's status), optional.
struct GripperState {
  bool valid = false;                                              //!< false: no robot state, held logic off
  bool holding = false;                                            //!< closed at a width that fits a ball
  Eigen::Vector3d grasp_point_m = Eigen::Vector3d::Zero();         //!< [m] world
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();          //!< world from grasp frame
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();          //!< [m/s] of the grasp point
  Eigen::Vector3d angular_velocity_rps = Eigen::Vector3d::Zero();  //!< [rad/s] of the grasp frame, world
};

//! One tracked ball.
struct Track {
  int id = 0;
  std::int64_t utime = 0;             //!< [us] time the state refers to
  std::int64_t last_meas_utime = 0;   //!< [us] last associated detection
  Vector6d x = Vector6d::Zero();      //!< position [m], velocity [m/s], world
  Matrix6d P = Matrix6d::Identity();  //!< covariance
  int hits = 0;
  bool confirmed = false;
  bool held = false;
  Eigen::Vector3d held_offset = Eigen::Vector3d::Zero();  //!< [m] held: ball centre in the grasp frame (seen)
  int held_seen = 0;                                      //!< detections averaged into held_offset
  int reacquired = 0;                //!< times the ball was re-found off its prediction (a bounce, a touch)
  std::uint64_t history = 0;         //!< bit i: detection i frame sets ago
  double quality(int window) const;  //!< share of the last `window` frame sets with a detection
};

//! The tracker. update() is called once per frame set with that set's detections.
class BallTracker {
 public:
  explicit BallTracker(TrackerParams params = {}) : prm_(params) {}

  //! Advances every track to `utime` [us], associates the detections, updates, creates and drops tracks.
  void update(std::int64_t utime, const std::vector<BallDetection>& detections,
              const GripperState& gripper = {});
  const std::vector<Track>& tracks() const { return tracks_; }  //!< all tracks (check `confirmed`)
  int num_confirmed() const;
  const TrackerParams& params() const { return prm_; }

  //! State and covariance of `t` predicted to `utime` [us] (ballistic; held tracks stay put).
  void predict(Track& t, std::int64_t utime) const;

 private:
  void correct(Track& t, const BallDetection& d) const;
  void start(Track& t, std::int64_t utime, const BallDetection& d) const;
  void hold(std::int64_t utime, const GripperState& grip, bool create);
  void release_all();  //!< the gripper is open: held tracks fly on from their last grasp state
  TrackerParams prm_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
};

}  // namespace juggler::perception

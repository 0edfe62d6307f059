// What the viewer and the renderer show, taken from the bus or a log one message at a time: the arm's joints
// (IIWA_STATUS), the finger gap (SCHUNK_WSG_STATUS), the balls (BALL_TRUTH, BALL_STATE), the plan in force
// (PLAN, spliced as the controller splices it), the planned catch (PLANNER_STATUS), the simulator's catch,
// release and drop events (SIM_EVENT) and the newest image of each camera (CAMERA_*). Messages are decoded
// through bus::decode_checked and the processes' own translators. No GL, no MuJoCo, no LCM instance.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "daemon/common/bspline.hpp"
#include "daemon/common/gripper_driver.hpp"
#include "daemon/common/robot_description.hpp"
#include "daemon/perception/camera_model.hpp"
#include "daemon/perception/frame_set.hpp"

namespace juggler::view {

//! One ball as a message states it.
struct BallView {
  int id = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  //!< [m] centre, world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  //!< [m/s]
  double radius_m = 0.02;
  bool in_flight = false;  //!< free flight (BALL_TRUTH phase FLIGHT; BALL_STATE: not held)
  bool held = false;
};

//! The balls of one channel at one instant.
struct BallSet {
  std::int64_t utime = -1;  //!< [us] -1: none yet
  std::string source;       //!< "truth" for BALL_TRUTH, else BALL_STATE's source
  std::vector<BallView> balls;
};

//! One spline segment of the plan in force, active on [begin_utime, end_utime).
struct PlanSegment {
  std::int64_t start_utime = 0, begin_utime = 0, end_utime = 0;  //!< [us]
  BSpline spline;
  JointVector q_at(std::int64_t utime) const { return spline.evaluate((utime - start_utime) * 1e-6, 0).q; }
};

//! The catch the planner plans next (PLANNER_STATUS).
struct PlannedCatch {
  std::int64_t utime = 0;  //!< [us]
  int ball = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  //!< [m]
};

//! A catch, release or drop as the simulator reported it.
struct EventMarker {
  enum class Kind { kCatch, kRelease, kDrop };
  Kind kind = Kind::kCatch;
  std::int64_t utime = 0;  //!< [us]
  int ball = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  //!< [m]
};

//! Everything shown, as of the newest message.
struct ViewState {
  std::int64_t utime = -1;  //!< [us] robot clock of the newest IIWA_STATUS, -1 before the first
  bool has_arm = false;
  JointVector q = JointVector::Zero(), qd = JointVector::Zero();  //!< [rad], [rad/s] measured
  JointVector tau = JointVector::Zero();  //!< [Nm] measured, multibody sign (Drake's negation undone)
  bool has_gripper = false;
  double gap_mm = 110;            //!< [mm] finger gap
  BallSet truth;                  //!< BALL_TRUTH
  BallSet estimates;              //!< BALL_STATE
  std::vector<PlanSegment> plan;  //!< in start order
  std::int64_t plan_id = -1;
  bool has_catch = false;
  PlannedCatch next_catch;
  std::deque<EventMarker> markers;  //!< newest last, at most kMaxMarkers
  int catches = 0, releases = 0, drops = 0;
  std::map<std::string, perception::DecodedFrame> cameras;  //!< by camera name (CAMERA_<name>), newest
  long rejected = 0;                                        //!< messages that did not decode
  std::string last_rejection;

  static constexpr std::size_t kMaxMarkers = 64;

  //! The balls to draw as the world's: the truth while it is fresh (within 0.5 s of the arm's clock), else
  //! the estimates.
  const BallSet& drawn_balls() const;
  //! The hand's planned joints at `utime` (false when no segment covers it).
  bool planned_q(std::int64_t utime, JointVector* q) const;
};

//! Feeds messages into a ViewState. Channels are matched by name and fingerprint; anything else is ignored.
class StateFeed {
 public:
  //! `wsg`: how SCHUNK_WSG_STATUS reports the opening; `cameras`: the camera models CAMERA_<name> frames
  //! are decoded against (none: images are not decoded).
  explicit StateFeed(GripperDriverConfig wsg = {}, std::vector<perception::CameraModel> cameras = {});
  ~StateFeed();
  StateFeed(const StateFeed&) = delete;
  StateFeed& operator=(const StateFeed&) = delete;

  //! Decodes a message of `channel`; true when it changed the state.
  bool take(const std::string& channel, const void* data, std::size_t size);
  //! Forgets everything (a log played from its start again).
  void reset();

  const ViewState& state() const { return state_; }
  const std::vector<perception::CameraModel>& cameras() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ViewState state_;
};

//! The controller's splice of a new plan into the one in force: segments of `in_force` from the new plan's
//! first begin on are replaced; segments that ended more than `keep_us` before `now_utime` are dropped.
void splice_plan(std::vector<PlanSegment>& in_force, std::vector<PlanSegment> incoming,
                 std::int64_t now_utime, std::int64_t keep_us = 5'000'000);

//! The cell's gripper-driver configuration of a run folder: the controller's --config in `dir`/commands.json
//! (its `gripper` section); the simulator's finger gap when there is none.
GripperDriverConfig gripper_driver_of_run(const std::string& dir, std::string* config_path = nullptr);

}  // namespace juggler::view

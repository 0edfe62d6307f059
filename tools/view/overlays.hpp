// What the viewer draws over the world, as plain geometry (no GL, no MuJoCo): the hand's planned path (the
// grasp point along the plan in force), each ball's predicted ballistic flight and the planned catch point,
// the simulator's catch / release / drop markers, perception's estimates beside the truth, and each joint's
// margins to its limits.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "daemon/common/robot_kdl.hpp"
#include "tools/view/view_state.hpp"

namespace juggler::view {

//! One shape in the world. kSegment: a capsule from a to b of radius `size`; kSphere: at a, radius `size`.
struct Primitive {
  enum class Shape { kSphere, kSegment };
  Shape shape = Shape::kSphere;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  //!< [m] world
  double size = 0.01;                                                        //!< [m]
  std::array<float, 4> rgba{1, 1, 1, 1};
};

//! Which overlays are on.
struct OverlayToggles {
  bool hand_path = true;  //!< the grasp point along the plan
  bool flights = true;    //!< predicted ballistic flights and the planned catch point
  bool markers = true;    //!< catches, releases and drops where they happened
  bool estimates = true;  //!< BALL_STATE spheres while the truth is drawn
  bool margins = true;    //!< the joints' limit margins (2-D bars)
  bool help = true;       //!< the key list
};

//! A key that toggles an overlay, for the key handler and the on-screen list.
struct ToggleKey {
  char key;                       //!< upper-case letter (GLFW_KEY_A.. equal ASCII)
  const char* name;               //!< what it shows
  bool OverlayToggles::*enabled;  //!< the switch
};
//! Every toggle key, in the order listed on screen.
const std::vector<ToggleKey>& toggle_keys();
//! The key list as two columns (keys, then what each does and whether it is on), for mjr_overlay.
void key_help(const OverlayToggles& on, const std::vector<std::pair<std::string, std::string>>& extra,
              std::string* keys, std::string* what);

//! Sampling and looks of the overlays.
struct OverlayParams {
  double path_before_s = 0.5, path_after_s = 2.0, path_dt_s = 0.01;  //!< hand path window and step
  double flight_horizon_s = 2.0, flight_dt_s = 0.02;                 //!< predicted flight
  double marker_life_s = 3.0;                                        //!< markers fade out over this
  double floor_z = 0;  //!< [m] a predicted flight ends at the floor (or at the planned catch's height)
};

//! Margins of one joint to its limits, each in [0, 1] (1: far from the limit, 0: at it).
struct JointMargins {
  double position = 1;  //!< distance to the nearer end of the range over half the range
  double velocity = 1;  //!< 1 - |qd| / qd_max
  double torque = 1;    //!< 1 - |tau| / tau_max
};

//! The ball's predicted free flight from its state: points every dt_s until it falls below `stop_z` or the
//! horizon ends.
std::vector<Eigen::Vector3d> predicted_flight(const BallView& ball, double stop_z, double horizon_s,
                                              double dt_s);

//! The joints' margins of the arm state (profile limits of `robot`).
std::array<JointMargins, kNumJoints> joint_margins(const ViewState& s, const RobotDescription& robot);

//! Builds the overlays' geometry.
class OverlayBuilder {
 public:
  explicit OverlayBuilder(const RobotDescription& robot, OverlayParams params = {});

  //! The grasp point along the plan in force, every params.path_dt_s over [from, to] [us] where a segment
  //! covers it, with the utime of each point.
  std::vector<std::pair<std::int64_t, Eigen::Vector3d>> hand_path(const ViewState& s, std::int64_t from,
                                                                  std::int64_t to);
  //! All world overlays that are on.
  std::vector<Primitive> build(const ViewState& s, const OverlayToggles& on);

  const OverlayParams& params() const { return params_; }
  const RobotDescription& robot() const { return robot_; }

 private:
  RobotDescription robot_;
  OverlayParams params_;
  RobotKinematics kin_;
};

//! Colours of the overlays (RGBA), shared with the 2-D legend.
namespace colors {
constexpr std::array<float, 4> kPathAhead{0.1f, 0.8f, 1.0f, 0.9f};
constexpr std::array<float, 4> kPathBehind{0.2f, 0.3f, 0.8f, 0.5f};
constexpr std::array<float, 4> kFlight{1.0f, 1.0f, 1.0f, 0.8f};
constexpr std::array<float, 4> kCatchPoint{0.1f, 1.0f, 0.3f, 0.5f};
constexpr std::array<float, 4> kCatch{0.1f, 0.9f, 0.2f, 1.0f};
constexpr std::array<float, 4> kRelease{0.7f, 0.3f, 1.0f, 1.0f};
constexpr std::array<float, 4> kDrop{1.0f, 0.1f, 0.1f, 1.0f};
constexpr std::array<float, 4> kEstimate{0.2f, 0.5f, 1.0f, 0.45f};
}  // namespace colors

}  // namespace juggler::view

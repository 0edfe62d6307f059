// Small self-contained MJCF scenes (floor, balls, a box "gripper", cameras) for camera and perception tests
// and the perception benchmark, independent of the robot model.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/cameras/camera_config.hpp"

namespace juggler::sim {

//! Options of a test scene.
struct TestSceneOptions {
  int num_balls = 3;
  double ball_radius_m = 0.02;
  bool gripper_box = true;                                //!< a mocap box body "gripper" (robot label)
  Eigen::Vector3d gripper_half_size_m{0.03, 0.06, 0.04};  //!< [m]
  int offwidth = 640, offheight = 480;                    //!< offscreen buffer [px]
};

//! MJCF text: floor, balls "ball<i>" (free joints, orange), optional mocap box "gripper", and the cameras.
std::string test_scene_xml(const std::vector<CameraConfig>& cameras, const TestSceneOptions& opt = {});

//! Compiles MJCF text into a model; throws std::runtime_error with MuJoCo's message.
mjModel* load_model_from_string(const std::string& xml);

//! Places ball i (free joint) at `pos_m` with linear velocity `vel_mps` (qpos/qvel only; call mj_forward).
void set_ball_state(const mjModel* m, mjData* d, int i, const Eigen::Vector3d& pos_m,
                    const Eigen::Vector3d& vel_mps = Eigen::Vector3d::Zero());

//! Places the mocap "gripper" box (call mj_forward after).
void set_gripper_pos(const mjModel* m, mjData* d, const Eigen::Vector3d& pos_m);

}  // namespace juggler::sim

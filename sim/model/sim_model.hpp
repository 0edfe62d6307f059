// The MuJoCo model of the iiwa + WSG 50 + balls, generated as MJCF from the RobotDescription (the single
// source of kinematics, inertias and limits) and loaded through MuJoCo's virtual file system.
// Knows nothing of LCM.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "daemon/common/robot_description.hpp"

namespace juggler::sim {

//! A fixed camera rendered offscreen (by sim/cameras); MJCF <camera> in the world body.
struct CameraSpec {
  std::string name;        //!< camera name, e.g. "cam_front"
  Eigen::Vector3d pos;     //!< [m] optical centre, world frame
  Eigen::Vector3d lookat;  //!< [m] point the optical axis goes through, world frame
  double fovy_deg = 45;    //!< [deg] vertical field of view
  int width = 320;         //!< [px]
  int height = 240;        //!< [px]
  double rate_hz = 60;     //!< [Hz] render rate (sim time)
};

//! Ball properties (squash ball by default).
struct BallSpec {
  int count = 3;             //!< number of balls in the model
  double radius_m = 0.02;    //!< [m]
  double mass_kg = 0.024;    //!< [kg]
  double restitution = 0.5;  //!< normal restitution against anything, 0..1 (mapped to MuJoCo's damping ratio)
  double friction = 1.0;     //!< sliding friction coefficient
};

//! Everything besides the robot that goes into the MJCF.
struct ModelOptions {
  double timestep_s = 0.001;  //!< [s] physics step, <= 1 ms
  double contact_timeconst_s =
      0.005;  //!< [s] contact time constant (raised to 0.8 dt / damping ratio if lower)
  BallSpec balls;
  bool floor = true;          //!< ground plane at z = 0
  double arm_armature = 0.0;  //!< [kg m^2] rotor inertia on every arm joint (0 keeps KDL == MuJoCo)
  double arm_damping = 0.0;   //!< [Nm s/rad] passive joint damping (0 keeps KDL == MuJoCo)
  std::vector<CameraSpec> cameras;
};

//! Ids of the named parts of a loaded model (-1 when absent).
struct ModelIndex {
  std::array<int, kNumJoints> arm_qpos{};      //!< qpos address of each arm joint
  std::array<int, kNumJoints> arm_dof{};       //!< dof address of each arm joint
  std::array<int, kNumJoints + 1> arm_body{};  //!< link 1..7 bodies, then the WSG body
  std::array<int, 2> finger_qpos{};            //!< left, right finger slide joints (qpos = half opening [m])
  std::array<int, 2> finger_dof{};
  std::array<int, 2> finger_geom{};
  int palm_geom = -1;          //!< WSG body box
  std::vector<int> arm_geoms;  //!< link capsules (not the gripper)
  int floor_geom = -1;
  int grasp_site = -1;                                         //!< the held ball centre
  std::vector<int> ball_body, ball_qpos, ball_dof, ball_geom;  //!< per ball
  std::vector<int> cameras;                                    //!< camera ids in ModelOptions::cameras order
};

//! Deleters so models and data live in unique_ptrs.
struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using DataPtr = std::unique_ptr<mjData, MjDataDeleter>;

//! The MJCF text of the arm, gripper, balls, floor and cameras; throws std::invalid_argument on bad options.
std::string make_mjcf(const RobotDescription& robot, const ModelOptions& options);

//! Compiles MJCF text through MuJoCo's VFS; throws std::runtime_error with MuJoCo's message.
ModelPtr load_mjcf(const std::string& xml);

//! make_mjcf + load_mjcf.
ModelPtr build_model(const RobotDescription& robot, const ModelOptions& options);

//! Looks up the ids of the named parts; throws std::runtime_error if a part is missing.
ModelIndex index_model(const mjModel* m, int num_balls, const std::vector<CameraSpec>& cameras = {});

//! MuJoCo's damping ratio for a given restitution (mass-spring-damper bounce), restitution in (0, 1].
double damping_ratio_for_restitution(double restitution);

}  // namespace juggler::sim

// The robot description: one YAML file (configs/robots/*.yaml) is the single source of the arm's
// kinematics, inertias and limits. This header knows nothing of KDL, MuJoCo or LCM.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "daemon/common/finger_motion.hpp"

namespace juggler {

constexpr int kNumJoints = 7;  //!< iiwa joints
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;

//! One revolute joint and the link it moves (frames parallel to the world at q = 0).
struct JointDescription {
  std::string name;
  Eigen::Vector3d origin;   //!< [m] joint frame in the previous joint's frame (first: base frame)
  Eigen::Vector3d axis;     //!< unit rotation axis in the joint frame
  double lower_rad = 0;     //!< [rad] hard range
  double upper_rad = 0;     //!< [rad]
  double mass_kg = 0;       //!< [kg] link mass
  Eigen::Vector3d com;      //!< [m] link centre of mass in the joint frame
  Eigen::Matrix3d inertia;  //!< [kg m^2] about the centre of mass, joint-frame axes
  double radius_m = 0.06;   //!< [m] collision capsule of the link (joint origin to the next one / the flange)
};

//! Limits of one profile ("manufacturer" or "seed").
struct LimitProfile {
  std::string name;
  JointVector velocity_rad_s;       //!< [rad/s] |qd| limit
  JointVector acceleration_rad_s2;  //!< [rad/s^2] |qdd| limit
  JointVector torque_nm;            //!< [Nm] |tau| limit
};

//! WSG 50 gripper on the flange (flange frame: z out of the flange, fingers slide along x).
struct GripperDescription {
  double body_mass_kg = 0;
  Eigen::Vector3d body_com;
  Eigen::Matrix3d body_inertia;
  Eigen::Vector3d body_half_size;    //!< [m] box
  double finger_mass_kg = 0;         //!< [kg] each
  Eigen::Vector3d finger_half_size;  //!< [m] box, each finger
  double finger_base_z = 0;          //!< [m] finger boxes start at this height above the flange
  Eigen::Vector3d grasp_point;       //!< [m] held ball centre in the flange frame
  double stroke_min_mm = 0, stroke_max_mm = 110;
  double speed_min_mm_s = 5, speed_max_mm_s = 420;
  double force_min_n = 5, force_max_n = 80;
  double accel_min_mm_s2 = 100, accel_max_mm_s2 = 5000;
  double nominal_opening_mm = 110;  //!< [mm] opening at which fingers are lumped into link 7 for KDL
  FingerMotion motion;              //!< the selected gripper profile: how the fingers move
};

//! The whole arm + gripper, with the selected limit profile.
struct RobotDescription {
  std::string name;    //!< "iiwa7" or "iiwa14"
  std::string model;   //!< e.g. "LBR iiwa 7 R800"
  std::string source;  //!< file it was read from
  double payload_kg = 0;
  std::array<JointDescription, kNumJoints> joints;
  Eigen::Vector3d flange;  //!< [m] flange in joint 7's frame
  double base_mass_kg = 0;
  double mount_height_m =
      0;  //!< [m] the base stands on a pedestal this high: the floor is at z = -mount_height_m
  double pedestal_radius_m = 0.15;  //!< [m] radius of that pedestal (a cylinder under the base)
  LimitProfile profile;             //!< the selected profile
  GripperDescription gripper;

  JointVector lower() const;  //!< [rad] lower joint ranges
  JointVector upper() const;  //!< [rad] upper joint ranges
};

//! Path of configs/robots/<name>.yaml for a robot name ("iiwa7", "iiwa14") or a path ending in .yaml.
std::string robot_file(const std::string& name_or_path);

//! Loads a robot description and selects a limit profile and a gripper profile; throws ConfigError naming
//! the key and reason.
RobotDescription load_robot(const std::string& name_or_path, const std::string& profile = "manufacturer",
                            const std::string& gripper_profile = "wsg50");

}  // namespace juggler

// The KDL model of the arm that the controller and the planner use, built from the RobotDescription.
// The WSG 50 (body and both fingers at the nominal opening) is lumped into link 7; the chain's tip is the
// grasp point (the held ball's centre). An optional held mass (the ball) sits at the grasp point.
#pragma once

#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <memory>
#include <vector>

#include "daemon/common/physics.hpp"
#include "daemon/common/robot_description.hpp"

namespace juggler {

//! Builds the chain base -> link 7 (+ gripper) -> grasp point; `held_mass_kg` adds a solid ball there.
KDL::Chain build_chain(const RobotDescription& robot, double held_mass_kg = 0.0, double held_radius_m = 0.02);

//! Allocation-free kinematics and dynamics of one chain (all buffers sized at construction).
class RobotKinematics {
 public:
  explicit RobotKinematics(const RobotDescription& robot, double held_mass_kg = 0.0,
                           double held_radius_m = 0.02);

  //! Pose of the grasp point in the world (base) frame.
  Eigen::Isometry3d grasp_pose(const JointVector& q);
  //! Frames of links 1..7 (at their joints) and of the grasp point, world; `out` needs kNumJoints + 1 entries
  //! (allocation-free once sized).
  void link_poses(const JointVector& q, std::vector<Eigen::Isometry3d>& out);
  //! 6x7 geometric Jacobian of the grasp point (rows: linear [m/s], angular [rad/s], world frame).
  Eigen::Matrix<double, 6, kNumJoints> jacobian(const JointVector& q);
  //! tau = M(q) qdd + C(q, qd) qd + g(q) [Nm], multibody sign convention.
  JointVector inverse_dynamics(const JointVector& q, const JointVector& qd, const JointVector& qdd);
  //! g(q) [Nm]: the torque that holds the arm still against gravity.
  JointVector gravity(const JointVector& q);
  //! M(q), the joint-space mass matrix.
  Eigen::Matrix<double, kNumJoints, kNumJoints> mass_matrix(const JointVector& q);

  const KDL::Chain& chain() const { return chain_; }

 private:
  KDL::Chain chain_;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk_;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac_;
  std::unique_ptr<KDL::ChainIdSolver_RNE> id_;
  std::unique_ptr<KDL::ChainDynParam> dyn_;
  KDL::JntArray q_, qd_, qdd_, tau_;
  KDL::Jacobian J_;
  KDL::JntSpaceInertiaMatrix M_;
  KDL::Wrenches f_ext_;
  std::vector<KDL::Frame> frames_;
};

}  // namespace juggler

#include "daemon/controller/control_law.hpp"

#include <cmath>

#include "daemon/common/robot_kdl.hpp"

namespace juggler::controller {

ControlLaw::ControlLaw(const RobotDescription& robot, const ControllerConfig& config)
    : chain_empty_(build_chain(robot, 0.0)),
      chain_held_(build_chain(robot, config.held_mass_kg, config.held_radius_m)),
      q_(kNumJoints),
      qd_(kNumJoints),
      qdd_(kNumJoints),
      tau_(kNumJoints),
      f_ext_(chain_empty_.getNrOfSegments(), KDL::Wrench::Zero()),
      kp_(config.kp),
      kd_(config.kd),
      robot_damping_(config.robot_damping),
      robot_stiffness_(config.robot_stiffness),
      damping_ratio_(config.robot_damping_ratio),
      mass_(kNumJoints),
      at_measured_(config.dynamics_at_measured) {
  // With the robot compensating gravity (FRI torque mode) the overlay's model runs without gravity.
  const KDL::Vector g = config.robot_compensates_gravity ? KDL::Vector::Zero() : KDL::Vector(0, 0, -kGravity);
  id_empty_ = std::make_unique<KDL::ChainIdSolver_RNE>(chain_empty_, g);
  id_held_ = std::make_unique<KDL::ChainIdSolver_RNE>(chain_held_, g);
  if (damping_ratio_ > 0) dyn_ = std::make_unique<KDL::ChainDynParam>(chain_empty_, KDL::Vector::Zero());
}

JointVector ControlLaw::robot_damping(const KDL::JntArray& q) {
  if (!dyn_) return robot_damping_;
  dyn_->JntToMass(q, mass_);
  JointVector d;
  for (int i = 0; i < kNumJoints; ++i)
    d(i) = 2 * damping_ratio_ * std::sqrt(robot_stiffness_(i) * mass_(i, i));
  return d;
}

JointVector ControlLaw::feedforward(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                                    bool holding_ball) {
  q_.data = q;
  qd_.data = qd;
  qdd_.data = qdd;
  (holding_ball ? id_held_ : id_empty_)->CartToJnt(q_, qd_, qdd_, f_ext_, tau_);
  return tau_.data;
}

JointVector ControlLaw::torque(const JointSample& des, const RobotState& meas, bool holding_ball) {
  const JointVector ff = at_measured_ ? feedforward(meas.q, meas.qd, des.qdd, holding_ball)
                                      : feedforward(des.q, des.qd, des.qdd, holding_ball);
  q_.data = meas.q;
  return ff + kp_.cwiseProduct(des.q - meas.q) + kd_.cwiseProduct(des.qd - meas.qd) +
         robot_damping(q_).cwiseProduct(des.qd);
}

}  // namespace juggler::controller

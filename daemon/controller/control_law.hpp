// The control law: tau = M(q) qdd_des + C(q, qd) qd [+ g(q)] from KDL's recursive Newton-Euler on the
// spline's analytic derivatives, plus PD on the tracking error, plus D_robot qd_des: the robot side's joint
// impedance damps the measured velocity (tau_robot = K (q_cmd - q) - D qd), which would drag a moving arm
// behind its plan by D qd / (K + kp). Two chains: without and with the held ball.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <memory>

#include "daemon/common/bspline.hpp"
#include "daemon/controller/controller_config.hpp"
#include "daemon/controller/controller_types.hpp"

namespace juggler::controller {

//! Inverse dynamics + PD; buffers sized at construction, torque() is allocation-free.
class ControlLaw {
 public:
  ControlLaw(const RobotDescription& robot, const ControllerConfig& config);

  //! Real-time: the overlay torque [Nm] for desired `des` at the measured `meas`.
  JointVector torque(const JointSample& des, const RobotState& meas, bool holding_ball);
  //! Real-time: the feed-forward part only, at (q, qd, qdd) [Nm].
  JointVector feedforward(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                          bool holding_ball);

 private:
  KDL::Chain chain_empty_, chain_held_;
  std::unique_ptr<KDL::ChainIdSolver_RNE> id_empty_, id_held_;
  KDL::JntArray q_, qd_, qdd_, tau_;
  KDL::Wrenches f_ext_;
  //! The robot's damping at q: constant, or damping ratio x 2 sqrt(K M_ii(q)) (M from KDL, without the ball).
  JointVector robot_damping(const KDL::JntArray& q);
  JointVector kp_, kd_, robot_damping_, robot_stiffness_;
  double damping_ratio_;
  std::unique_ptr<KDL::ChainDynParam> dyn_;
  KDL::JntSpaceInertiaMatrix mass_;
  bool at_measured_;
};

}  // namespace juggler::controller

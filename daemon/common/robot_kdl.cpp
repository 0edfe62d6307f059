#include "daemon/common/robot_kdl.hpp"

namespace juggler {
namespace {

KDL::Vector kv(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::RotationalInertia kri(const Eigen::Matrix3d& I) {
  return KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
}

KDL::RigidBodyInertia box_inertia(double m, const Eigen::Vector3d& half, const Eigen::Vector3d& centre) {
  const double a = 2 * half.x(), b = 2 * half.y(), c = 2 * half.z();
  return KDL::RigidBodyInertia(m, kv(centre),
                               KDL::RotationalInertia(m * (b * b + c * c) / 12, m * (a * a + c * c) / 12,
                                                      m * (a * a + b * b) / 12, 0, 0, 0));
}

}  // namespace

KDL::Chain build_chain(const RobotDescription& robot, double held_mass_kg, double held_radius_m) {
  // As URDF-to-KDL converters do: segment i goes from link i-1's frame to link i's frame; its joint sits
  // at the joint origin (expressed in link i-1's frame) and its inertia is expressed in its tip frame,
  // which is link i's frame.
  KDL::Chain chain;
  for (int i = 0; i < kNumJoints; ++i) {
    const auto& j = robot.joints[i];
    KDL::Joint joint(j.name, kv(j.origin), kv(j.axis), KDL::Joint::RotAxis);
    KDL::RigidBodyInertia inertia(j.mass_kg, kv(j.com), kri(j.inertia));
    if (i + 1 == kNumJoints) {
      // Link 7 carries the gripper: body and fingers (nominal opening), in link 7's frame.
      const auto& g = robot.gripper;
      const KDL::Frame to_flange(kv(robot.flange));
      inertia =
          inertia + to_flange * KDL::RigidBodyInertia(g.body_mass_kg, kv(g.body_com), kri(g.body_inertia));
      const double half_open = 0.5e-3 * g.nominal_opening_mm;
      for (double side : {-1.0, 1.0}) {
        Eigen::Vector3d c(side * (half_open + g.finger_half_size.x()), 0,
                          g.finger_base_z + g.finger_half_size.z());
        inertia = inertia + to_flange * box_inertia(g.finger_mass_kg, g.finger_half_size, c);
      }
      if (held_mass_kg > 0) {
        const double Ib = 0.4 * held_mass_kg * held_radius_m * held_radius_m;
        inertia = inertia + to_flange * KDL::RigidBodyInertia(held_mass_kg, kv(g.grasp_point),
                                                              KDL::RotationalInertia(Ib, Ib, Ib, 0, 0, 0));
      }
    }
    chain.addSegment(KDL::Segment(j.name + "_link", joint, KDL::Frame(kv(j.origin)), inertia));
  }
  // The tip: the grasp point (held ball centre), rigidly on link 7.
  chain.addSegment(KDL::Segment("grasp_point", KDL::Joint(KDL::Joint::None),
                                KDL::Frame(kv(robot.flange + robot.gripper.grasp_point))));
  return chain;
}

RobotKinematics::RobotKinematics(const RobotDescription& robot, double held_mass_kg, double held_radius_m)
    : chain_(build_chain(robot, held_mass_kg, held_radius_m)),
      q_(kNumJoints),
      qd_(kNumJoints),
      qdd_(kNumJoints),
      tau_(kNumJoints),
      J_(kNumJoints),
      M_(kNumJoints),
      f_ext_(chain_.getNrOfSegments(), KDL::Wrench::Zero()),
      frames_(chain_.getNrOfSegments()) {
  fk_ = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain_);
  jac_ = std::make_unique<KDL::ChainJntToJacSolver>(chain_);
  id_ = std::make_unique<KDL::ChainIdSolver_RNE>(chain_, KDL::Vector(0, 0, -kGravity));
  dyn_ = std::make_unique<KDL::ChainDynParam>(chain_, KDL::Vector(0, 0, -kGravity));
}

namespace {
Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    T.translation()(r) = f.p(r);
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
  }
  return T;
}
}  // namespace

Eigen::Isometry3d RobotKinematics::grasp_pose(const JointVector& q) {
  q_.data = q;
  KDL::Frame f;
  fk_->JntToCart(q_, f);
  return to_eigen(f);
}

void RobotKinematics::link_poses(const JointVector& q, std::vector<Eigen::Isometry3d>& out) {
  q_.data = q;
  fk_->JntToCart(q_, frames_);
  out.resize(frames_.size());
  for (std::size_t i = 0; i < frames_.size(); ++i) out[i] = to_eigen(frames_[i]);
}

Eigen::Matrix<double, 6, kNumJoints> RobotKinematics::jacobian(const JointVector& q) {
  q_.data = q;
  jac_->JntToJac(q_, J_);
  return J_.data;
}

JointVector RobotKinematics::inverse_dynamics(const JointVector& q, const JointVector& qd,
                                              const JointVector& qdd) {
  q_.data = q;
  qd_.data = qd;
  qdd_.data = qdd;
  id_->CartToJnt(q_, qd_, qdd_, f_ext_, tau_);
  return tau_.data;
}

JointVector RobotKinematics::gravity(const JointVector& q) {
  q_.data = q;
  dyn_->JntToGravity(q_, tau_);
  return tau_.data;
}

Eigen::Matrix<double, kNumJoints, kNumJoints> RobotKinematics::mass_matrix(const JointVector& q) {
  q_.data = q;
  dyn_->JntToMass(q_, M_);
  return M_.data;
}

}  // namespace juggler

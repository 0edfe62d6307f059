// Arm-side helpers of the planner: grasp-point kinematics, joint velocities by the (limit-weighted)
// pseudo-inverse of the translational Jacobian with a null-space pull toward a comfortable posture,
// differential IK, and the search for good throw configurations.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "daemon/common/robot_kdl.hpp"

namespace juggler::planner {

//! Options of the resolved-rate / differential-IK steps.
struct IkOptions {
  double null_gain = 2.0;     //!< [1/s] pull toward the comfortable posture in the null space
  double tilt_weight = 0.3;   //!< [m/rad] weight of the gripper-axis tilt in the IK task (0: position only)
  int max_iterations = 60;    //!< differential-IK iterations
  double tolerance_m = 1e-7;  //!< [m] position tolerance
  double range_margin_rad = 0.087;  //!< [rad] distance kept from the joint ranges
};

//! Result of a differential IK.
struct IkResult {
  JointVector q = JointVector::Zero();  //!< [rad]
  double error_m = 0;                   //!< [m] remaining position error
  int iterations = 0;
  bool ok = false;  //!< converged within the joint ranges (minus margin)
};

//! Kinematics of the grasp point with planner-specific helpers; owns a RobotKinematics (not thread-safe).
class Arm {
 public:
  explicit Arm(const RobotDescription& robot, IkOptions options = {});

  Eigen::Vector3d position(const JointVector& q);  //!< [m] grasp point (held ball centre), world
  Eigen::Vector3d axis(const JointVector& q);      //!< gripper z axis (the direction the ball leaves along)
  Eigen::Matrix<double, 3, kNumJoints> jacobian_v(const JointVector& q);  //!< translational 3x7
  Eigen::Matrix3d rotation(
      const JointVector& q);  //!< grasp frame in the world (columns: x closing axis, y, z axis)
  //! [m/s^2] dJ/dt qd: the grasp point's acceleration at q, qd when qdd = 0 (central differences along qd).
  Eigen::Vector3d velocity_product(const JointVector& q, const JointVector& qd);

  //! Joint acceleration at (q, qd) for a hand acceleration a = a_centre + R delta, delta within +- box (grasp
  //! frame R): a_centre itself if no joint then needs more than `share` of its limit, else the acceleration
  //! nearest a_centre toward the one using the joints least (min sum_i (qdd_i / qdd_max_i)^2) that keeps
  //! within `share`, or that one. Weighted pseudo-inverse of the translational Jacobian (no null-space
  //! motion); `a_out` receives the chosen hand acceleration (world).
  JointVector contact_acceleration(const JointVector& q, const JointVector& qd,
                                   const Eigen::Vector3d& a_centre, const Eigen::Vector3d& box,
                                   const JointVector& qdd_max, double share,
                                   Eigen::Vector3d* a_out = nullptr);
  //! Joint jerk at (q, qd, qdd) for a hand jerk within +- box (grasp frame) that uses the joints least
  //! (weights qddd_max).
  JointVector contact_jerk(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                           const Eigen::Vector3d& box, const JointVector& qddd_max);

  //! qd = Aw+ b + (I - Aw+ A) k (q_comfort - q), Aw+ weighted by the velocity limits; the task A qd = b is
  //! the hand velocity v plus (tilt_weight > 0) no tilting of the gripper axis.
  //! `bias_rad_s` (optional) is added in the null space too: a joint velocity the motion should keep.
  JointVector joint_velocity(const JointVector& q, const Eigen::Vector3d& v_mps, const JointVector& q_comfort,
                             const JointVector* bias_rad_s = nullptr);

  //! The joint velocity giving hand velocity v with the smallest max_i |qd_i| / qd_max_i (Lawson's
  //! iteratively reweighted least squares toward the Chebyshev solution): the fastest use of the joints.
  JointVector minmax_joint_velocity(const JointVector& q, const Eigen::Vector3d& v_mps, int iterations = 80);

  //! Differential IK from q_start to a grasp point p_target, keeping the gripper axis near `axis_target`,
  //! with a null-space pull toward q_comfort.
  IkResult solve_ik(const JointVector& q_start, const Eigen::Vector3d& p_target,
                    const Eigen::Vector3d& axis_target, const JointVector& q_comfort);

  //! Fastest hand speed [m/s] along unit `dir` at q (min-max joint velocity scaled to the velocity limits);
  //! `binding_joint` receives the joint that limits it.
  double max_speed_along(const JointVector& q, const Eigen::Vector3d& dir, int* binding_joint = nullptr);

  //! Normalised distance of q from the joint ranges: min_i (distance to nearest bound) / (half range), in [0,
  //! 1].
  double range_clearance(const JointVector& q) const;

  //! Searches around q_seed for a configuration with the gripper axis along `axis_target`, high speed
  //! capability along `dir` and clearance from the joint ranges (deterministic, seeded random search).
  JointVector search_configuration(const JointVector& q_seed, const Eigen::Vector3d& dir,
                                   const Eigen::Vector3d& axis_target, int iterations = 400,
                                   unsigned seed = 1);

  bool within_ranges(const JointVector& q, double margin_rad) const;  //!< all joints inside range - margin
  const RobotDescription& robot() const { return robot_; }
  const IkOptions& options() const { return opt_; }
  RobotKinematics& kinematics() { return kin_; }

 private:
  int task(const JointVector& q, const Eigen::Vector3d& v, Eigen::Matrix<double, 5, kNumJoints>* A,
           Eigen::Matrix<double, 5, 1>* b);
  RobotDescription robot_;
  IkOptions opt_;
  RobotKinematics kin_;
  JointVector w_;  //!< velocity weights (vmax^2)
};

}  // namespace juggler::planner

// Arm-side helpers of the planner: grasp-point kinematics, joint velocities by the (limit-weighted)
// pseudo-inverse of the translational Jacobian with a null-space pull toward a comfortable posture,
// differential IK, tracking of a ballistic path, and the search for good throw configurations.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "robot_description.hpp"
#include "robot_kdl.hpp"

namespace juggler::planner {

//! Options of the resolved-rate / differential-IK steps.
struct IkOptions {
  double null_gain = 2.0;        //!< [1/s] pull toward the comfortable posture in the null space
  double tilt_weight = 0.3;      //!< [m/rad] weight of the gripper-axis tilt in the IK task (0: position only)
  int max_iterations = 60;       //!< differential-IK iterations
  double tolerance_m = 1e-7;     //!< [m] position tolerance
  double range_margin_rad = 0.087;  //!< [rad] distance kept from the joint ranges
};

//! Result of a differential IK.
struct IkResult {
  JointVector q = JointVector::Zero();  //!< [rad]
  double error_m = 0;                   //!< [m] remaining position error
  int iterations = 0;
  bool ok = false;                      //!< converged within the joint ranges (minus margin)
};

//! Kinematics of the grasp point with planner-specific helpers; owns a RobotKinematics (not thread-safe).
class Arm {
 public:
  explicit Arm(const RobotDescription& robot, IkOptions options = {});

  Eigen::Vector3d position(const JointVector& q);  //!< [m] grasp point (held ball centre), world
  Eigen::Vector3d axis(const JointVector& q);      //!< gripper z axis (the direction the ball leaves along)
  Eigen::Matrix<double, 3, kNumJoints> jacobian_v(const JointVector& q);  //!< translational 3x7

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
  IkResult solve_ik(const JointVector& q_start, const Eigen::Vector3d& p_target, const Eigen::Vector3d& axis_target,
                    const JointVector& q_comfort);

  //! Fastest hand speed [m/s] along unit `dir` at q (min-max joint velocity scaled to the velocity limits);
  //! `binding_joint` receives the joint that limits it.
  double max_speed_along(const JointVector& q, const Eigen::Vector3d& dir, int* binding_joint = nullptr);

  //! Normalised distance of q from the joint ranges: min_i (distance to nearest bound) / (half range), in [0, 1].
  double range_clearance(const JointVector& q) const;

  //! Searches around q_seed for a configuration with the gripper axis along `axis_target`, high speed
  //! capability along `dir` and clearance from the joint ranges (deterministic, seeded random search).
  JointVector search_configuration(const JointVector& q_seed, const Eigen::Vector3d& dir,
                                   const Eigen::Vector3d& axis_target, int iterations = 400, unsigned seed = 1);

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

//! Joint path that makes the grasp point follow a ballistic flight (resolved rate, RK2) over [t0, t1].
struct TrackedPath {
  std::vector<double> t_s;         //!< [s] sample times
  std::vector<JointVector> q;      //!< [rad]
  double max_error_m = 0;          //!< [m] largest grasp-point deviation from the ball at the samples
};

//! Tracks `ball_p(t)`, `ball_v(t)` (callable) from q0 at t0 to t1 with step dt_s.
template <class PosFn, class VelFn>
TrackedPath track_path(Arm& arm, const JointVector& q0, const JointVector& q_comfort, double t0, double t1,
                       double dt_s, PosFn pos, VelFn vel, const JointVector* bias = nullptr,
                       double gain_per_s = 50.0) {
  TrackedPath out;
  const int n = std::max(2, static_cast<int>(std::ceil((t1 - t0) / dt_s - 1e-9)) + 1);
  const double h = (t1 - t0) / (n - 1);
  JointVector q = q0;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + k * h;
    out.t_s.push_back(t);
    out.q.push_back(q);
    out.max_error_m = std::max(out.max_error_m, (arm.position(q) - pos(t)).norm());
    if (k + 1 == n) break;
    auto f = [&](const JointVector& qq, double tt) {
      const Eigen::Vector3d v = vel(tt) + gain_per_s * (pos(tt) - arm.position(qq));
      return arm.joint_velocity(qq, v, q_comfort, bias);
    };
    const JointVector k1 = f(q, t);
    const JointVector k2 = f(q + h * k1, t + h);
    q += 0.5 * h * (k1 + k2);
  }
  return out;
}

}  // namespace juggler::planner

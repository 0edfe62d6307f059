// Clamped B-splines of the 7 joint positions with analytic derivatives (NURBS Book, A2.2/A2.3).
// Evaluation is allocation-free; construction and derivative() allocate (planner / plan intake only).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "daemon/common/robot_description.hpp"

namespace juggler {

constexpr int kMaxSplineDegree = 7;  //!< highest degree accepted

//! Position, velocity, acceleration and jerk of the joints at one instant.
struct JointSample {
  JointVector q = JointVector::Zero();     //!< [rad]
  JointVector qd = JointVector::Zero();    //!< [rad/s]
  JointVector qdd = JointVector::Zero();   //!< [rad/s^2]
  JointVector qddd = JointVector::Zero();  //!< [rad/s^3]
};

//! A clamped B-spline q(t), t in [t_begin, t_end] seconds.
class BSpline {
 public:
  using ControlPoints = Eigen::Matrix<double, Eigen::Dynamic, kNumJoints, Eigen::RowMajor>;

  BSpline() = default;
  //! Throws std::invalid_argument naming the defect (sizes, order, clamping, finiteness).
  BSpline(int degree, std::vector<double> knots, ControlPoints control_points);

  //! Returns an empty string when (degree, knots, points) make a valid clamped spline, else the reason.
  static std::string validate(int degree, const std::vector<double>& knots, int num_control_points);

  //! Uniform clamped knot vector of `num_control_points` over [0, duration].
  static std::vector<double> uniform_knots(int degree, int num_control_points, double duration);

  int degree() const { return degree_; }
  double t_begin() const { return knots_.empty() ? 0.0 : knots_[degree_]; }
  double t_end() const { return knots_.empty() ? 0.0 : knots_[knots_.size() - 1 - degree_]; }
  const std::vector<double>& knots() const { return knots_; }
  const ControlPoints& control_points() const { return P_; }
  bool empty() const { return knots_.empty(); }

  //! Samples q and derivatives up to `order` (<= 3) at t, clamped to [t_begin, t_end]. No allocation.
  JointSample evaluate(double t, int order = 2) const;

  //! The derivative spline (degree - 1).
  BSpline derivative() const;

  //! Basis function values B_i(t) for all i (dense row, used to build linear constraints).
  Eigen::RowVectorXd basis_row(double t, int derivative_order = 0) const;

 private:
  int find_span(double t) const;
  int degree_ = 0;
  std::vector<double> knots_;
  ControlPoints P_;
};

}  // namespace juggler

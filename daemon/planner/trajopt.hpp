// Kinematic trajectory optimisation of one joint-space B-spline segment of fixed duration (seed problem 2):
// boundary q, qd, qdd; limits on q, qd, qdd through the control points of the spline and of its derivative
// splines (convex hull: linear constraints that hold for the whole segment); minimum path length.
// The problem separates per joint (same basis, same constraint matrix), so one KKT factorisation serves all
// seven joints; only joints whose KKT solution breaks a hull limit are re-solved on the null space of the
// equalities, as a strictly convex QP (dual active set, qp.hpp; or NLopt SLSQP), with the null-space basis,
// the reduced Hessian and its factor set up once per segment.
#pragma once

#include <string>

#include "daemon/common/bspline.hpp"
#include "daemon/common/robot_description.hpp"

namespace juggler::planner {

//! State at one end of a segment; unset parts are free.
struct Boundary {
  JointVector q = JointVector::Zero(), qd = JointVector::Zero(), qdd = JointVector::Zero();
  bool has_q = true, has_qd = true, has_qdd = true;
  JointVector qddd =
      JointVector::Zero();  //!< [rad/s^3] jerk at a contact instant (its window piece); never a constraint
};

//! Joint limits used by the optimiser (already shrunk by the planner's margins).
struct JointLimits {
  JointVector q_lower, q_upper;  //!< [rad]
  JointVector qd_max;            //!< [rad/s]
  JointVector qdd_max;           //!< [rad/s^2]
};

//! Solver for the joints whose KKT solution breaks a hull limit.
enum class HullSolver {
  Qp,     //!< dense dual active-set QP (Goldfarb-Idnani, qp.hpp): exact optimum or a proof of infeasibility
  Slsqp,  //!< NLopt SLSQP within nlopt_max_evals / nlopt_max_time_s
};
//! Printable name ("qp", "slsqp").
const char* hull_solver_name(HullSolver s);

//! Options of the segment optimiser.
struct TrajOptOptions {
  int degree = 5;                //!< B-spline degree (5: continuous acceleration and jerk across knots)
  double knot_spacing_s = 0.04;  //!< [s] target knot interval
  int min_intervals = 2;         //!< at least this many knot intervals
  double w_length = 1.0;         //!< weight of sum ||P_{i+1} - P_i||^2 (the seed's path length)
  double w_accel_s2 = 0.01;      //!< [s^2] weight of the acceleration control points (times interval^2)
  bool repair = true;  //!< re-solve joints whose KKT solution breaks a hull limit (else: infeasible)
  HullSolver solver = HullSolver::Qp;  //!< how (repair)
  int qp_max_iterations = 500;         //!< per joint (Qp): constraint additions + drops
  int nlopt_max_evals = 300;           //!< per joint (Slsqp)
  double nlopt_max_time_s = 0.002;     //!< [s] per joint (Slsqp: a real-time budget; the result is checked)
  double hull_shrink = 0.999;          //!< optimise against this share of each limit (slack for tolerances)
};

//! Kind of a limit.
enum class LimitKind { None, Position, Velocity, Acceleration, Torque, Tracking, Boundary, Solver, Floor };
//! Printable name of a limit kind.
const char* limit_name(LimitKind k);

//! Result of one segment solve.
struct SegmentResult {
  BSpline spline;           //!< t in [0, duration]
  bool ok = false;          //!< all hull limits hold
  bool used_nlopt = false;  //!< the KKT solution alone broke a limit: a repair ran (whichever `solver`)
  LimitKind binding = LimitKind::None;  //!< the limit nearest (ok) or most broken (not ok)
  int binding_joint = -1;
  double worst_ratio = 0;  //!< max over joints and kinds of |value| / limit (hull), > 1 broken
  std::string why;         //!< reason when not ok
};

//! Least-squares B-spline fit of samples (t_k, q_k) over [t_begin, t_end], shifted to start at 0.
BSpline fit_samples(const std::vector<double>& t_s, const std::vector<JointVector>& q, int degree,
                    int num_control_points);

//! Solves one segment of `duration_s` from `start` to `end` within `limits`.
SegmentResult solve_segment(double duration_s, const Boundary& start, const Boundary& end,
                            const JointLimits& limits, const TrajOptOptions& options = {});

}  // namespace juggler::planner

namespace juggler::planner {
//! Max over joints of |control point| / limit for q (about the range centre), qd and qdd hull points of s.
double hull_ratio(const BSpline& s, const JointLimits& limits, LimitKind* kind = nullptr,
                  int* joint = nullptr);
//! The same ratio from samples every dt_s (and the end) instead of the control points (short pieces).
double sampled_ratio(const BSpline& s, const JointLimits& limits, double dt_s, LimitKind* kind = nullptr,
                     int* joint = nullptr);
}  // namespace juggler::planner

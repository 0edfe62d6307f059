// Small dense strictly convex quadratic programme
//   min 1/2 z'Q z + c'z   s.t.   G z <= h          (Q symmetric positive definite)
// solved with the dual active-set method of Goldfarb & Idnani (1983): start at the unconstrained minimum
// (dual feasible), add the most violated constraint, step in the primal and dual spaces, drop an active
// constraint whose multiplier would turn negative, until no constraint is violated (primal feasible: optimal)
// or a violated constraint cannot be satisfied (infeasible). The active set is kept as J = L^-T Q_R and an
// upper-triangular R with L L' = Q (Cholesky) and L^-1 N_A = Q_R [R; 0]; adding and dropping a constraint
// update J and R with Givens rotations. Q, its factor and G are set once (setup) and shared by any number of
// solves with different c and h (the planner solves the seven joints of a segment with one setup).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace juggler::planner {

//! Constraint matrices are stored by rows (the method reads one row at a time).
using QpRowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

//! InvalidProblem: Q not positive definite or sizes that do not match.
enum class QpStatus { Optimal, Infeasible, IterationLimit, InvalidProblem };
//! Printable name of a status.
const char* qp_status_name(QpStatus s);

struct QpOptions {
  int max_iterations = 1000;  //!< cap on the steps (each adds or drops one constraint)
  //! row j (scaled to unit norm) is violated when its slack < -tol * max(1, |h_j|)
  double feasibility_tol = 1e-9;
  //! a new row is dependent on the active ones when the share of J'n outside their span is below this
  double dependency_tol = 1e-10;
};

struct QpResult {
  QpStatus status = QpStatus::IterationLimit;
  int iterations = 0;       //!< steps taken
  Eigen::VectorXd z;        //!< the solution (Optimal), else the last iterate
  Eigen::VectorXd lambda;   //!< multipliers of G z <= h (size m, >= 0, 0 for inactive rows)
  std::vector<int> active;  //!< indices of the active rows at the end
  double objective = 0;     //!< 1/2 z'Qz + c'z at z
};

class DenseQp {
 public:
  //! Factorises Q (n x n, symmetric positive definite) and keeps G (m x n). False if Q is not positive
  //! definite (the solver then refuses to solve).
  bool setup(const Eigen::MatrixXd& Q, const QpRowMatrix& G);
  bool ready() const { return ready_; }
  int num_variables() const { return static_cast<int>(Q_.rows()); }
  int num_constraints() const { return static_cast<int>(G_.rows()); }
  //! Solves for this c (n) and h (m). The workspace is allocated by setup and reused.
  QpResult solve(const Eigen::VectorXd& c, const Eigen::VectorXd& h, const QpOptions& options = {});

 private:
  void add_constraint(int p, double u_p);
  void drop_constraint(int l);

  bool ready_ = false;
  Eigen::MatrixXd Q_;      // n x n
  QpRowMatrix G_;          // m x n, rows scaled to unit norm (zero rows stay zero)
  Eigen::VectorXd scale_;  // m: norm of each row of the caller's G
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd J0_;  // L^-T
  // workspace
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd x_, s_, hn_, d_, step_, r_, u_, Gstep_;
  std::vector<int> active_;
  std::vector<char> is_active_;
  int q_ = 0;  // number of active constraints
};

//! One-off convenience: setup + solve (InvalidProblem with an empty z if Q is not positive definite).
QpResult solve_qp(const Eigen::MatrixXd& Q, const Eigen::VectorXd& c, const QpRowMatrix& G,
                  const Eigen::VectorXd& h, const QpOptions& options = {});

}  // namespace juggler::planner

#pragma once
/// A dense solver for small strictly convex quadratic programmes, the optimiser
/// of the receding-horizon controller (docs/control.md, "The QP solver").

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string_view>
#include <vector>

namespace supercav {

/// minimise 1/2 x^T H x + f^T x over x in R^n subject to
///
///   lower <= x <= upper            (n simple bounds),
///   row_lower <= G x <= row_upper  (m general rows, G is m x n).
///
/// H must be symmetric positive definite. An infinite bound is an absent bound,
/// so one-sided and free entries need no special form.
struct QpProblem {
  Eigen::MatrixXd H;
  Eigen::VectorXd f;
  Eigen::VectorXd lower, upper;
  Eigen::MatrixXd G;
  Eigen::VectorXd row_lower, row_upper;

  /// An unconstrained problem of n variables and m rows (bounds at +-infinity).
  QpProblem(int variables = 0, int rows = 0);
};

/// How a solve ended.
enum class QpStatus {
  optimal,          ///< the KKT conditions hold to the tolerance
  infeasible,       ///< the constraints admit no point (a violated bound cannot be reached)
  not_convex,       ///< H is not positive definite
  iteration_limit,  ///< QpOptions::max_iterations active-set changes without convergence
};

/// "optimal", "infeasible", ...
std::string_view to_string(QpStatus status);

/// The solution and its certificate. The multipliers satisfy the stationarity
/// condition H x + f = box_multipliers + G^T row_multipliers, with a positive
/// multiplier on an active lower bound, a negative one on an active upper bound
/// and zero on an inactive one.
struct QpSolution {
  QpStatus status = QpStatus::optimal;
  Eigen::VectorXd x;
  double objective = 0.0;  ///< 1/2 x^T H x + f^T x
  Eigen::VectorXd box_multipliers;
  Eigen::VectorXd row_multipliers;
  int iterations = 0;      ///< constraints added plus constraints dropped
};

/// Tolerances of the solver.
struct QpOptions {
  double feasibility_tolerance = 1e-9;  ///< a constraint counts as violated below -tolerance (units of its row)
  int max_iterations = 1000;            ///< active-set changes before giving up
};

/// Goldfarb and Idnani's dual active-set method (Math. Programming 27, 1983):
/// it starts at the unconstrained minimum -H^-1 f and adds the most violated
/// constraint, dropping any whose multiplier would turn negative, until the point
/// is feasible. Every iterate is dual feasible and the objective only grows, so
/// no feasible starting point is needed and termination is finite. The active
/// set is held as a QR factorisation of L^-1 N_A (H = L L^T), updated by Givens
/// rotations. A constraint whose bounds are equal is an equality in effect.
///
/// The workspace is sized once for n variables and m rows; solve() of a problem
/// of that size does not allocate.
class QpSolver {
 public:
  QpSolver(int variables, int rows, QpOptions options = {});

  /// Solves `problem`; the result stays valid until the next solve. Throws
  /// std::invalid_argument when the problem's sizes differ from the solver's.
  const QpSolution& solve(const QpProblem& problem);

 private:
  // Constraint ids: [0, n) lower bounds, [n, 2n) upper bounds, [2n, 2n + m)
  // lower row bounds, [2n + m, 2n + 2m) upper row bounds; each as N_i^T x >= b_i.
  double normal_dot(const QpProblem& p, int id, const Eigen::VectorXd& v) const;
  void normal_times(const QpProblem& p, int id, Eigen::VectorXd& out) const;  // J^T N_i
  double slack(const QpProblem& p, int id) const;                             // N_i^T x - b_i
  void add_active(int id);
  void drop_active(int position);
  void write_multipliers();

  int n_, m_;
  QpOptions options_;
  Eigen::LLT<Eigen::MatrixXd> cholesky_;
  Eigen::MatrixXd J_;  // L^-T Q
  Eigen::MatrixXd R_;  // upper triangular, first `active_count_` columns used
  Eigen::VectorXd d_, step_, dual_step_, normal_, dual_;
  std::vector<int> active_;
  std::vector<char> is_active_;
  int active_count_ = 0;
  QpSolution solution_;
};

/// The problem as JSON {"H": [[...]], "f": [...], "lower", "upper", "G",
/// "row_lower", "row_upper"}, infinite bounds as null: for recorded test problems.
nlohmann::json qp_problem_json(const QpProblem& problem);

/// Reads qp_problem_json's format; throws std::invalid_argument on inconsistent sizes.
QpProblem qp_problem_from_json(const nlohmann::json& json);

}  // namespace supercav

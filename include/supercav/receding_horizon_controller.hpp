#pragma once
/// A constrained receding-horizon (model predictive) tracking controller: hard
/// limits on both deflections and their rates, a preview of the manoeuvre, the
/// cavity memory and the planing force in the prediction, and a soft limit on
/// immersion (docs/control.md).

#include "supercav/controller.hpp"
#include "supercav/history.hpp"
#include "supercav/qp.hpp"
#include "supercav/reference.hpp"
#include "supercav/vehicle.hpp"

#include <optional>
#include <string>
#include <vector>

namespace supercav {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix62 = Eigen::Matrix<double, 6, 2>;

/// Exact zero-order-hold discretisation, over one prediction step h, of plant and
/// actuators y = [z, theta, w, q, delta_f, delta_c]:
///
///   y' = Ac y + Bc u + p F_p + g,  Ac = [[A, B], [0, -Omega]],  Bc = [0; Omega],
///
/// with Omega = diag(actuator bandwidths), p = [0, 0, pv, 0, 0], g = [0, 0, gv, 0, 0],
/// and u and F_p held over the step: y_{k+1} = Ad y_k + Bd u_k + pd F_p,k + gd.
struct PredictionModel {
  Matrix6 Ad;
  Matrix62 Bd;
  Vector6 pd;  ///< response to a unit planing force held over the step
  Vector6 gd;  ///< response to gravity over the step
};

/// Ad, Bd, pd, gd from the matrix exponential of the augmented 10 x 10 system.
PredictionModel prediction_model(const LinearModel& linear, const Vector2& bandwidth, double step);

/// The stabilising solution P of the discrete algebraic Riccati equation with a
/// cross weight S (stage cost y'Qy + 2 y'Su + u'Ru):
///
///   P = Q + A'PA - (A'PB + S)(R + B'PB)^-1 (B'PA + S'),
///
/// by fixed-point iteration from P = Q. Throws std::invalid_argument when it does
/// not converge (an undetectable or unstabilisable pair).
Matrix6 discrete_riccati(const Matrix6& A, const Matrix62& B, const Matrix6& Q, const Eigen::Matrix2d& R,
                         const Matrix62& S);

/// The law's terminal weight: the infinite-horizon cost of its stage cost on the
/// planing-free prediction model over one prediction step (discrete_riccati, and
/// its std::invalid_argument when that has no stabilising solution).
Matrix6 terminal_weight(const PredictionModel& model, const Vector2& bandwidth, const RecedingHorizonParams& params);

/// The problem, naming the receding-horizon keys, when the law cannot be built
/// for this linear model and these actuator bandwidths (no terminal weight), so
/// that a scenario is refused before it runs rather than when it starts.
std::optional<FieldProblem> terminal_weight_problem(const LinearModel& linear, const Vector2& bandwidth,
                                                    const RecedingHorizonParams& params);

/// The deflections that make the linear model follow the reference exactly,
/// planing ignored (the reference's feedforward):
///
///   u_ref = b^-1 ([z''_ref + V q_ref, theta''_ref] - a [w_ref, q_ref] - gv),
///   w_ref = z'_ref + V theta_ref,  q_ref = theta'_ref.
Deflection reference_feedforward(const LinearModel& linear, const ReferencePoint& reference);

/// Receding-horizon tracking of the manoeuvre. Every `solve_interval` it solves
///
///   min J  over the input moves U and the immersion slack s >= 0, subject to
///   |u_j| <= delta_max,  |u_j - delta(t_j)| <= delta'_max / omega_a  (per channel),
///   |e_k| - gap0 <= h_max + s,  k = 1..N,
///
/// on the prediction model, linearised in the planing force about the trajectory
/// the previous plan gives from the current measurement. The delayed state
/// x(t_k - tau_hat) is the controller's memory of its measurements while
/// t_k - tau_hat lies in the past and the prediction's own earlier state beyond.
/// Between solves the plan is followed, each command projected onto the limits
/// at the measured actuator positions, so the plant never has to clip one.
class RecedingHorizonController final : public Controller {
 public:
  /// Throws std::invalid_argument when the decoupling matrix is singular or the
  /// terminal Riccati equation has no stabilising solution.
  explicit RecedingHorizonController(const ControllerSetup& setup);

  /// Stores the measurement, re-plans when due, returns the plan's command for t.
  /// Throws ControllerFailure when the optimisation fails.
  Deflection compute(double t, const Measurement& measured, const ReferencePoint& reference) override;
  /// Forgets the memory and the plan.
  void reset() override;

  /// The last QP as solved (in the scaled variables), for recording test problems.
  const QpProblem& last_problem() const { return problem_; }
  /// Number of prediction steps N and of input moves.
  int steps() const { return steps_; }
  int moves() const { return moves_; }

 private:
  struct DelayedSource {
    bool predicted = false;  // false: from the memory
    int index = 0;           // predicted: x(t_k - tau_hat) = (1 - weight) x_index + weight x_index+1
    double weight = 0.0;
  };
  void plan(double t, const Vector6& y0);
  Deflection planned_input(double offset) const;  // the current plan at t_plan + offset
  Deflection limited(const Deflection& u, const Deflection& delta) const;

  Vehicle vehicle_;
  ManeuverParams maneuver_;
  RecedingHorizonParams params_;
  double assumed_delay_;
  double sample_time_;
  int steps_, moves_, solve_every_;
  PredictionModel model_;
  Matrix6 terminal_factor_;  // U with P = U'U
  Vector2 bandwidth_, max_deflection_, max_step_;  // max_step = max rate / bandwidth (inf: none)
  std::vector<DelayedSource> delayed_;  // per prediction step 0..N

  // Per-run state.
  StateHistory memory_;
  Eigen::VectorXd plan_;
  double plan_time_ = 0.0;
  bool has_plan_ = false;
  long samples_ = 0;

  // Workspace, sized once.
  Eigen::MatrixXd sensitivity_;  // rows 6k..6k+5: dy_k/dU
  Eigen::MatrixXd nominal_;      // column k: the linearisation trajectory y_k
  Eigen::MatrixXd offsets_;      // column k: c_k in y_k = c_k + S_k U
  std::vector<PlantState> remembered_;  // per step 0..N not predicted: x(t_k - tau_hat) from the memory
  Eigen::VectorXd previous_moves_;
  Eigen::MatrixXd residual_;     // weighted cost residuals, affine in U
  Eigen::VectorXd residual_offset_;
  Eigen::RowVectorXd row_workspace_;
  Eigen::VectorXd variable_scale_;
  QpProblem problem_;
  QpSolver solver_;
};

}  // namespace supercav

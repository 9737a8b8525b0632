#include "supercav/receding_horizon_controller.hpp"

#include "supercav/planing.hpp"

#include <Eigen/LU>
#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace supercav {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
// Commands are projected a hair inside the rate limit, so that rounding in the
// plant's own rate cannot count them as clipped.
constexpr double rate_margin = 1.0 - 1e-9;

Vector2 channel_values(const ActuatorChannel& fin, const ActuatorChannel& cavitator,
                       std::optional<double> ActuatorChannel::*limit) {
  return Vector2((fin.*limit).value_or(infinity), (cavitator.*limit).value_or(infinity));
}

int whole(double ratio) { return static_cast<int>(std::llround(ratio)); }

}  // namespace

std::optional<FieldProblem> RecedingHorizonParams::validate(double assumed_delay, double sample_time) const {
  const auto key = [](std::string_view leaf) { return "controller.receding_horizon." + std::string(leaf); };
  if (auto p = first_not_positive({{"controller.receding_horizon.horizon", horizon},
                                   {"controller.receding_horizon.prediction_step", prediction_step},
                                   {"controller.receding_horizon.solve_interval", solve_interval},
                                   {"controller.receding_horizon.depth_weight", depth_weight},
                                   {"controller.receding_horizon.pitch_weight", pitch_weight},
                                   {"controller.receding_horizon.input_weight", input_weight},
                                   {"controller.receding_horizon.immersion_limit", immersion_limit},
                                   {"controller.receding_horizon.immersion_weight", immersion_weight}})) {
    return p;
  }
  if (auto p = first_negative({{"controller.receding_horizon.rate_weight", rate_weight}})) return p;
  if (move_steps < 1) return FieldProblem{key("move_steps"), fmt::format("must be >= 1, got {}", move_steps)};
  if (horizon < prediction_step * (1.0 - 1e-9)) {
    return FieldProblem{key("horizon"),
                        fmt::format("must be at least one prediction step ({} s), got {}", prediction_step, horizon),
                        {key("prediction_step")}};
  }
  if (prediction_step > assumed_delay * (1.0 + 1e-9)) {
    return FieldProblem{key("prediction_step"),
                        fmt::format("must not exceed the assumed cavity delay tau (1 + delay_error) = {} s, got {}",
                                    assumed_delay, prediction_step),
                        {"controller.delay_error", "vehicle.L", "vehicle.V"}};
  }
  const double samples = solve_interval / sample_time;
  if (samples < 1.0 - 1e-9 || std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    return FieldProblem{key("solve_interval"),
                        fmt::format("must be a positive multiple of the controller's sample time {} s, got {}",
                                    sample_time, solve_interval),
                        {"controller.sample_time", "simulation.dt"}};
  }
  if (horizon / prediction_step > 2000.0) {
    return FieldProblem{key("horizon"),
                        fmt::format("gives {:.0f} prediction steps; at most 2000 are allowed", horizon / prediction_step),
                        {key("prediction_step")}};
  }
  // Past the horizon flown (whole prediction steps) the plan has no moves: the
  // controller would hold its last one, open loop.
  const double flown = std::max(1, whole(horizon / prediction_step)) * prediction_step;
  if (solve_interval > flown * (1.0 + 1e-9)) {
    return FieldProblem{key("solve_interval"),
                        fmt::format("must not exceed the horizon flown, {} s (the horizon in whole prediction "
                                    "steps), past which the plan has no moves, got {}",
                                    flown, solve_interval),
                        {key("horizon"), key("prediction_step")}};
  }
  return std::nullopt;
}

PredictionModel prediction_model(const LinearModel& linear, const Vector2& bandwidth, double step) {
  // Columns: y (6), u (2), F_p (1), gravity (1); the held inputs have zero rows.
  Eigen::Matrix<double, 10, 10> augmented = Eigen::Matrix<double, 10, 10>::Zero();
  augmented.topLeftCorner<4, 4>() = linear.A;
  augmented.block<4, 2>(0, 4) = linear.B;
  augmented.block<2, 2>(4, 4) = -bandwidth.asDiagonal().toDenseMatrix();
  augmented.block<2, 2>(4, 6) = bandwidth.asDiagonal().toDenseMatrix();
  augmented.block<2, 1>(2, 8) = linear.pv;
  augmented.block<2, 1>(2, 9) = linear.gv;
  const Eigen::Matrix<double, 10, 10> transition = (augmented * step).exp();
  return {transition.topLeftCorner<6, 6>(), transition.block<6, 2>(0, 6), transition.block<6, 1>(0, 8),
          transition.block<6, 1>(0, 9)};
}

Matrix6 discrete_riccati(const Matrix6& A, const Matrix62& B, const Matrix6& Q, const Eigen::Matrix2d& R,
                         const Matrix62& S) {
  Matrix6 P = Q;
  for (int i = 0; i < 200000; ++i) {
    const Matrix62 cross = A.transpose() * P * B + S;
    const Eigen::Matrix2d gram = R + B.transpose() * P * B;
    Matrix6 next = Q + A.transpose() * P * A - cross * gram.inverse() * cross.transpose();
    next = 0.5 * (next + next.transpose());
    const double change = (next - P).norm();
    P = next;
    // A diverging P overflows its norm before its entries: stop on either.
    const double size = P.norm();
    if (!std::isfinite(size)) break;
    if (change <= 1e-13 * size) return P;
  }
  throw std::invalid_argument("the terminal Riccati equation has no stabilising solution");
}

Matrix6 terminal_weight(const PredictionModel& model, const Vector2& bandwidth, const RecedingHorizonParams& params) {
  const double h = params.prediction_step;
  const Vector2 rate_weights = params.rate_weight * bandwidth.cwiseAbs2();
  Matrix6 Q = Matrix6::Zero();
  Q(0, 0) = params.depth_weight;
  Q(1, 1) = params.pitch_weight;
  Q.bottomRightCorner<2, 2>() = rate_weights.asDiagonal();
  Matrix62 S = Matrix62::Zero();
  S.bottomRows<2>() = -rate_weights.asDiagonal().toDenseMatrix();
  const Eigen::Matrix2d R = (Vector2::Constant(params.input_weight) + rate_weights).asDiagonal();
  return discrete_riccati(model.Ad, model.Bd, h * Q, h * R, h * S);
}

std::optional<FieldProblem> terminal_weight_problem(const LinearModel& linear, const Vector2& bandwidth,
                                                    const RecedingHorizonParams& params) {
  try {
    terminal_weight(prediction_model(linear, bandwidth, params.prediction_step), bandwidth, params);
    return std::nullopt;
  } catch (const std::invalid_argument&) {
    const auto key = [](std::string_view leaf) { return "controller.receding_horizon." + std::string(leaf); };
    return FieldProblem{key("prediction_step"),
                        fmt::format("gives a terminal cost whose Riccati equation has no stabilising solution "
                                    "(prediction_step = {} s, rate_weight = {}, input_weight = {}, actuator "
                                    "bandwidths {} and {} rad/s); try a shorter step or other weights",
                                    params.prediction_step, params.rate_weight, params.input_weight, bandwidth[0],
                                    bandwidth[1]),
                        {key("rate_weight"), key("input_weight"), key("depth_weight"), key("pitch_weight"),
                         "actuator.bandwidth", "actuator.fin.bandwidth", "actuator.cavitator.bandwidth"}};
  }
}

Deflection reference_feedforward(const LinearModel& linear, const ReferencePoint& r) {
  const Vector2 wq(r.z_dot + linear.V * r.theta, r.q);
  const Vector2 acceleration(r.z_ddot + linear.V * r.q, r.q_dot);
  return linear.b.inverse() * (acceleration - linear.a * wq - linear.gv);
}

RecedingHorizonController::RecedingHorizonController(const ControllerSetup& setup)
    : vehicle_(setup.vehicle),
      maneuver_(setup.maneuver),
      params_(setup.params.receding_horizon),
      assumed_delay_(setup.vehicle.delay * (1.0 + setup.params.delay_error)),
      sample_time_(setup.sample_time),
      steps_(std::max(1, whole(params_.horizon / params_.prediction_step))),
      moves_((steps_ + params_.move_steps - 1) / params_.move_steps),
      solve_every_(std::max(1, whole(params_.solve_interval / setup.sample_time))),
      bandwidth_(setup.actuator.fin.bandwidth, setup.actuator.cavitator.bandwidth),
      max_deflection_(channel_values(setup.actuator.fin, setup.actuator.cavitator, &ActuatorChannel::max_deflection)),
      max_step_(channel_values(setup.actuator.fin, setup.actuator.cavitator, &ActuatorChannel::max_rate)
                    .cwiseQuotient(bandwidth_)),
      memory_(setup.sample_time, assumed_delay_, setup.initial.x),
      plan_(2 * moves_),
      sensitivity_(6 * (steps_ + 1), 2 * moves_),
      nominal_(6, steps_ + 1),
      offsets_(6, steps_ + 1),
      previous_moves_(2 * moves_),
      residual_(6 * steps_ + 6, 2 * moves_),
      residual_offset_(6 * steps_ + 6),
      row_workspace_(2 * moves_),
      variable_scale_(2 * moves_ + 1),
      problem_(2 * moves_ + 1, 2 * (moves_ - 1) + 2 * steps_),
      solver_(2 * moves_ + 1, 2 * (moves_ - 1) + 2 * steps_) {
  if (!has_invertible_decoupling(vehicle_.linear)) {
    throw std::invalid_argument("the decoupling matrix M^-1 B_wq is singular: the reference feedforward is undefined");
  }
  const double h = params_.prediction_step;
  model_ = prediction_model(vehicle_.linear, bandwidth_, h);
  // The horizon's end weighted by the cost beyond it, so that it does not invite a dive.
  terminal_factor_ = terminal_weight(model_, bandwidth_, params_).llt().matrixU();

  // Where each step's delayed state comes from: t_k - tau_hat = t + (k - tau_hat/h) h.
  const double lag = assumed_delay_ / h;
  delayed_.resize(static_cast<std::size_t>(steps_) + 1);
  remembered_.resize(delayed_.size());
  for (int k = 0; k <= steps_; ++k) {
    const double position = k - lag;
    DelayedSource& d = delayed_[static_cast<std::size_t>(k)];
    if (position <= 1e-9) continue;
    d.predicted = true;
    d.index = static_cast<int>(std::floor(position + 1e-9));
    d.weight = std::max(0.0, position - d.index);
  }
  reset();
}

void RecedingHorizonController::reset() {
  memory_.clear();
  has_plan_ = false;
  samples_ = 0;
}

Deflection RecedingHorizonController::planned_input(double offset) const {
  const int step = static_cast<int>(std::floor(offset / params_.prediction_step + 1e-9));
  const int move = std::clamp(step / params_.move_steps, 0, moves_ - 1);
  return plan_.segment<2>(2 * move);
}

Deflection RecedingHorizonController::limited(const Deflection& u, const Deflection& delta) const {
  const Deflection reach = rate_margin * max_step_;
  const Deflection lo = (delta - reach).cwiseMax(-max_deflection_);
  const Deflection hi = (delta + reach).cwiseMin(max_deflection_);
  return u.cwiseMax(lo).cwiseMin(hi);
}

// The plan previews the manoeuvre over its horizon, so it reads the track itself.
Deflection RecedingHorizonController::compute(double t, const Measurement& measured,
                                              const ReferencePoint& /*reference*/) {
  memory_.push(measured.x);
  if (samples_++ % solve_every_ == 0) {
    Vector6 y0;
    y0 << measured.x, measured.delta;
    plan(t, y0);
  }
  return limited(planned_input(t - plan_time_), measured.delta);
}

void RecedingHorizonController::plan(double t, const Vector6& y0) {
  const double h = params_.prediction_step;
  const LinearModel& lm = vehicle_.linear;
  const double gap = vehicle_.cavity.nominal_gap;
  const int N = steps_, M = moves_, nu = 2 * M;
  const auto move_of = [&](int k) { return std::min(k / params_.move_steps, M - 1); };

  // The previous plan, shifted to start now; the reference's feedforward where it has none.
  for (int j = 0; j < M; ++j) {
    const double offset = j * params_.move_steps * h;
    previous_moves_.segment<2>(2 * j) =
        has_plan_ ? planned_input(t - plan_time_ + offset)
                  : reference_feedforward(lm, reference_at(maneuver_, lm.V, t + offset));
  }

  // Linearisation trajectory y_k (the previous plan through the nonlinear
  // prediction) and the sensitivities S_k = dy_k/dU of the linearised prediction.
  // The delayed states the measurement memory gives, read once for the
  // prediction and for the immersion rows.
  for (int k = 0; k <= N; ++k) {
    if (!delayed_[static_cast<std::size_t>(k)].predicted) {
      remembered_[static_cast<std::size_t>(k)] = memory_.linear(std::min(t, t + k * h - assumed_delay_));
    }
  }
  nominal_.col(0) = y0;
  sensitivity_.topRows<6>().setZero();
  for (int k = 0; k < N; ++k) {
    const DelayedSource& d = delayed_[static_cast<std::size_t>(k)];
    const PlantState delayed =
        d.predicted ? PlantState((1.0 - d.weight) * nominal_.col(d.index).head<4>() +
                                 d.weight * nominal_.col(d.index + 1).head<4>())
                    : remembered_[static_cast<std::size_t>(k)];
    const PlaningContact contact = planing_contact(vehicle_.params, PlantState(nominal_.col(k).head<4>()), delayed, gap);
    const PlaningForceGradient force = planing_force_gradient(vehicle_.params, gap, contact.immersion, contact.angle);
    const int move = move_of(k);
    nominal_.col(k + 1) = model_.Ad * nominal_.col(k) + model_.Bd * previous_moves_.segment<2>(2 * move) +
                          model_.pd * contact.force + model_.gd;
    const auto S_k = sensitivity_.middleRows<6>(6 * k);
    auto S_next = sensitivity_.middleRows<6>(6 * (k + 1));
    Eigen::RowVectorXd& dF = row_workspace_;
    dF.noalias() = force.d_state.transpose() * S_k.topRows<4>();
    if (d.predicted) {
      dF.noalias() += ((1.0 - d.weight) * force.d_delayed).transpose() * sensitivity_.middleRows<4>(6 * d.index);
      if (d.weight > 0.0) {
        dF.noalias() += (d.weight * force.d_delayed).transpose() * sensitivity_.middleRows<4>(6 * (d.index + 1));
      }
    }
    S_next.noalias() = model_.Ad * S_k;
    S_next.noalias() += model_.pd * dF;
    S_next.middleCols<2>(2 * move) += model_.Bd;
  }
  // y_k = c_k + S_k U with c_k = nominal_k - S_k Ubar.
  for (int k = 0; k <= N; ++k) {
    offsets_.col(k) = nominal_.col(k);
    offsets_.col(k).noalias() -= sensitivity_.middleRows<6>(6 * k) * previous_moves_;
  }
  const auto offset_of = [&](int k) { return offsets_.col(k); };

  // Cost: |residual_ U + residual_offset_|^2, six rows per step and six terminal rows.
  const double sz = std::sqrt(h * params_.depth_weight), st = std::sqrt(h * params_.pitch_weight);
  const double su = std::sqrt(h * params_.input_weight);
  residual_.setZero();
  for (int k = 0; k < N; ++k) {
    const ReferencePoint ref = reference_at(maneuver_, lm.V, t + k * h);
    const Deflection u_ref = reference_feedforward(lm, ref);
    const auto S_k = sensitivity_.middleRows<6>(6 * k);
    const Vector6 c = offset_of(k);
    const int row = 6 * k, move = move_of(k);
    if (k > 0) {
      residual_.row(row) = sz * S_k.row(0);
      residual_offset_[row] = sz * (c[0] - ref.z);
      residual_.row(row + 1) = st * S_k.row(1);
      residual_offset_[row + 1] = st * (c[1] - ref.theta);
    } else {
      residual_offset_.segment<2>(row).setZero();
    }
    for (int i = 0; i < 2; ++i) {
      const double sr = std::sqrt(h * params_.rate_weight) * bandwidth_[i];
      residual_.row(row + 2 + i) = -sr * S_k.row(4 + i);
      residual_(row + 2 + i, 2 * move + i) += sr;
      residual_offset_[row + 2 + i] = -sr * c[4 + i];
      residual_(row + 4 + i, 2 * move + i) = su;
      residual_offset_[row + 4 + i] = -su * u_ref[i];
    }
  }
  {
    const ReferencePoint ref = reference_at(maneuver_, lm.V, t + N * h);
    Vector6 y_ref;
    y_ref << ref.z, ref.theta, ref.z_dot + lm.V * ref.theta, ref.q, reference_feedforward(lm, ref);
    residual_.bottomRows<6>().noalias() = terminal_factor_ * sensitivity_.middleRows<6>(6 * N);
    const Vector6 terminal_offset = offset_of(N) - y_ref;  // fixed-size, so the product needs no heap temporary
    residual_offset_.tail<6>().noalias() = terminal_factor_ * terminal_offset;
  }

  QpProblem& p = problem_;
  p.H.setZero();
  p.H.topLeftCorner(nu, nu).selfadjointView<Eigen::Lower>().rankUpdate(residual_.transpose(), 2.0);
  p.H.topLeftCorner(nu, nu).triangularView<Eigen::StrictlyUpper>() =
      p.H.topLeftCorner(nu, nu).transpose().triangularView<Eigen::StrictlyUpper>();
  p.H(nu, nu) = 2.0 * params_.immersion_weight;
  p.f.head(nu).noalias() = 2.0 * residual_.transpose() * residual_offset_;
  p.f[nu] = 0.0;

  // Hard limits: deflection bounds on every move, the rate bound of the first
  // move against the measured positions as bounds, later moves' as rows.
  for (int j = 0; j < M; ++j) {
    p.lower.segment<2>(2 * j) = -max_deflection_;
    p.upper.segment<2>(2 * j) = max_deflection_;
  }
  p.lower.head<2>() = p.lower.head<2>().cwiseMax(y0.tail<2>() - max_step_);
  p.upper.head<2>() = p.upper.head<2>().cwiseMin(y0.tail<2>() + max_step_);
  p.lower[nu] = 0.0;
  p.upper[nu] = infinity;
  p.G.setZero();
  int row = 0;
  for (int j = 1; j < M; ++j) {
    const int k = j * params_.move_steps;
    const Vector6 c = offset_of(k);
    for (int i = 0; i < 2; ++i, ++row) {
      p.G.row(row).head(nu) = -sensitivity_.row(6 * k + 4 + i);
      p.G(row, 2 * j + i) += 1.0;
      p.row_lower[row] = c[4 + i] - max_step_[i];
      p.row_upper[row] = c[4 + i] + max_step_[i];
    }
  }
  // Soft immersion limit: -(gap + h_max + s) <= e_k <= gap + h_max + s.
  const double reach = gap + params_.immersion_limit;
  for (int k = 1; k <= N; ++k) {
    const DelayedSource& d = delayed_[static_cast<std::size_t>(k)];
    const Vector6 c = offset_of(k);
    Eigen::RowVectorXd& e_row = row_workspace_;
    e_row = sensitivity_.row(6 * k) + vehicle_.params.L * sensitivity_.row(6 * k + 1);
    double e_offset = c[0] + vehicle_.params.L * c[1];
    if (d.predicted) {
      const int a = d.index, b = std::min(d.index + 1, N);
      e_row -= (1.0 - d.weight) * sensitivity_.row(6 * a) + d.weight * sensitivity_.row(6 * b);
      e_offset -= (1.0 - d.weight) * offset_of(a)[0] + d.weight * offset_of(b)[0];
    } else {
      e_offset -= remembered_[static_cast<std::size_t>(k)][0];
    }
    p.G.row(row).head(nu) = e_row;
    p.G(row, nu) = -1.0;
    p.row_upper[row] = reach - e_offset;
    p.row_lower[row] = -infinity;
    ++row;
    p.G.row(row).head(nu) = -e_row;
    p.G(row, nu) = -1.0;
    p.row_upper[row] = reach + e_offset;
    p.row_lower[row] = -infinity;
    ++row;
  }

  // Solve in the variables x = D xs, D = diag(H)^-1/2, which puts ones on the
  // diagonal of H: the slack's heavy weight and the weak influence of the last
  // moves otherwise spread the eigenvalues over ten decades.
  variable_scale_ = p.H.diagonal().cwiseSqrt().cwiseInverse();
  p.H = variable_scale_.asDiagonal() * p.H * variable_scale_.asDiagonal();
  p.f = variable_scale_.cwiseProduct(p.f);
  p.lower = p.lower.cwiseQuotient(variable_scale_);
  p.upper = p.upper.cwiseQuotient(variable_scale_);
  p.G = p.G * variable_scale_.asDiagonal();
  const QpSolution& solution = solver_.solve(p);
  if (solution.status != QpStatus::optimal) {
    // The prediction's sensitivities grow with the vehicle's unstable pitch mode, and H holds their squares.
    const std::string why = solution.status == QpStatus::not_convex
                                ? fmt::format(": its Hessian is numerically indefinite, as a long horizon ({} s) "
                                              "makes it for this open-loop unstable vehicle; shorten "
                                              "controller.receding_horizon.horizon",
                                              params_.horizon)
                                : std::string();
    // The run's stop time is the sample's, so the reason does not repeat it.
    throw ControllerFailure(fmt::format("receding horizon: the QP ended {}{}", to_string(solution.status), why));
  }
  plan_ = variable_scale_.head(nu).cwiseProduct(solution.x.head(nu));
  plan_time_ = t;
  has_plan_ = true;
}

}  // namespace supercav

#include "supercav/simulator.hpp"

#include "supercav/dynamics.hpp"
#include "supercav/planing.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace supercav {

namespace {

constexpr double divergence_depth_error = 5.0;  // m
constexpr double divergence_pitch = 1.0;        // rad

std::size_t whole_steps(double span, double dt) {
  return static_cast<std::size_t>(std::llround(span / dt));
}

// A duration that is not a multiple of dt runs to the next whole step.
std::size_t steps_covering(double span, double dt) {
  return static_cast<std::size_t>(std::ceil(span / dt - 1e-9));
}

}  // namespace

Simulator::Simulator(const Vehicle& vehicle, const ActuatorParams& actuator, const NoiseParams& noise,
                     const ManeuverParams& maneuver, const SimulationOptions& options,
                     double sample_time, Controller& controller)
    : vehicle_(vehicle),
      actuator_(actuator),
      noise_params_(noise),
      maneuver_(maneuver),
      options_(options),
      steps_per_sample_(std::max<std::size_t>(1, whole_steps(sample_time, options.dt))),
      total_steps_(steps_covering(options.duration, options.dt)),
      controller_(controller),
      noise_(noise, options.dt),
      memory_(options.dt, vehicle.delay, PlantState::Zero()) {
  reset();
}

void Simulator::reset() {
  noise_ = WallNoise(noise_params_, options_.dt);
  memory_.clear();
  controller_.reset();
  y_.setZero();
  y_.tail<2>() = limit_deflection(actuator_.max_deflection, trim_deflection(vehicle_.linear));
  command_ = y_.tail<2>();
  reference_ = reference_at(maneuver_, vehicle_.linear.V, 0.0);
  step_index_ = 0;
  done_ = false;
  was_planing_ = false;
  sum_sq_z_error_ = 0.0;
  samples_ = planing_samples_ = top_samples_ = 0;
  metrics_ = Metrics{};
  const std::size_t rows = total_steps_ / static_cast<std::size_t>(options_.decimate) + 2;
  for (auto& column : trajectory_.columns) {
    column.clear();
    column.reserve(rows);
  }
}

Simulator::State Simulator::rates(const State& y, double planing_force) const {
  const Deflection delta = y.tail<2>();
  State dy;
  dy.head<4>() = plant_derivative(vehicle_.linear, y.head<4>(), delta, planing_force);
  dy.tail<2>() = actuator_rate(actuator_.bandwidth, actuator_.max_deflection, delta, command_);
  return dy;
}

Simulator::State Simulator::derivative(const State& y, const PlantState& x_delayed, double gap) const {
  return rates(y, planing_contact(vehicle_.params, y.head<4>(), x_delayed, gap).force);
}

bool Simulator::step() {
  if (done_) return false;
  const double dt = options_.dt;
  const double t = time();
  const double gap = vehicle_.cavity.nominal_gap * (1.0 + noise_.advance());
  const PlantState x = y_.head<4>();
  if (step_index_ % steps_per_sample_ == 0) command_ = controller_.compute(t, x);

  // The first stage doubles as the stored derivative of the cavity memory.
  const PlaningContact contact = planing_contact(vehicle_.params, x, memory_.hermite(t - vehicle_.delay), gap);
  const State k1 = rates(y_, contact.force);
  memory_.push(x, k1.head<4>());
  record(y_, contact, gap);

  if (step_index_ == total_steps_) {
    done_ = true;
    finish_metrics();
    return false;
  }
  // Stages 2 and 3 share their time, so they share the delayed state.
  const PlantState delayed_mid = memory_.hermite(t + 0.5 * dt - vehicle_.delay);
  const PlantState delayed_end = memory_.hermite(t + dt - vehicle_.delay);
  const State k2 = derivative(y_ + 0.5 * dt * k1, delayed_mid, gap);
  const State k3 = derivative(y_ + 0.5 * dt * k2, delayed_mid, gap);
  const State k4 = derivative(y_ + dt * k3, delayed_end, gap);
  y_ += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  ++step_index_;

  reference_ = reference_at(maneuver_, vehicle_.linear.V, time());
  const bool finite = y_.allFinite();
  if (!finite || std::abs(y_[0] - reference_.z) > divergence_depth_error || std::abs(y_[1]) > divergence_pitch) {
    done_ = true;
    metrics_.diverged = true;
    metrics_.diverged_at = time();
    finish_metrics();
    return false;
  }
  return true;
}

void Simulator::record(const State& y, const PlaningContact& contact, double gap) {
  const double t = time();
  const ReferencePoint& ref = reference_;
  const double force_newtons = contact.force * force_scale(vehicle_.params);
  const double z_error = y[0] - ref.z;
  const bool planing = contact.mode != PlaningMode::free_flight;

  Metrics& m = metrics_;
  ++samples_;
  sum_sq_z_error_ += z_error * z_error;
  m.max_abs_z_error = std::max(m.max_abs_z_error, std::abs(z_error));
  m.max_abs_theta_error = std::max(m.max_abs_theta_error, std::abs(y[1] - ref.theta));
  m.max_immersion = std::max(m.max_immersion, contact.immersion);
  m.max_abs_planing_force = std::max(m.max_abs_planing_force, std::abs(force_newtons));
  m.max_abs_delta_f = std::max(m.max_abs_delta_f, std::abs(y[4]));
  m.max_abs_delta_c = std::max(m.max_abs_delta_c, std::abs(y[5]));
  m.max_abs_q = std::max(m.max_abs_q, std::abs(y[3]));
  planing_samples_ += planing ? 1 : 0;
  top_samples_ += contact.mode == PlaningMode::top_planing ? 1 : 0;
  m.planing_episodes += planing && !was_planing_ ? 1 : 0;
  was_planing_ = planing;

  const auto decimate = static_cast<std::size_t>(options_.decimate);
  if (step_index_ % decimate != 0 && step_index_ != total_steps_) return;
  const std::array<double, trajectory_columns.size()> row = {
      t, y[0], y[1], y[2], y[3], y[4], y[5], command_[0], command_[1], ref.z, ref.theta,
      static_cast<double>(contact.mode), contact.immersion, contact.offset, gap, force_newtons};
  for (std::size_t i = 0; i < row.size(); ++i) trajectory_.columns[i].push_back(row[i]);
}

void Simulator::finish_metrics() {
  const double n = static_cast<double>(std::max<std::size_t>(samples_, 1));
  metrics_.simulated_time = time();
  metrics_.rms_z_error = std::sqrt(sum_sq_z_error_ / n);
  metrics_.planing_fraction = static_cast<double>(planing_samples_) / n;
  metrics_.top_planing_fraction = static_cast<double>(top_samples_) / n;
}

SimulationResult Simulator::run() {
  reset();
  while (step()) {
  }
  return {metrics_, std::move(trajectory_)};
}

}  // namespace supercav

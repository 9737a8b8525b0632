#include "supercav/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace supercav {

Recorder::Recorder(const VehicleParams& vehicle, const ValidityEnvelope& envelope, int decimate,
                   std::size_t total_steps)
    : vehicle_(vehicle),
      envelope_(envelope),
      newtons_per_unit_force_(force_scale(vehicle)),
      decimate_(static_cast<std::size_t>(decimate)),
      total_steps_(total_steps) {
  reset();
}

void Recorder::reset() {
  metrics_ = Metrics{};
  violation_.reset();
  was_planing_ = false;
  sum_sq_z_error_ = 0.0;
  steps_ = planing_steps_ = top_steps_ = 0;
  controller_samples_ = clamped_samples_ = 0;
  next_row_step_ = 0;
  episodes_.clear();
  episodes_.reserve(reserved_episodes);
  const std::size_t rows = reserved_rows(decimate_, total_steps_);
  for (auto& column : trajectory_.columns) {
    column.clear();
    column.reserve(rows);
  }
}

void Recorder::record_step(std::size_t step, double t, const Plant::State& y, const Plant::State& rates,
                           const Deflection& command, const ReferencePoint& ref, const PlaningContact& contact,
                           double gap) {
  const double force_newtons = contact.force * newtons_per_unit_force_;
  const double z_error = y[0] - ref.z;
  const bool planing = contact.mode != PlaningMode::free_flight;

  Metrics& m = metrics_;
  ++steps_;
  sum_sq_z_error_ += z_error * z_error;
  m.max_abs_z_error = std::max(m.max_abs_z_error, std::abs(z_error));
  m.max_abs_theta_error = std::max(m.max_abs_theta_error, std::abs(y[1] - ref.theta));
  m.max_immersion = std::max(m.max_immersion, contact.immersion);
  m.max_abs_planing_force = std::max(m.max_abs_planing_force, std::abs(force_newtons));
  m.max_abs_delta_f = std::max(m.max_abs_delta_f, std::abs(y[4]));
  m.max_abs_delta_c = std::max(m.max_abs_delta_c, std::abs(y[5]));
  m.max_abs_delta_f_rate = std::max(m.max_abs_delta_f_rate, std::abs(rates[4]));
  m.max_abs_delta_c_rate = std::max(m.max_abs_delta_c_rate, std::abs(rates[5]));
  m.max_abs_q = std::max(m.max_abs_q, std::abs(y[3]));
  planing_steps_ += planing ? 1 : 0;
  top_steps_ += contact.mode == PlaningMode::top_planing ? 1 : 0;
  if (planing && !was_planing_) {
    ++m.planing_episodes;
    episodes_.push_back({t, t, contact.mode});
  } else if (!planing && was_planing_) {
    episodes_.back().end = t;
  }
  was_planing_ = planing;
  if (!violation_) {
    violation_ = validity_violation(envelope_, vehicle_, y.head<4>(), y.tail<2>(), contact);
    if (violation_) m.invalid_at = t;
  }

  if (step != next_row_step_ && step != total_steps_) return;
  if (step == next_row_step_) next_row_step_ += decimate_;
  const std::array<double, trajectory_columns.size()> row = {
      t, y[0], y[1], y[2], y[3], y[4], y[5], command[0], command[1], ref.z, ref.theta,
      static_cast<double>(contact.mode), contact.immersion, contact.offset, gap, force_newtons};
  for (std::size_t i = 0; i < row.size(); ++i) trajectory_.columns[i].push_back(row[i]);
}

void Recorder::finish(double t, std::string stop_reason) {
  if (was_planing_) episodes_.back().end = t;  // the run ends in contact
  const double n = static_cast<double>(std::max<std::size_t>(steps_, 1));
  metrics_.diverged = !stop_reason.empty();
  metrics_.diverged_at = metrics_.diverged ? t : 0.0;
  metrics_.stop_reason = std::move(stop_reason);
  metrics_.simulated_time = t;
  metrics_.valid = !violation_;
  metrics_.invalid_reason = violation_ ? describe(*violation_, envelope_) : std::string();
  metrics_.rms_z_error = std::sqrt(sum_sq_z_error_ / n);
  metrics_.planing_fraction = static_cast<double>(planing_steps_) / n;
  metrics_.top_planing_fraction = static_cast<double>(top_steps_) / n;
  metrics_.clamped_fraction =
      static_cast<double>(clamped_samples_) / static_cast<double>(std::max<std::size_t>(controller_samples_, 1));
}

}  // namespace supercav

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
  totals_ = RunningTotals<double>{};
  next_row_step_ = 0;
  episodes_.clear();
  episodes_.reserve(reserved_episodes);
  const std::size_t rows = reserved_rows(decimate_, total_steps_);
  for (auto& column : trajectory_.columns) {
    column.clear();
    column.reserve(rows);
  }
}

void Recorder::note_planing_change(double t, PlaningMode mode) {
  if (was_planing_) {
    episodes_.back().end = t;
  } else {
    ++metrics_.planing_episodes;
    episodes_.push_back({t, t, mode});
  }
  was_planing_ = !was_planing_;
}

void Recorder::note_violation(double t, const Plant::State& y, const PlaningContact& contact) {
  violation_ = validity_violation(envelope_, vehicle_, y.head<4>(), y.tail<2>(), contact);
  metrics_.invalid_at = t;
}

void Recorder::record_row(std::size_t step, double t, const Plant::State& y, const Deflection& command,
                          const ReferencePose& ref, const PlaningContact& contact, double gap) {
  if (step == next_row_step_) next_row_step_ += decimate_;
  const std::array<double, trajectory_columns.size()> row = {
      t, y[0], y[1], y[2], y[3], y[4], y[5], command[0], command[1], ref.z, ref.theta,
      static_cast<double>(contact.mode), contact.immersion, contact.offset, gap, contact.force * newtons_per_unit_force_};
  for (std::size_t i = 0; i < row.size(); ++i) trajectory_.columns[i].push_back(row[i]);
}

void Recorder::finish(double t, std::string stop_reason) {
  if (was_planing_) episodes_.back().end = t;  // the run ends in contact
  const RunningTotals<double>& s = totals_;
  const double n = std::max(s.steps, 1.0);
  metrics_.diverged = !stop_reason.empty();
  metrics_.diverged_at = metrics_.diverged ? t : 0.0;
  metrics_.stop_reason = std::move(stop_reason);
  metrics_.simulated_time = t;
  metrics_.valid = !violation_;
  metrics_.invalid_reason = violation_ ? describe(*violation_, envelope_) : std::string();
  metrics_.rms_z_error = std::sqrt(s.sum_sq_z_error / n);
  metrics_.planing_fraction = s.planing_steps / n;
  metrics_.top_planing_fraction = s.top_steps / n;
  metrics_.max_abs_z_error = s.max_abs_z_error;
  metrics_.max_abs_theta_error = s.max_abs_theta_error;
  metrics_.max_immersion = s.max_immersion;
  metrics_.max_abs_planing_force = s.max_abs_planing_force;
  metrics_.max_abs_delta_f = s.max_abs_delta_f;
  metrics_.max_abs_delta_c = s.max_abs_delta_c;
  metrics_.max_abs_delta_f_rate = s.max_abs_delta_f_rate;
  metrics_.max_abs_delta_c_rate = s.max_abs_delta_c_rate;
  metrics_.max_abs_q = s.max_abs_q;
  metrics_.clamped_fraction = s.clamped_samples / std::max(s.samples, 1.0);
}

}  // namespace supercav

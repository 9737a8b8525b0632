#pragma once
/// The closed-loop simulator: owns time, the integrator, the plant's cavity
/// memory, the wall noise, the metrics and the record (docs/model.md section 8).

#include "supercav/controller.hpp"
#include "supercav/history.hpp"
#include "supercav/noise.hpp"
#include "supercav/reference.hpp"
#include "supercav/vehicle.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

namespace supercav {

/// First-order actuators shared by fin and cavitator.
struct ActuatorParams {
  double bandwidth = 200.0;               ///< omega_a, rad/s
  std::optional<double> max_deflection;   ///< rad; commands are clamped to +-limit
};

/// Time grid and record of a run (scenario sections [simulation] and [output]).
struct SimulationOptions {
  double duration = 4.0;  ///< s
  double dt = 1e-4;       ///< RK4 step, s (<= tau)
  int decimate = 10;      ///< every decimate-th step goes to the trajectory record
};

/// Trajectory columns, in file order. Units: SI, radians; mode as PlaningMode;
/// planing force in newtons.
inline constexpr std::array<std::string_view, 16> trajectory_columns = {
    "t", "z", "theta", "w", "q", "delta_f", "delta_c", "delta_f_cmd", "delta_c_cmd",
    "z_ref", "theta_ref", "mode", "immersion", "offset", "gap", "planing_force"};

/// Decimated record, one vector per column of `trajectory_columns`.
struct Trajectory {
  std::array<std::vector<double>, trajectory_columns.size()> columns;
  std::size_t rows() const { return columns[0].size(); }
};

/// Scalar results of a run, accumulated over every step (not the decimated record).
struct Metrics {
  bool diverged = false;
  double diverged_at = 0.0;         ///< s; meaningful only when diverged
  double simulated_time = 0.0;      ///< s reached
  double rms_z_error = 0.0;         ///< m
  double max_abs_z_error = 0.0;     ///< m
  double max_abs_theta_error = 0.0; ///< rad
  double max_immersion = 0.0;       ///< m
  double planing_fraction = 0.0;    ///< share of steps in mode 1 or 2
  double top_planing_fraction = 0.0;///< share of steps in mode 2
  int planing_episodes = 0;         ///< entries from free flight into planing
  double max_abs_planing_force = 0.0; ///< N
  double max_abs_delta_f = 0.0;     ///< rad
  double max_abs_delta_c = 0.0;     ///< rad
  double max_abs_q = 0.0;           ///< rad/s
};

/// Calls f(name, value) for every metric in report order; `value` is a bool, an
/// int or a double. The one list serves metrics.json, sweep rows and Python.
template <class F>
void for_each_metric(const Metrics& m, F&& f) {
  f("diverged", m.diverged);
  f("diverged_at", m.diverged_at);
  f("simulated_time", m.simulated_time);
  f("rms_z_error", m.rms_z_error);
  f("max_abs_z_error", m.max_abs_z_error);
  f("max_abs_theta_error", m.max_abs_theta_error);
  f("max_immersion", m.max_immersion);
  f("planing_fraction", m.planing_fraction);
  f("top_planing_fraction", m.top_planing_fraction);
  f("planing_episodes", m.planing_episodes);
  f("max_abs_planing_force", m.max_abs_planing_force);
  f("max_abs_delta_f", m.max_abs_delta_f);
  f("max_abs_delta_c", m.max_abs_delta_c);
  f("max_abs_q", m.max_abs_q);
}

/// What a run returns: its metrics and its decimated trajectory.
struct SimulationResult {
  Metrics metrics;
  Trajectory trajectory;
};

/// Fixed-step RK4 of plant and actuators together. Delayed plant states at stage
/// times come from cubic Hermite interpolation of stored step-start states and
/// derivatives. The wall gap is drawn at the start of each step and held over it;
/// the controller is called every `sample_time` and its command held.
///
/// Divergence (a non-finite state, |z - z_ref| > 5 m or |theta| > 1 rad) ends the
/// run early with `Metrics::diverged` set: a result, not an error.
class Simulator {
 public:
  /// Preconditions (checked by scenario validation): dt in (0, tau], sample_time
  /// a positive multiple of dt. Keeps a reference to `controller`.
  Simulator(const Vehicle& vehicle, const ActuatorParams& actuator, const NoiseParams& noise,
            const ManeuverParams& maneuver, const SimulationOptions& options,
            double sample_time, Controller& controller);

  /// Back to t = 0: zero state, deflections at trim, empty memories and record.
  void reset();
  /// Advances one step; false once the run has finished or diverged.
  bool step();
  /// reset(), then step() until done.
  SimulationResult run();

  /// Time of the current step start, s.
  double time() const { return static_cast<double>(step_index_) * options_.dt; }
  /// Metrics so far; complete once step() has returned false.
  const Metrics& metrics() const { return metrics_; }

 private:
  using State = Eigen::Matrix<double, 6, 1>;  // [z, theta, w, q, delta_f, delta_c]
  // Plant and actuator rates for a planing force already evaluated.
  State rates(const State& y, double planing_force) const;
  // The same with the planing force evaluated from y, the delayed state and the gap.
  State derivative(const State& y, const PlantState& x_delayed, double gap) const;
  void record(const State& y, const PlaningContact& contact, double gap);
  void finish_metrics();

  Vehicle vehicle_;
  ActuatorParams actuator_;
  NoiseParams noise_params_;
  ManeuverParams maneuver_;
  SimulationOptions options_;
  std::size_t steps_per_sample_;
  std::size_t total_steps_;
  Controller& controller_;

  // Per-run state.
  WallNoise noise_;
  StateHistory memory_;
  State y_;
  Deflection command_;
  ReferencePoint reference_;  // at the current step start
  std::size_t step_index_ = 0;
  bool done_ = false;
  bool was_planing_ = false;
  double sum_sq_z_error_ = 0.0;
  std::size_t samples_ = 0, planing_samples_ = 0, top_samples_ = 0;
  Metrics metrics_;
  Trajectory trajectory_;
};

}  // namespace supercav

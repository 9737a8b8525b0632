#pragma once
/// Right-hand sides of the vehicle and actuator equations (docs/model.md 3, 4, 6).

#include "supercav/planing.hpp"
#include "supercav/vehicle.hpp"

#include <optional>

namespace supercav {

/// Plant derivative x' for state `x`, delayed state `x_delayed` = x(t - tau),
/// actual deflections `delta` and cavity gap `gap` (m):
///
///   z' = w - V theta,  theta' = q,
///   [w', q']^T = a [w, q]^T + b delta + gv + pv F_p(x, x_delayed, gap).
PlantState plant_derivative(const Vehicle& vehicle, const PlantState& x,
                            const PlantState& x_delayed, const Deflection& delta, double gap);

/// Same, for a planing force already evaluated (per unit rho pi R^2 L).
PlantState plant_derivative(const LinearModel& linear, const PlantState& x,
                            const Deflection& delta, double planing_force);

/// One first-order actuator (fin or cavitator) and its limits.
struct ActuatorChannel {
  double bandwidth = 200.0;              ///< omega_a, rad/s
  std::optional<double> max_deflection;  ///< rad; commands are clipped to +-limit
  std::optional<double> max_rate;        ///< rad/s; the lag's rate is clipped to +-limit
};

/// The two actuators, each with its own lag and limits.
struct ActuatorParams {
  ActuatorChannel fin;
  ActuatorChannel cavitator;
};

/// `value` clipped to +-limit (unchanged without a limit).
double clip(double value, std::optional<double> limit);

/// Rate of one actuator, rad/s:
///   delta' = clip(bandwidth (clip(command, +-max_deflection) - delta), +-max_rate).
double actuator_rate(const ActuatorChannel& channel, double delta, double command);

/// Rates of both actuators, [delta_f', delta_c'].
Deflection actuator_rates(const ActuatorParams& actuator, const Deflection& delta, const Deflection& command);

/// Whether either clip of `actuator_rate` changes the command at this instant.
bool actuator_clips(const ActuatorChannel& channel, double delta, double command);

/// Each deflection clipped to its channel's +-max_deflection.
Deflection limit_deflection(const ActuatorParams& actuator, const Deflection& delta);

}  // namespace supercav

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

/// First-order actuator lag, rad/s: delta' = bandwidth (clamp(command) - delta),
/// where the command is clamped to +-max_deflection when a limit is set.
Deflection actuator_rate(double bandwidth, std::optional<double> max_deflection,
                         const Deflection& delta, const Deflection& command);

/// Clamps each deflection to +-max_deflection (no-op without a limit).
Deflection limit_deflection(std::optional<double> max_deflection, const Deflection& delta);

}  // namespace supercav

#pragma once
/// Right-hand sides of the vehicle and actuator equations (docs/model.md 3, 4, 6).

#include "supercav/lanes.hpp"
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

/// Same, for a planing force already evaluated (per unit rho pi R^2 L); per lane
/// for a Batch. Both rows of [w', q'] at once, by columns (one SSE2 register for
/// double), each row in the order Eigen evaluates a * wq + b * delta + gv + pv F_p.
/// Inline: each RK4 stage of the step calls it.
template <class T>
[[gnu::always_inline]] inline Vec4<T> plant_derivative(const LinearModel& linear, const Vec4<T>& x,
                                                       const Vec2<T>& delta, const T& planing_force) {
  const T &w = x[2], &q = x[3];
  const Vec2<T> wq_rate = linear.a.col(0).template cast<T>() * w + linear.a.col(1).template cast<T>() * q +
                          (linear.b.col(0).template cast<T>() * delta[0] + linear.b.col(1).template cast<T>() * delta[1]) +
                          linear.gv.template cast<T>() + linear.pv.template cast<T>() * planing_force;
  return Vec4<T>(w - linear.V * x[1], q, wq_rate[0], wq_rate[1]);
}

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

/// `value` clipped to +-limit (unchanged without a limit), as std::min(std::max(value, -limit), limit).
template <class T>
T clip(const T& value, std::optional<double> limit) {
  if (!limit) return value;
  return min_of(max_of(value, T(-*limit)), T(*limit));
}

/// Rate of one actuator, rad/s:
///   delta' = clip(bandwidth (clip(command, +-max_deflection) - delta), +-max_rate).
template <class T>
T actuator_rate(const ActuatorChannel& channel, const T& delta, const T& command) {
  return clip(T(channel.bandwidth * (clip(command, channel.max_deflection) - delta)), channel.max_rate);
}

/// Rates of both actuators, [delta_f', delta_c'].
template <class T>
Vec2<T> actuator_rates(const ActuatorParams& actuator, const Vec2<T>& delta, const Vec2<T>& command) {
  return Vec2<T>(actuator_rate(actuator.fin, delta[0], command[0]),
                 actuator_rate(actuator.cavitator, delta[1], command[1]));
}

/// Whether either clip of `actuator_rate` changes the command at this instant
/// (per lane for a Batch; inline: the simulator asks at every controller sample).
template <class T>
auto actuator_clips(const ActuatorChannel& channel, const T& delta, const T& command) {
  const T limited = clip(command, channel.max_deflection);
  const T rate = T(channel.bandwidth * (limited - delta));
  return limited != command || clip(rate, channel.max_rate) != rate;
}

/// Each deflection clipped to its channel's +-max_deflection.
Deflection limit_deflection(const ActuatorParams& actuator, const Deflection& delta);

}  // namespace supercav

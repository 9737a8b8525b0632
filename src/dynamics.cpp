#include "supercav/dynamics.hpp"

#include <cmath>

namespace supercav {

PlantState plant_derivative(const LinearModel& linear, const PlantState& x,
                            const Deflection& delta, double planing_force) {
  const Vector2 wq = x.tail<2>();
  const Vector2 accel = linear.a * wq + linear.b * delta + linear.gv + linear.pv * planing_force;
  return PlantState(x[2] - linear.V * x[1], x[3], accel[0], accel[1]);
}

PlantState plant_derivative(const Vehicle& vehicle, const PlantState& x,
                            const PlantState& x_delayed, const Deflection& delta, double gap) {
  const double force = planing_contact(vehicle.params, x, x_delayed, gap).force;
  return plant_derivative(vehicle.linear, x, delta, force);
}

double clip(double value, std::optional<double> limit) {
  if (!limit) return value;
  return std::min(std::max(value, -*limit), *limit);
}

double actuator_rate(const ActuatorChannel& channel, double delta, double command) {
  return clip(channel.bandwidth * (clip(command, channel.max_deflection) - delta), channel.max_rate);
}

Deflection actuator_rates(const ActuatorParams& actuator, const Deflection& delta, const Deflection& command) {
  return Deflection(actuator_rate(actuator.fin, delta[0], command[0]),
                    actuator_rate(actuator.cavitator, delta[1], command[1]));
}

bool actuator_clips(const ActuatorChannel& channel, double delta, double command) {
  const double limited = clip(command, channel.max_deflection);
  const double rate = channel.bandwidth * (limited - delta);
  return limited != command || clip(rate, channel.max_rate) != rate;
}

Deflection limit_deflection(const ActuatorParams& actuator, const Deflection& delta) {
  return Deflection(clip(delta[0], actuator.fin.max_deflection), clip(delta[1], actuator.cavitator.max_deflection));
}

}  // namespace supercav

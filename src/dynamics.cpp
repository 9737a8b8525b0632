#include "supercav/dynamics.hpp"

#include <cmath>

namespace supercav {

PlantState plant_derivative(const Vehicle& vehicle, const PlantState& x,
                            const PlantState& x_delayed, const Deflection& delta, double gap) {
  const double force = planing_contact(vehicle.params, x, x_delayed, gap).force;
  return plant_derivative<double>(vehicle.linear, x, delta, force);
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

#include "supercav/dynamics.hpp"

#include <cmath>

namespace supercav {

PlantState plant_derivative(const Vehicle& vehicle, const PlantState& x,
                            const PlantState& x_delayed, const Deflection& delta, double gap) {
  const double force = planing_contact(vehicle.params, x, x_delayed, gap).force;
  return plant_derivative<double>(vehicle.linear, x, delta, force);
}

Deflection limit_deflection(const ActuatorParams& actuator, const Deflection& delta) {
  return Deflection(clip(delta[0], actuator.fin.max_deflection), clip(delta[1], actuator.cavitator.max_deflection));
}

}  // namespace supercav

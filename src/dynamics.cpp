#include "supercav/dynamics.hpp"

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

Deflection limit_deflection(std::optional<double> max_deflection, const Deflection& delta) {
  if (!max_deflection) return delta;
  return delta.cwiseMax(-*max_deflection).cwiseMin(*max_deflection);
}

Deflection actuator_rate(double bandwidth, std::optional<double> max_deflection,
                         const Deflection& delta, const Deflection& command) {
  return bandwidth * (limit_deflection(max_deflection, command) - delta);
}

}  // namespace supercav

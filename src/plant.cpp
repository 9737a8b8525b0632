#include "supercav/plant.hpp"

namespace supercav {

Plant::State Plant::initial_state() const {
  State y = State::Zero();
  y.tail<2>() = limit_deflection(actuator_, trim_deflection(vehicle_.linear));
  return y;
}

Plant::State Plant::rates(const State& y, double planing_force, const Deflection& command) const {
  const Deflection delta = y.tail<2>();
  State dy;
  dy.head<4>() = plant_derivative(vehicle_.linear, y.head<4>(), delta, planing_force);
  dy.tail<2>() = actuator_rates(actuator_, delta, command);
  return dy;
}

}  // namespace supercav

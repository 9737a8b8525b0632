#include "supercav/plant.hpp"

namespace supercav {

Plant::State Plant::initial_state() const {
  State y = State::Zero();
  y.tail<2>() = limit_deflection(actuator_, trim_deflection(vehicle_.linear));
  return y;
}

}  // namespace supercav

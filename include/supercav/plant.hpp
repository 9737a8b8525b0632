#pragma once
/// The plant: the vehicle with its two actuators, as one state derivative
/// (docs/model.md sections 3, 4 and 6). Const once built; the simulator owns
/// time, memory and noise.

#include "supercav/dynamics.hpp"
#include "supercav/planing.hpp"
#include "supercav/vehicle.hpp"

#include <Eigen/Core>

namespace supercav {

/// Vehicle and actuators. The state is y = [z, theta, w, q, delta_f, delta_c].
class Plant {
 public:
  using State = Eigen::Matrix<double, 6, 1>;

  Plant(const Vehicle& vehicle, const ActuatorParams& actuator) : vehicle_(vehicle), actuator_(actuator) {}

  const Vehicle& vehicle() const { return vehicle_; }
  const ActuatorParams& actuator() const { return actuator_; }

  /// y at t = 0: x = 0 and the deflections at the level-flight trim, clipped to
  /// the deflection limits.
  State initial_state() const;

  /// The transom's contact with the wall for state y, delayed plant state
  /// x(t - tau) and gap (m).
  PlaningContact contact(const State& y, const PlantState& x_delayed, double gap) const {
    return planing_contact(vehicle_.params, y.head<4>(), x_delayed, gap);
  }

  /// y' for a planing force already evaluated (per unit rho pi R^2 L) and the
  /// command held over the controller sample.
  State rates(const State& y, double planing_force, const Deflection& command) const;

  /// y'(t) for the delayed plant state x(t - tau), the gap (m) and the held command.
  /// The plant is time-invariant; t is part of the signature for plants that are not.
  State derivative(double /*t*/, const State& y, const PlantState& x_delayed, double gap,
                   const Deflection& command) const {
    return rates(y, contact(y, x_delayed, gap).force, command);
  }

 private:
  Vehicle vehicle_;
  ActuatorParams actuator_;
};

}  // namespace supercav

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
  /// x(t - tau) and gap (m); per lane for T = Batch.
  template <class T>
  BasicPlaningContact<T> contact(const Vec6<T>& y, const Vec4<T>& x_delayed, const T& gap) const {
    return planing_contact<T>(vehicle_.params, y.template head<4>(), x_delayed, gap);
  }

  /// y' for a planing force already evaluated (per unit rho pi R^2 L) and the
  /// command held over the controller sample; per lane for T = Batch.
  template <class T>
  Vec6<T> rates(const Vec6<T>& y, const T& planing_force, const Vec2<T>& command) const {
    const Vec2<T> delta = y.template tail<2>();
    Vec6<T> dy;
    dy.template head<4>() = plant_derivative<T>(vehicle_.linear, y.template head<4>(), delta, planing_force);
    dy.template tail<2>() = actuator_rates<T>(actuator_, delta, command);
    return dy;
  }

  /// y'(t) for the delayed plant state x(t - tau), the gap (m) and the held command.
  /// The plant is time-invariant; t is part of the signature for plants that are not.
  template <class T>
  Vec6<T> derivative(double /*t*/, const Vec6<T>& y, const Vec4<T>& x_delayed, const T& gap,
                     const Vec2<T>& command) const {
    return rates<T>(y, contact<T>(y, x_delayed, gap).force, command);
  }

 private:
  Vehicle vehicle_;
  ActuatorParams actuator_;
};

}  // namespace supercav

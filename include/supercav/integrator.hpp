#pragma once
/// Fixed-step integration (docs/model.md section 8).

namespace supercav {

/// One classical Runge-Kutta step of y' = f(c, y) from y over dt, where
/// f(c, y) is the derivative at the stage time t + c dt (c = 1/2 or 1) and
/// k1 = f(0, y) is given by the caller, who usually needs it anyway:
///
///   k2 = f(1/2, y + dt/2 k1),  k3 = f(1/2, y + dt/2 k2),  k4 = f(1, y + dt k3),
///   y_next = y + dt/6 (k1 + 2 k2 + 2 k3 + k4).
template <class State, class Derivative>
State rk4_step(const State& y, const State& k1, double dt, Derivative&& f) {
  const State k2 = f(0.5, State(y + 0.5 * dt * k1));
  const State k3 = f(0.5, State(y + 0.5 * dt * k2));
  const State k4 = f(1.0, State(y + dt * k3));
  return y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace supercav

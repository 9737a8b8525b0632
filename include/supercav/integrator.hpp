#pragma once
/// Fixed-step integration (docs/model.md section 8).

namespace supercav {

/// One classical Runge-Kutta step of y' = f(c, y) from y over dt, where
/// f(c, y) is the derivative at the stage time t + c dt (c = 1/2 or 1) and
/// k1 = f(0, y) is given by the caller, who usually needs it anyway:
///
///   k2 = f(1/2, y + dt/2 k1),  k3 = f(1/2, y + dt/2 k2),  k4 = f(1, y + dt k3),
///   y_next = y + dt/6 (k1 + 2 k2 + 2 k3 + k4).
/// State is an Eigen vector of double or of Batch (every lane the same operations).
template <class State, class Derivative>
State rk4_step(const State& y, const State& k1, double dt, Derivative&& f) {
  using Number = typename State::Scalar;
  const Number half_step(0.5 * dt), step(dt), two(2.0), sixth_step(dt / 6.0);
  const State k2 = f(0.5, State(y + half_step * k1));
  const State k3 = f(0.5, State(y + half_step * k2));
  const State k4 = f(1.0, State(y + step * k3));
  return y + sixth_step * (k1 + two * k2 + two * k3 + k4);
}

}  // namespace supercav

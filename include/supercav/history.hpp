#pragma once
/// Memory of past states on a uniform time grid t_k = k * spacing, k = 0, 1, ...
/// Used for the plant's cavity memory (Hermite) and the controller's sampled
/// measurements (linear). Storage is allocated once; push and reads never allocate.

#include "supercav/lanes.hpp"
#include "supercav/vehicle.hpp"

#include <cstddef>
#include <vector>

namespace supercav {

/// T = double for one run; T = Batch holds one state per lane (all lanes share
/// the time grid, so one bracket serves every lane).
template <class T>
class BasicStateHistory {
 public:
  using State = Vec4<T>;

  /// `spacing` (s, > 0) between samples; `horizon` (s) the longest look-back
  /// needed; `initial` the state for all t <= 0 (the past before the run).
  BasicStateHistory(double spacing, double horizon, const State& initial);

  /// Bytes the constructor reserves for `spacing` and `horizon`; horizon / spacing
  /// must be at most about 1e18 (scenario validation allows 1e8).
  static std::size_t reserved_bytes(double spacing, double horizon) {
    return capacity(spacing, horizon) * 2 * sizeof(State);
  }

  /// Appends the sample for the next grid time, with its time derivative
  /// (the derivative is used only by `hermite`).
  void push(const State& x, const State& x_dot = State::Constant(T(0.0)));

  /// Cubic Hermite interpolation of stored states and derivatives at time t;
  /// exact for cubic signals. Requires t <= the latest sample time.
  State hermite(double t) const;

  /// Linear interpolation of stored states at time t. Requires t <= latest.
  State linear(double t) const;

  /// Number of samples pushed so far.
  std::size_t size() const { return count_; }

  /// Forgets all samples (the capacity is kept).
  void clear() { count_ = 0; }

 private:
  struct Bracket {
    std::size_t lo, hi;
    double s;  // position in [0, 1] between lo and hi
  };
  Bracket bracket(double t) const;
  static std::size_t capacity(double spacing, double horizon);

  double spacing_;
  double inverse_spacing_;
  State initial_;
  std::size_t mask_;
  std::vector<State> states_;
  std::vector<State> rates_;
  std::size_t count_ = 0;
};

using StateHistory = BasicStateHistory<double>;
extern template class BasicStateHistory<double>;
extern template class BasicStateHistory<Batch>;

}  // namespace supercav

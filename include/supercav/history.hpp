#pragma once
/// Memory of past states on a uniform time grid t_k = k * spacing, k = 0, 1, ...
/// Used for the plant's cavity memory (Hermite) and the controller's sampled
/// measurements (linear). Storage is allocated once; push and reads never allocate.

#include "supercav/vehicle.hpp"

#include <cstddef>
#include <vector>

namespace supercav {

class StateHistory {
 public:
  /// `spacing` (s, > 0) between samples; `horizon` (s) the longest look-back
  /// needed; `initial` the state for all t <= 0 (the past before the run).
  StateHistory(double spacing, double horizon, const PlantState& initial);

  /// Appends the sample for the next grid time, with its time derivative
  /// (the derivative is used only by `hermite`).
  void push(const PlantState& x, const PlantState& x_dot = PlantState::Zero());

  /// Cubic Hermite interpolation of stored states and derivatives at time t;
  /// exact for cubic signals. Requires t <= the latest sample time.
  PlantState hermite(double t) const;

  /// Linear interpolation of stored states at time t. Requires t <= latest.
  PlantState linear(double t) const;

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

  double spacing_;
  double inverse_spacing_;
  PlantState initial_;
  std::size_t mask_;
  std::vector<PlantState> states_;
  std::vector<PlantState> rates_;
  std::size_t count_ = 0;
};

}  // namespace supercav

#pragma once
/// Memory of past states on a uniform time grid t_k = k * spacing, k = 0, 1, ...
/// Used for the plant's cavity memory (Hermite) and the controller's sampled
/// measurements (linear). Storage is allocated once; push and reads never allocate.

#include "supercav/lanes.hpp"
#include "supercav/vehicle.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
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
  [[gnu::always_inline]] inline State hermite(double t) const;

  /// Linear interpolation of stored states at time t. Requires t <= latest.
  [[gnu::always_inline]] inline State linear(double t) const;

  /// Number of samples pushed so far.
  std::size_t size() const { return count_; }

  /// Forgets all samples (the capacity is kept).
  void clear() { count_ = 0; }

 private:
  struct Bracket {
    std::size_t lo, hi;
    double s;  // position in [0, 1] between lo and hi
  };
  [[gnu::always_inline]] inline Bracket bracket(double t) const;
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
// Compiled once in history.cpp; the definitions below serve the batch
// engine's wider instruction sets (batch_simulator.hpp).
extern template class BasicStateHistory<double>;
#ifndef SUPERCAV_LANE_KERNEL_FILE
extern template class BasicStateHistory<Batch>;
#endif

template <class T>
std::size_t BasicStateHistory<T>::capacity(double spacing, double horizon) {
  // Two extra slots: the bracket's upper end and the sample being written. A
  // power of two turns the ring index into a mask.
  return std::bit_ceil(static_cast<std::size_t>(std::ceil(horizon / spacing)) + 3);
}

template <class T>
BasicStateHistory<T>::BasicStateHistory(double spacing, double horizon, const State& initial)
    : spacing_(spacing), inverse_spacing_(1.0 / spacing), initial_(initial) {
  const std::size_t slots = capacity(spacing, horizon);
  mask_ = slots - 1;
  states_.resize(slots);
  rates_.resize(slots);
}

template <class T>
void BasicStateHistory<T>::push(const State& x, const State& x_dot) {
  const std::size_t slot = count_ & mask_;
  states_[slot] = x;
  rates_[slot] = x_dot;
  ++count_;
}

template <class T>
inline typename BasicStateHistory<T>::Bracket BasicStateHistory<T>::bracket(double t) const {
  assert(count_ >= 2);
  const double position = t * inverse_spacing_;
  assert(position > 0.0 && position <= static_cast<double>(count_ - 1) + 1e-9);
  // Truncation is floor for positive positions and, unlike std::floor on
  // baseline x86-64, a single instruction. Both conversions go through a signed
  // integer: to or from an unsigned one takes a range test and a branch.
  const auto k = std::min(static_cast<std::size_t>(static_cast<std::int64_t>(position)), count_ - 2);
  assert(count_ - k <= states_.size());
  return {k & mask_, (k + 1) & mask_, std::min(position - static_cast<double>(static_cast<std::int64_t>(k)), 1.0)};
}

template <class T>
inline typename BasicStateHistory<T>::State BasicStateHistory<T>::hermite(double t) const {
  if (t <= 0.0 || count_ < 2) return t <= 0.0 ? initial_ : states_[0];
  const auto [lo, hi, s] = bracket(t);
  const double s2 = s * s, s3 = s2 * s;
  // The weights are the same for every lane, so a Batch broadcasts them.
  const T h00(2.0 * s3 - 3.0 * s2 + 1.0);
  const T h10(s3 - 2.0 * s2 + s);
  const T h01(-2.0 * s3 + 3.0 * s2);
  const T h11(s3 - s2);
  return h00 * states_[lo] + h01 * states_[hi] + T(spacing_) * (h10 * rates_[lo] + h11 * rates_[hi]);
}

template <class T>
inline typename BasicStateHistory<T>::State BasicStateHistory<T>::linear(double t) const {
  if (t <= 0.0 || count_ < 2) return t <= 0.0 ? initial_ : states_[0];
  const auto [lo, hi, s] = bracket(t);
  return T(1.0 - s) * states_[lo] + T(s) * states_[hi];
}

}  // namespace supercav

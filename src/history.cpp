#include "supercav/history.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>

namespace supercav {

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
typename BasicStateHistory<T>::Bracket BasicStateHistory<T>::bracket(double t) const {
  assert(count_ >= 2);
  const double position = t * inverse_spacing_;
  assert(position > 0.0 && position <= static_cast<double>(count_ - 1) + 1e-9);
  // Truncation is floor for positive positions and, unlike std::floor on
  // baseline x86-64, a single instruction (to a signed integer; to an unsigned
  // one it takes a range test and a branch).
  const auto k = std::min(static_cast<std::size_t>(static_cast<std::int64_t>(position)), count_ - 2);
  assert(count_ - k <= states_.size());
  return {k & mask_, (k + 1) & mask_, std::min(position - static_cast<double>(k), 1.0)};
}

template <class T>
typename BasicStateHistory<T>::State BasicStateHistory<T>::hermite(double t) const {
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
typename BasicStateHistory<T>::State BasicStateHistory<T>::linear(double t) const {
  if (t <= 0.0 || count_ < 2) return t <= 0.0 ? initial_ : states_[0];
  const auto [lo, hi, s] = bracket(t);
  return T(1.0 - s) * states_[lo] + T(s) * states_[hi];
}

template class BasicStateHistory<double>;
template class BasicStateHistory<Batch>;

}  // namespace supercav

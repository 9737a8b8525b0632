#pragma once
/// The number types the physics is written for: `double` (one run) and `Batch`
/// (several runs in the lanes of a vector register, docs/speed.md). The pure
/// model functions are templates over the number type T; branches on the state
/// are written as `select`, so one text serves both, and every lane of a Batch
/// computes exactly the operations the double version does, in the same order.

#include <xsimd/xsimd.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace supercav {

/// Doubles in the widest vector register the build targets (2 lanes on
/// baseline x86-64, which has SSE2).
using Batch = xsimd::batch<double>;
/// Per-lane truth values of a Batch comparison.
using BatchMask = xsimd::batch_bool<double>;

/// Number of runs one value of type T carries: 1 for double.
template <class T>
inline constexpr std::size_t lane_count = 1;
template <>
inline constexpr std::size_t lane_count<Batch> = Batch::size;

/// `a` where `mask` holds, else `b` (per lane).
inline double select(bool mask, double a, double b) { return mask ? a : b; }
inline Batch select(const BatchMask& mask, const Batch& a, const Batch& b) { return xsimd::select(mask, a, b); }

/// Whether the mask holds in any lane.
inline bool any(bool mask) { return mask; }
inline bool any(const BatchMask& mask) { return xsimd::any(mask); }

/// std::max and std::min, lane by lane, with their exact semantics
/// ((a < b) ? b : a and (b < a) ? b : a, NaN included).
template <class T>
T max_of(const T& a, const T& b) {
  return select(a < b, b, a);
}
template <class T>
T min_of(const T& a, const T& b) {
  return select(b < a, b, a);
}

/// |x| (clears the sign bit in both versions).
inline double abs_of(double x) { return std::abs(x); }
inline Batch abs_of(const Batch& x) { return xsimd::abs(x); }

/// Lane `i` of x.
inline double lane(double x, std::size_t /*i*/) { return x; }
inline double lane(const Batch& x, std::size_t i) { return x.get(i); }

/// Fixed-size vectors of T: Eigen's for double, the same template for Batch.
template <class T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <class T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <class T>
using Vec6 = Eigen::Matrix<T, 6, 1>;

}  // namespace supercav

namespace Eigen {
/// Lets Eigen's fixed-size vectors hold Batch elements (element-wise arithmetic only).
template <>
struct NumTraits<supercav::Batch> : GenericNumTraits<double> {
  using Real = supercav::Batch;
  using NonInteger = supercav::Batch;
  using Nested = supercav::Batch;
  using Literal = supercav::Batch;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 1 };
};
}  // namespace Eigen

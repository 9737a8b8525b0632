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

/// Doubles in the lanes of one instruction set's vector register: 2 for
/// SSE2, 4 for AVX2, 8 for AVX-512.
template <class Arch>
using BatchOf = xsimd::batch<double, Arch>;
#ifndef SUPERCAV_LANE_KERNEL_FILE
/// Doubles in the widest vector register the build targets (2 lanes on
/// baseline x86-64, which has SSE2); wider instruction sets are chosen at run
/// time (batch_simulator.hpp). Not defined in the files compiled for those
/// sets, where the build's widest register is another.
using Batch = BatchOf<xsimd::default_arch>;
#endif

/// `a` where `mask` holds, else `b` (per lane).
inline double select(bool mask, double a, double b) { return mask ? a : b; }
template <class Arch>
BatchOf<Arch> select(const xsimd::batch_bool<double, Arch>& mask, const BatchOf<Arch>& a, const BatchOf<Arch>& b) {
  return xsimd::select(mask, a, b);
}

/// Whether the mask holds in any lane.
inline bool any(bool mask) { return mask; }
template <class Arch>
bool any(const xsimd::batch_bool<double, Arch>& mask) {
  return xsimd::any(mask);
}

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
template <class Arch>
BatchOf<Arch> abs_of(const BatchOf<Arch>& x) {
  return xsimd::abs(x);
}

/// Whether x is finite (neither infinite nor NaN), lane by lane.
inline bool is_finite_of(double x) { return std::isfinite(x); }
template <class Arch>
auto is_finite_of(const BatchOf<Arch>& x) {
  return xsimd::isfinite(x);
}

/// Fixed-size vectors of T: Eigen's for double, the same template for a batch.
template <class T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <class T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <class T>
using Vec6 = Eigen::Matrix<T, 6, 1>;

}  // namespace supercav

namespace Eigen {
/// Lets Eigen's fixed-size vectors hold batches (element-wise arithmetic only).
template <class Arch>
struct NumTraits<supercav::BatchOf<Arch>> : GenericNumTraits<double> {
  using Real = supercav::BatchOf<Arch>;
  using NonInteger = supercav::BatchOf<Arch>;
  using Nested = supercav::BatchOf<Arch>;
  using Literal = supercav::BatchOf<Arch>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 1 };
};
namespace internal {
/// Matrices of batches keep the batch's own alignment. Eigen's default would be
/// its build-wide packet alignment, which the files compiled for wider sets
/// hold at the baseline's 16 bytes (batch_simulator.hpp), less than an AVX
/// batch needs.
template <class Arch, int Size>
struct compute_default_alignment<supercav::BatchOf<Arch>, Size> {
  enum { value = 0 };
};
}  // namespace internal
}  // namespace Eigen

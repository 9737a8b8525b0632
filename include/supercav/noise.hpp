#pragma once
/// Cavity-wall noise (docs/model.md section 6).

#include "supercav/field_problem.hpp"

#include <cstdint>
#include <random>

namespace supercav {

/// Wall-noise settings: nu = amplitude * clamp(xi, -1, 1), with xi an
/// Ornstein-Uhlenbeck process of stationary standard deviation 1/3.
struct NoiseParams {
  double amplitude = 0.0;    ///< A_n: relative gap variation (0.1 = gap within 90-110 %)
  double bandwidth = 600.0;  ///< omega_n, rad/s: corner of the shaping filter
  std::uint64_t seed = 1;    ///< seed of the Gaussian draws

  /// The first setting out of range ("cavity.noise.*"): bandwidth > 0,
  /// 0 <= amplitude < 1 (the gap must stay open).
  std::optional<FieldProblem> validate() const;
};

/// Exact discretisation of the OU process on a fixed step dt:
/// xi <- phi xi + (1/3) sqrt(1 - phi^2) N(0, 1), phi = exp(-omega_n dt), xi(0) = 0.
/// Deterministic for a given seed (mt19937_64 with libstdc++'s normal_distribution).
class WallNoise {
 public:
  WallNoise(const NoiseParams& params, double dt);

  /// Draws the value for the next step and returns nu = A_n clamp(xi, -1, 1).
  double advance();

 private:
  double amplitude_;
  double phi_;
  double innovation_scale_;
  double xi_ = 0.0;
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_;
};

}  // namespace supercav

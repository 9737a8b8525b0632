#include "supercav/noise.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace supercav {

std::optional<FieldProblem> NoiseParams::validate() const {
  if (auto problem = first_not_positive({{"cavity.noise.bandwidth", bandwidth}})) return problem;
  if (auto problem = first_negative({{"cavity.noise.amplitude", amplitude}})) return problem;
  if (amplitude >= 1.0) {
    return FieldProblem{"cavity.noise.amplitude", fmt::format("must be < 1 so that the gap stays open, got {}", amplitude)};
  }
  return std::nullopt;
}

WallNoise::WallNoise(const NoiseParams& params, double dt)
    : amplitude_(params.amplitude),
      phi_(std::exp(-params.bandwidth * dt)),
      innovation_scale_(std::sqrt(1.0 - phi_ * phi_) / 3.0),
      normal_(params.seed) {}

double unit_interval(std::uint64_t bits) {
  // Both halves convert exactly, so their sum is the word rounded once to
  // nearest, as the library's unsigned conversion rounds it; scaling by a power
  // of two is exact.
  const double high = static_cast<double>(static_cast<std::int64_t>(bits >> 32)) * 0x1p32;
  const double low = static_cast<double>(static_cast<std::int64_t>(bits & 0xffff'ffffU));
  const double u = (high + low) * 0x1p-64;
  return u < 1.0 ? u : 0x1.fffffffffffffp-1;
}

double StandardNormal::operator()() {
  if (saved_available_) {
    saved_available_ = false;
    return saved_;
  }
  double x, y, r2;
  do {
    x = 2.0 * unit_interval(engine_()) - 1.0;
    y = 2.0 * unit_interval(engine_()) - 1.0;
    r2 = x * x + y * y;
  } while (r2 > 1.0 || r2 == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
  saved_ = x * scale;
  saved_available_ = true;
  return y * scale;
}

double WallNoise::advance() {
  xi_ = phi_ * xi_ + innovation_scale_ * normal_();
  return amplitude_ * std::clamp(xi_, -1.0, 1.0);
}

}  // namespace supercav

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
      engine_(params.seed) {}

double WallNoise::advance() {
  xi_ = phi_ * xi_ + innovation_scale_ * normal_(engine_);
  return amplitude_ * std::clamp(xi_, -1.0, 1.0);
}

}  // namespace supercav

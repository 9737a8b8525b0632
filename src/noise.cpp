#include "supercav/noise.hpp"

#include <algorithm>
#include <cmath>

namespace supercav {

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

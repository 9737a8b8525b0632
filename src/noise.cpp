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

MersenneTwister64::MersenneTwister64(std::uint64_t seed) {
  state_[0] = seed;
  for (std::size_t i = 1; i < words; ++i) {
    state_[i] = 6364136223846793005ULL * (state_[i - 1] ^ (state_[i - 1] >> 62)) + i;
  }
}

void MersenneTwister64::twist() {
  constexpr std::size_t shift = 156;  // the recurrence's middle term
  // The upper 33 bits of one word and the lower 31 of the next, shifted once,
  // with the twist matrix added where the dropped bit was set.
  const auto mixed = [](std::uint64_t upper, std::uint64_t lower, std::uint64_t far) {
    const std::uint64_t y = (upper & 0xffff'ffff'8000'0000ULL) | (lower & 0x7fff'ffffULL);
    return far ^ (y >> 1) ^ ((0 - (y & 1)) & 0xb502'6f5a'a966'19e9ULL);
  };
  std::size_t k = 0;
  for (; k < words - shift; ++k) state_[k] = mixed(state_[k], state_[k + 1], state_[k + shift]);
  for (; k < words - 1; ++k) state_[k] = mixed(state_[k], state_[k + 1], state_[k + shift - words]);
  state_[words - 1] = mixed(state_[words - 1], state_[0], state_[shift - 1]);
  next_ = 0;
}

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

void WallNoise::draw_block() {
  for (double& value : values_) {
    xi_ = phi_ * xi_ + innovation_scale_ * normal_();
    value = amplitude_ * std::clamp(xi_, -1.0, 1.0);
  }
  next_ = 0;
}

}  // namespace supercav

#include "supercav/noise.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include <fmt/format.h>

namespace supercav {

std::optional<FieldProblem> NoiseParams::validate() const {
  if (auto problem = first_not_positive({{"cavity.noise.bandwidth", bandwidth}})) return problem;
  if (auto problem = first_negative({{noise_amplitude_key, amplitude}})) return problem;
  if (amplitude >= 1.0) {
    return FieldProblem{std::string(noise_amplitude_key), fmt::format("must be < 1 so that the gap stays open, got {}", amplitude)};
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

namespace {

// unit_interval's arithmetic, file-local so that the group draw inlines it
// even where the public function could be interposed (-fPIC without LTO).
// Each 32-bit half becomes a double exactly (as the low bits of 2^52's
// significand, a conversion that vectorises, unlike one from a 64-bit
// integer), so their sum is the word rounded once to nearest, as the library's
// unsigned conversion rounds it; scaling by a power of two is exact.
double canonical_double(std::uint64_t bits) {
  const auto exact = [](std::uint64_t half) { return std::bit_cast<double>(0x4330'0000'0000'0000ULL | half) - 0x1p52; };
  const double u = (exact(bits >> 32) * 0x1p32 + exact(bits & 0xffff'ffffU)) * 0x1p-64;
  return std::min(u, 0x1.fffffffffffffp-1);  // below 1, u is at most 1 - 2^-53 already
}

}  // namespace

double unit_interval(std::uint64_t bits) { return canonical_double(bits); }

void MersenneTwister64::fill(std::span<std::uint64_t> out) {
  while (!out.empty()) {
    if (next_ == words) twist();
    const std::size_t count = std::min(out.size(), words - next_);
    for (std::size_t i = 0; i < count; ++i) out[i] = tempered(state_[next_ + i]);
    next_ += count;
    out = out.subspan(count);
  }
}

void StandardNormal::draw_group() {
  std::array<std::uint64_t, 2 * candidates> words;
  engine_.fill(words);
  std::array<double, 2 * candidates> coordinates;
  for (std::size_t i = 0; i < coordinates.size(); ++i) coordinates[i] = 2.0 * canonical_double(words[i]) - 1.0;
  std::array<double, candidates> x, y, r2;
  for (std::size_t c = 0; c < candidates; ++c) {
    x[c] = coordinates[2 * c];
    y[c] = coordinates[2 * c + 1];
    r2[c] = x[c] * x[c] + y[c] * y[c];
  }
  // The accepted candidates, in order, moved to the front: every candidate is
  // written and the slot advances by the test's 0 or 1, so that nothing
  // branches on a random bit.
  std::size_t accepted = 0;
  for (std::size_t c = 0; c < candidates; ++c) {
    x[accepted] = x[c];
    y[accepted] = y[c];
    r2[accepted] = r2[c];
    accepted += static_cast<std::size_t>(r2[c] <= 1.0 && r2[c] != 0.0);
  }
  std::array<double, candidates> log_r2;
  for (std::size_t i = 0; i < accepted; ++i) log_r2[i] = std::log(r2[i]);
  for (std::size_t i = 0; i < accepted; ++i) {
    const double scale = std::sqrt(-2.0 * log_r2[i] / r2[i]);
    values_[2 * i] = y[i] * scale;
    values_[2 * i + 1] = x[i] * scale;
  }
  drawn_ = 2 * accepted;
  next_ = 0;
}

void StandardNormal::fill(std::span<double> out) {
  while (!out.empty()) {
    while (next_ == drawn_) draw_group();
    const std::size_t count = std::min(out.size(), drawn_ - next_);
    std::copy_n(values_.begin() + static_cast<std::ptrdiff_t>(next_), count, out.begin());
    next_ += count;
    out = out.subspan(count);
  }
}

void WallNoise::draw_block() {
  std::array<double, block> normals;
  normal_.fill(normals);
  // Locals, so that the filter's chain of products and sums stays in registers.
  const double phi = phi_, innovation_scale = innovation_scale_, amplitude = amplitude_;
  double xi = xi_;
  for (std::size_t k = 0; k < block; ++k) {
    xi = phi * xi + innovation_scale * normals[k];
    values_[k] = amplitude * std::clamp(xi, -1.0, 1.0);
  }
  xi_ = xi;
  next_ = 0;
}

}  // namespace supercav

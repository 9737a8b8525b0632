#pragma once
/// Cavity-wall noise (docs/model.md section 6).

#include "supercav/field_problem.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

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

/// The scenario keys of the noise seed and amplitude.
inline constexpr std::string_view noise_seed_key = "cavity.noise.seed";
inline constexpr std::string_view noise_amplitude_key = "cavity.noise.amplitude";

/// The 64-bit Mersenne Twister, word for word std::mt19937_64 of the same seed.
/// Written out because libstdc++'s twist branches on the low bit of every word,
/// which a processor mispredicts half the time; here it is a mask (3.5 times
/// faster on the development machine, docs/speed.md).
class MersenneTwister64 {
 public:
  explicit MersenneTwister64(std::uint64_t seed);

  std::uint64_t operator()() {
    if (next_ == words) twist();
    return tempered(state_[next_++]);
  }

  /// The next out.size() words, as that many calls would return them; the
  /// tempering of a run of state words is a loop the compiler vectorises.
  void fill(std::span<std::uint64_t> out);

 private:
  static constexpr std::size_t words = 312;
  void twist();

  static std::uint64_t tempered(std::uint64_t x) {
    x ^= (x >> 29) & 0x5555'5555'5555'5555ULL;
    x ^= (x << 17) & 0x71d6'7fff'eda6'0000ULL;
    x ^= (x << 37) & 0xfff7'eee0'0000'0000ULL;
    return x ^ (x >> 43);
  }

  std::array<std::uint64_t, words> state_;
  std::size_t next_ = words;
};

/// Standard normal draws equal to those of libstdc++'s
/// std::normal_distribution<double> over std::mt19937_64 (the polar method,
/// the second value of each accepted pair kept for the next call; only a zero's
/// sign may differ). Written out so that the draw is the same with any standard
/// library, and drawn ahead in groups of candidate pairs: the rejection test
/// becomes a branch-free compaction instead of a branch the processor
/// mispredicts about one pair in five, and the group's words, uniforms and
/// square roots are loops the compiler vectorises (docs/speed.md).
class StandardNormal {
 public:
  explicit StandardNormal(std::uint64_t seed) : engine_(seed) {}

  double operator()() {
    while (next_ == drawn_) draw_group();
    return values_[next_++];
  }

  /// The next out.size() draws, as that many calls would return them.
  void fill(std::span<double> out);

 private:
  static constexpr std::size_t candidates = 32;
  void draw_group();

  MersenneTwister64 engine_;
  std::array<double, 2 * candidates> values_{};
  std::size_t drawn_ = 0;
  std::size_t next_ = 0;
};

/// The double in [0, 1) that libstdc++'s std::generate_canonical<double, 53>
/// makes of one 64-bit word: bits / 2^64 rounded to nearest, and 1 - 2^-53 where
/// that rounds up to 1.
double unit_interval(std::uint64_t bits);

/// Exact discretisation of the OU process on a fixed step dt:
/// xi <- phi xi + (1/3) sqrt(1 - phi^2) N(0, 1), phi = exp(-omega_n dt), xi(0) = 0.
/// Deterministic for a given seed (StandardNormal). The values are drawn ahead
/// in blocks: the sequence is the same, and a block's draws, which do not depend
/// on each other, overlap in the processor instead of queueing behind a step's
/// arithmetic (docs/speed.md).
class WallNoise {
 public:
  WallNoise(const NoiseParams& params, double dt);

  /// The value for the next step: nu = A_n clamp(xi, -1, 1).
  double advance() {
    if (next_ == block) draw_block();
    return values_[next_++];
  }

 private:
  static constexpr std::size_t block = 64;
  void draw_block();

  double amplitude_;
  double phi_;
  double innovation_scale_;
  double xi_ = 0.0;
  StandardNormal normal_;
  std::array<double, block> values_{};
  std::size_t next_ = block;
};

}  // namespace supercav

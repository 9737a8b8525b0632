#include "supercav/noise.hpp"

#include "supercav/input_checks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace supercav;

std::vector<double> draw(const NoiseParams& params, double dt, int n) {
  WallNoise noise(params, dt);
  std::vector<double> values(n);
  for (auto& v : values) v = noise.advance();
  return values;
}

TEST(WallNoise, SameSeedSameSequenceOtherSeedOtherSequence) {
  const NoiseParams a{0.1, 600.0, 42};
  EXPECT_EQ(draw(a, 1e-4, 1000), draw(a, 1e-4, 1000));
  NoiseParams b = a;
  b.seed = 43;
  EXPECT_NE(draw(a, 1e-4, 1000), draw(b, 1e-4, 1000));
}

TEST(WallNoise, ZeroAmplitudeIsSilent) {
  for (double v : draw({0.0, 600.0, 1}, 1e-4, 100)) EXPECT_EQ(v, 0.0);
}

TEST(WhySeedsFlyOneRun, OnlyWithoutNoiseThatNoRunBringsBack) {
  const NoiseParams quiet{0.0, 600.0, 1};
  EXPECT_EQ(why_seeds_fly_one_run(quiet, false), "cavity.noise.amplitude = 0, so noise seeds change nothing");
  // The reason holds: another seed draws the same silence.
  EXPECT_EQ(draw(quiet, 1e-4, 100), draw({0.0, 600.0, 2}, 1e-4, 100));
  EXPECT_EQ(why_seeds_fly_one_run(quiet, true), std::nullopt);
  EXPECT_EQ(why_seeds_fly_one_run({0.1, 600.0, 1}, false), std::nullopt);
}

TEST(WallNoise, StaysWithinTheAmplitude) {
  for (double v : draw({0.5, 600.0, 3}, 1e-4, 20000)) EXPECT_LE(std::abs(v), 0.5);
}

TEST(WallNoise, StationaryStatisticsOfTheOrnsteinUhlenbeckProcess) {
  // Unit amplitude removes the scale; clamping at 3 sigma barely changes the moments.
  const double dt = 1e-4, bandwidth = 600.0;
  const auto xs = draw({1.0, bandwidth, 11}, dt, 400000);
  double mean = 0, var = 0, lag = 0;
  for (double x : xs) mean += x;
  mean /= xs.size();
  for (std::size_t i = 0; i < xs.size(); ++i) {
    var += (xs[i] - mean) * (xs[i] - mean);
    if (i + 1 < xs.size()) lag += (xs[i] - mean) * (xs[i + 1] - mean);
  }
  var /= xs.size();
  lag /= (xs.size() - 1);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(var), 1.0 / 3.0, 0.01);
  // One-step correlation exp(-omega_n dt).
  EXPECT_NEAR(lag / var, std::exp(-bandwidth * dt), 0.01);
}

TEST(WallNoise, SlowerFilterMeansStrongerCorrelation) {
  const auto fast = draw({1.0, 600.0, 5}, 1e-3, 50000);
  const auto slow = draw({1.0, 60.0, 5}, 1e-3, 50000);
  auto lag1 = [](const std::vector<double>& x) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i + 1 < x.size(); ++i) num += x[i] * x[i + 1], den += x[i] * x[i];
    return num / den;
  };
  EXPECT_GT(lag1(slow), lag1(fast) + 0.3);
}

TEST(MersenneTwister64, EqualsTheStandardEngineWordForWord) {
  // The standard fixes the 10000th word of a default-seeded std::mt19937_64.
  MersenneTwister64 standard_seed(5489);
  std::uint64_t word = 0;
  for (int i = 0; i < 10000; ++i) word = standard_seed();
  EXPECT_EQ(word, 9981545732273789042ULL);
  // Several twists of the state, for seeds with few and with all bits set.
  for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{42}, ~std::uint64_t{0}}) {
    MersenneTwister64 engine(seed);
    std::mt19937_64 reference(seed);
    for (int i = 0; i < 100000; ++i) ASSERT_EQ(engine(), reference()) << "seed " << seed << ", word " << i;
  }
}

TEST(MersenneTwister64, FillsSpansWithTheWordsOfSingleCalls) {
  MersenneTwister64 engine(7);
  std::mt19937_64 reference(7);
  std::vector<std::uint64_t> words;
  // Spans shorter than, equal to and longer than the 312-word state, mixed with
  // single calls, so that fills start and end on both sides of a twist.
  for (std::size_t size : {1U, 5U, 311U, 312U, 313U, 1000U, 64U}) {
    words.resize(size);
    engine.fill(words);
    for (std::size_t i = 0; i < size; ++i) ASSERT_EQ(words[i], reference()) << "span of " << size << ", word " << i;
    ASSERT_EQ(engine(), reference()) << "after a span of " << size;
  }
}

#if defined(__GLIBCXX__)
// The draw is written to reproduce libstdc++'s, so that library is the reference.

// An engine that returns one fixed word, to feed std::generate_canonical.
struct FixedWord {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  result_type word;
  result_type operator()() const { return word; }
};

TEST(UnitInterval, EqualsTheLibrarysCanonicalDoubleOfTheSameWord) {
  std::vector<std::uint64_t> words = {0,
                                      1,
                                      (std::uint64_t{1} << 53) - 1,
                                      std::uint64_t{1} << 53,
                                      (std::uint64_t{1} << 63) - 1,
                                      std::uint64_t{1} << 63,
                                      (std::uint64_t{1} << 63) + 1,
                                      ~std::uint64_t{0} - 1024,  // 2^64 - 1025 rounds down to 2^64 - 2^11
                                      ~std::uint64_t{0} - 1023,  // 2^64 - 2^10, a tie: rounds to even, 2^64
                                      ~std::uint64_t{0}};
  // Words whose low 11 bits sit at and around the rounding half-way point.
  std::mt19937_64 bits(5);
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t high = bits() & ~std::uint64_t{0x7ff};
    for (std::uint64_t low : {0x3ffU, 0x400U, 0x401U, 0x7ffU}) words.push_back(high | low);
    words.push_back(bits());
  }
  for (std::uint64_t word : words) {
    FixedWord engine{word};
    const double expected = std::generate_canonical<double, std::numeric_limits<double>::digits>(engine);
    ASSERT_EQ(unit_interval(word), expected) << "word " << word;
  }
  EXPECT_EQ(unit_interval(~std::uint64_t{0}), std::nextafter(1.0, 0.0));
}

TEST(StandardNormal, EqualsTheLibrarysNormalDistributionDrawForDraw) {
  for (std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{42}, ~std::uint64_t{0}}) {
    StandardNormal normal(seed);
    std::mt19937_64 engine(seed);
    std::normal_distribution<double> reference;
    for (int i = 0; i < 1000000; ++i) ASSERT_EQ(normal(), reference(engine)) << "seed " << seed << ", draw " << i;
  }
}

TEST(StandardNormal, FillsSpansWithTheDrawsOfSingleCalls) {
  StandardNormal normal(3);
  std::mt19937_64 engine(3);
  std::normal_distribution<double> reference;
  std::vector<double> draws;
  // Spans that start at odd and even draws, inside a group and across group
  // boundaries (a group holds at most 64 draws), and spans of many groups.
  for (std::size_t size : {1U, 3U, 64U, 65U, 1000U, 7U}) {
    draws.resize(size);
    normal.fill(draws);
    for (std::size_t i = 0; i < size; ++i) ASSERT_EQ(draws[i], reference(engine)) << "span of " << size << ", draw " << i;
    ASSERT_EQ(normal(), reference(engine)) << "after a span of " << size;
  }
}

TEST(WallNoise, IsTheExactOrnsteinUhlenbeckStepOverTheLibrarysNormalDraws) {
  const NoiseParams params{0.1, 600.0, 11};
  const double dt = 1e-4;
  const double phi = std::exp(-params.bandwidth * dt);
  const double innovation_scale = std::sqrt(1.0 - phi * phi) / 3.0;
  std::mt19937_64 engine(params.seed);
  std::normal_distribution<double> normal;
  WallNoise noise(params, dt);
  double xi = 0.0;
  int clipped = 0;
  for (int k = 0; k < 200000; ++k) {
    xi = phi * xi + innovation_scale * normal(engine);
    clipped += std::abs(xi) > 1.0;
    ASSERT_EQ(noise.advance(), params.amplitude * std::clamp(xi, -1.0, 1.0)) << "step " << k;
  }
  EXPECT_GT(clipped, 0);  // the clamp was exercised
}
#endif

}  // namespace

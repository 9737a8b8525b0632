#include "supercav/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

}  // namespace

#include "supercav/history.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace supercav;

PlantState cubic(double t) { return PlantState(1 + 2 * t - t * t + 0.5 * t * t * t, -3 * t * t * t, 2.0, t); }
PlantState cubic_rate(double t) { return PlantState(2 - 2 * t + 1.5 * t * t, -9 * t * t, 0.0, 1.0); }

TEST(StateHistory, HermiteIsExactForCubicSignals) {
  const double dt = 0.01;
  StateHistory h(dt, 0.05, PlantState::Zero());
  for (int k = 0; k <= 100; ++k) h.push(cubic(k * dt), cubic_rate(k * dt));
  // Reads within the horizon (0.05 s) of the latest sample, between grid points.
  for (double t = 0.955; t <= 1.0; t += 0.0037) {
    EXPECT_TRUE(h.hermite(t).isApprox(cubic(t), 1e-12)) << t;
  }
  EXPECT_TRUE(h.hermite(1.0).isApprox(cubic(1.0), 1e-14));
}

TEST(StateHistory, HermiteIsFourthOrderForSmoothSignals) {
  auto err = [](double dt) {
    StateHistory h(dt, 1.0, PlantState::Zero());
    for (int k = 0; k * dt <= 1.0 + 1e-12; ++k) {
      const double t = k * dt;
      h.push(PlantState::Constant(std::sin(5 * t)), PlantState::Constant(5 * std::cos(5 * t)));
    }
    double worst = 0;
    for (double t = 0.013; t < 0.99; t += 0.0071) worst = std::max(worst, std::abs(h.hermite(t)[0] - std::sin(5 * t)));
    return worst;
  };
  const double ratio = err(0.02) / err(0.01);
  EXPECT_NEAR(ratio, 16.0, 3.0);
}

TEST(StateHistory, LinearInterpolatesSamplesAndHoldsThePastAtTheInitialState) {
  const PlantState initial(7, 7, 7, 7);
  StateHistory h(0.5, 2.0, initial);
  h.push(PlantState::Constant(1.0));
  h.push(PlantState::Constant(3.0));
  h.push(PlantState::Constant(4.0));
  EXPECT_EQ(h.linear(-0.1), initial);
  EXPECT_EQ(h.hermite(-0.1), initial);
  EXPECT_DOUBLE_EQ(h.linear(0.25)[0], 2.0);
  EXPECT_DOUBLE_EQ(h.linear(0.75)[0], 3.5);
  EXPECT_DOUBLE_EQ(h.linear(1.0)[0], 4.0);
}

TEST(StateHistory, RingKeepsTheHorizonAfterManyPushes) {
  StateHistory h(0.1, 0.3, PlantState::Zero());
  for (int k = 0; k < 1000; ++k) h.push(PlantState::Constant(k));
  EXPECT_EQ(h.size(), 1000u);
  EXPECT_DOUBLE_EQ(h.linear(99.9 - 0.3)[0], 996.0);
  EXPECT_DOUBLE_EQ(h.linear(99.9 - 0.25)[0], 996.5);
}

TEST(StateHistory, ReservesAPowerOfTwoOfSlotsForTheHorizon) {
  // 2 s / 0.5 s = 4 intervals, plus 3 slots, rounded up to 8; a state and a rate of 4 doubles each.
  EXPECT_EQ(StateHistory::reserved_bytes(0.5, 2.0), 8u * 2u * 4u * sizeof(double));
  EXPECT_EQ(StateHistory::reserved_bytes(0.5, 2.5), 8u * 2u * 4u * sizeof(double));
  EXPECT_EQ(StateHistory::reserved_bytes(0.5, 3.0), 16u * 2u * 4u * sizeof(double));
}

}  // namespace

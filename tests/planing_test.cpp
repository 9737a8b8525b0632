#include "supercav/planing.hpp"

#include <gtest/gtest.h>

namespace {

using namespace supercav;

const VehicleParams p;
const double gap = cavity_geometry(p).nominal_gap;

// A state whose transom sits `offset` below the cavity centre, with the body
// axis turned by `angle` against the cavity axis.
PlantState state_with(double offset, double angle, PlantState& delayed) {
  delayed = PlantState(0.3, 0.01, 0.2, 0.0);
  const double theta = delayed[1] - delayed[2] / p.V + angle;
  return PlantState(delayed[0] + offset - p.L * theta, theta, 0.1, 0.0);
}

TEST(Planing, OffsetAndAngleFollowTheDelayedPath) {
  const PlantState x(1.0, 0.02, 0.5, 0.1), xd(0.9, 0.01, 0.3, 0.0);
  EXPECT_DOUBLE_EQ(transom_offset(p.L, x, xd), 1.0 + p.L * 0.02 - 0.9);
  EXPECT_DOUBLE_EQ(cavity_axis_angle(p.V, x, xd), 0.02 - 0.01 + 0.3 / p.V);
}

TEST(Planing, SteadyMotionReducesToTheBenchmarkOffsetAndAngle) {
  // Constant w and theta: z(t) - z(t - tau) = (w - V theta) tau, so e = L w / V
  // and alpha_g = w / V, the benchmark's instantaneous formulas.
  const double w = 0.8, theta = 0.004, tau = cavity_delay(p);
  const PlantState xd(0.0, theta, w, 0.0);
  const PlantState x((w - p.V * theta) * tau, theta, w, 0.0);
  EXPECT_NEAR(transom_offset(p.L, x, xd), p.L * w / p.V, 1e-15);
  EXPECT_NEAR(cavity_axis_angle(p.V, x, xd), w / p.V, 1e-15);
}

TEST(Planing, ModesSwitchAtTheGap) {
  PlantState xd;
  EXPECT_EQ(planing_contact(p, state_with(0.0, 0.01, xd), xd, gap).mode, PlaningMode::free_flight);
  EXPECT_EQ(planing_contact(p, state_with(0.99 * gap, 0.01, xd), xd, gap).mode, PlaningMode::free_flight);
  EXPECT_EQ(planing_contact(p, state_with(1.01 * gap, 0.01, xd), xd, gap).mode, PlaningMode::bottom_planing);
  EXPECT_EQ(planing_contact(p, state_with(-1.01 * gap, 0.01, xd), xd, gap).mode, PlaningMode::top_planing);
  const PlaningContact free = planing_contact(p, state_with(0.5 * gap, 0.01, xd), xd, gap);
  EXPECT_EQ(free.force, 0.0);
  EXPECT_EQ(free.immersion, 0.0);
}

TEST(Planing, ImmersionIsTheOffsetBeyondTheGap) {
  PlantState xd;
  EXPECT_NEAR(planing_contact(p, state_with(gap + 0.004, 0.01, xd), xd, gap).immersion, 0.004, 1e-12);
  EXPECT_NEAR(planing_contact(p, state_with(-gap - 0.003, 0.01, xd), xd, gap).immersion, 0.003, 1e-12);
}

TEST(Planing, ForceIsContinuousAcrossTheSwitchingSurface) {
  PlantState xd;
  for (double side : {1.0, -1.0}) {
    const double eps = 1e-9;
    const PlaningContact outside = planing_contact(p, state_with(side * (gap + eps), 0.02, xd), xd, gap);
    EXPECT_NE(outside.mode, PlaningMode::free_flight);
    EXPECT_NEAR(outside.force, 0.0, 1e-4);
    // The force grows from zero: halving a small immersion roughly halves it.
    const double f1 = planing_contact(p, state_with(side * (gap + 2e-5), 0.02, xd), xd, gap).force;
    const double f2 = planing_contact(p, state_with(side * (gap + 1e-5), 0.02, xd), xd, gap).force;
    EXPECT_NEAR(f1 / f2, 2.0, 1e-2);
  }
}

TEST(Planing, BottomPlaningPressingIntoTheWallPushesTheTailUp) {
  PlantState xd;
  const PlaningContact c = planing_contact(p, state_with(gap + 0.005, 0.01, xd), xd, gap);
  ASSERT_EQ(c.mode, PlaningMode::bottom_planing);
  EXPECT_GT(c.angle, 0.0);
  EXPECT_LT(c.force, 0.0);  // positive down, so up is negative
}

TEST(Planing, TopPlaningPressingIntoTheWallPushesTheTailDown) {
  PlantState xd;
  // The tail above the centre, turned further up (alpha_g < 0): pressing upwards.
  const PlaningContact c = planing_contact(p, state_with(-gap - 0.005, -0.01, xd), xd, gap);
  ASSERT_EQ(c.mode, PlaningMode::top_planing);
  EXPECT_GT(c.angle, 0.0);
  EXPECT_GT(c.force, 0.0);
}

TEST(Planing, ForceMatchesTheFormulaByHand) {
  PlantState xd;
  const double h = 0.006, angle = 0.012;
  const PlaningContact c = planing_contact(p, state_with(gap + h, angle, xd), xd, gap);
  const double hp = h / p.R, rp = gap / p.R;
  const double expected =
      -(p.V * p.V / p.L) * (1.0 - (rp / (hp + rp)) * (rp / (hp + rp))) * (1.0 + hp) / (1.0 + 2.0 * hp) * angle;
  EXPECT_NEAR(c.force, expected, 1e-10 * std::abs(expected));
}

TEST(Planing, ForceGradientMatchesCentralDifferences) {
  // Bottom and top planing, shallow and deep; free flight has a zero gradient.
  for (const double offset : {gap + 0.002, gap + 0.03, -gap - 0.01, 0.5 * gap}) {
    PlantState delayed;
    const PlantState x = state_with(offset, offset > 0 ? 0.02 : -0.015, delayed);
    const PlaningContact c = planing_contact(p, x, delayed, gap);
    const PlaningForceGradient g = planing_force_gradient(p, gap, c.immersion, c.angle);
    const double step = 1e-7;
    for (int i = 0; i < 4; ++i) {
      const PlantState e = PlantState::Unit(i) * step;
      const double d_state = (planing_contact<double>(p, x + e, delayed, gap).force -
                              planing_contact<double>(p, x - e, delayed, gap).force) / (2 * step);
      const double d_delayed = (planing_contact<double>(p, x, delayed + e, gap).force -
                                planing_contact<double>(p, x, delayed - e, gap).force) / (2 * step);
      EXPECT_NEAR(g.d_state[i], d_state, 1e-5 * (1.0 + std::abs(d_state))) << "offset " << offset << ", x" << i;
      EXPECT_NEAR(g.d_delayed[i], d_delayed, 1e-5 * (1.0 + std::abs(d_delayed))) << "offset " << offset << ", xd" << i;
    }
  }
}

}  // namespace

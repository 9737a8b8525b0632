#include "supercav/dynamics.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace {

using namespace supercav;

TEST(Dynamics, TrimIsAnEquilibriumOfLevelFlight) {
  const Vehicle v = make_vehicle(VehicleParams{});
  const PlantState x = PlantState::Zero();
  const PlantState rate = plant_derivative(v, x, x, trim_deflection(v.linear), v.cavity.nominal_gap);
  EXPECT_TRUE(rate.isZero(1e-12)) << rate.transpose();
}

TEST(Dynamics, KinematicsAndLinearPart) {
  const Vehicle v = make_vehicle(VehicleParams{});
  const PlantState x(0.3, 0.01, 0.4, -0.2);
  const Deflection u(0.05, -0.02);
  const PlantState rate = plant_derivative(v.linear, x, u, 0.0);
  EXPECT_DOUBLE_EQ(rate[0], 0.4 - 75.0 * 0.01);
  EXPECT_DOUBLE_EQ(rate[1], -0.2);
  const Vector2 expected = v.linear.M.inverse() * (v.linear.A_wq * x.tail<2>() + v.linear.B_wq * u + v.linear.F_g);
  EXPECT_NEAR(rate[2], expected[0], 1e-10);
  EXPECT_NEAR(rate[3], expected[1], 1e-10);
}

TEST(Dynamics, PlaningForceActsAtTheTransom) {
  const Vehicle v = make_vehicle(VehicleParams{});
  const PlantState x = PlantState::Zero();
  const Deflection u = Deflection::Zero();
  const PlantState diff = plant_derivative(v.linear, x, u, 2.0) - plant_derivative(v.linear, x, u, 0.0);
  // M [dw', dq'] = F_p [1, L]
  const Vector2 force = v.linear.M * diff.tail<2>();
  EXPECT_NEAR(force[0], 2.0, 1e-12);
  EXPECT_NEAR(force[1], 2.0 * 1.8, 1e-12);
}

TEST(Actuator, FirstOrderLagTowardsTheClippedCommand) {
  const Deflection delta(0.1, -0.1), command(0.3, -0.5);
  const ActuatorParams free{};
  const Deflection free_rate = actuator_rates(free, delta, command);
  EXPECT_DOUBLE_EQ(free_rate[0], 200.0 * 0.2);
  EXPECT_DOUBLE_EQ(free_rate[1], 200.0 * -0.4);
  const ActuatorParams limited{{200.0, 0.25, std::nullopt}, {200.0, 0.25, std::nullopt}};
  const Deflection limited_rate = actuator_rates(limited, delta, command);
  EXPECT_DOUBLE_EQ(limited_rate[0], 200.0 * 0.15);
  EXPECT_DOUBLE_EQ(limited_rate[1], 200.0 * -0.15);
}

TEST(Actuator, RateLimitClipsTheLagPerChannel) {
  // Fin: 200 (0.3 - 0.1) = 40 rad/s clipped to 10; cavitator: bandwidth 50,
  // deflection limit 0.2, 50 (-0.2 - (-0.1)) = -5 rad/s, inside its 8 rad/s.
  const ActuatorParams actuator{{200.0, std::nullopt, 10.0}, {50.0, 0.2, 8.0}};
  const Deflection rate = actuator_rates(actuator, Deflection(0.1, -0.1), Deflection(0.3, -0.5));
  EXPECT_DOUBLE_EQ(rate[0], 10.0);
  EXPECT_DOUBLE_EQ(rate[1], -5.0);
}

TEST(Actuator, ClipsReportsEitherLimitActing) {
  const ActuatorChannel channel{200.0, 0.25, 10.0};
  EXPECT_FALSE(actuator_clips(channel, 0.1, 0.12));  // 4 rad/s, inside both limits
  EXPECT_TRUE(actuator_clips(channel, 0.2, 0.3));    // beyond the deflection limit
  EXPECT_TRUE(actuator_clips(channel, 0.1, 0.2));    // 20 rad/s beyond the rate limit
  EXPECT_FALSE(actuator_clips(ActuatorChannel{}, 0.0, 5.0));  // no limits, never clipped
}

TEST(Actuator, LimitDeflectionUsesEachChannelsLimit) {
  const ActuatorParams actuator{{200.0, 0.1, std::nullopt}, {200.0, std::nullopt, std::nullopt}};
  const Deflection limited = limit_deflection(actuator, Deflection(-0.3, 0.3));
  EXPECT_EQ(limited, Deflection(-0.1, 0.3));
}

}  // namespace

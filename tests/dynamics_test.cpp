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

TEST(Actuator, FirstOrderLagTowardsTheClampedCommand) {
  const Deflection delta(0.1, -0.1), command(0.3, -0.5);
  const Deflection free = actuator_rate(200.0, std::nullopt, delta, command);
  EXPECT_DOUBLE_EQ(free[0], 200.0 * 0.2);
  EXPECT_DOUBLE_EQ(free[1], 200.0 * -0.4);
  const Deflection limited = actuator_rate(200.0, 0.25, delta, command);
  EXPECT_DOUBLE_EQ(limited[0], 200.0 * 0.15);
  EXPECT_DOUBLE_EQ(limited[1], 200.0 * -0.15);
}

}  // namespace

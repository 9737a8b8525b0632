#include "supercav/plant.hpp"

#include <gtest/gtest.h>

namespace {

using namespace supercav;

const Vehicle vehicle = make_vehicle(VehicleParams{});

TEST(Plant, StartsLevelAtTheClippedTrim) {
  const Plant free(vehicle, ActuatorParams{});
  EXPECT_EQ(free.initial_state().head<4>(), PlantState::Zero());
  EXPECT_EQ(free.initial_state().tail<2>(), trim_deflection(vehicle.linear));
  // The trim fin deflection is ~0.0993 rad: a 0.05 rad limit holds it there.
  const Plant limited(vehicle, ActuatorParams{{200.0, 0.05, std::nullopt}, {}});
  EXPECT_DOUBLE_EQ(limited.initial_state()[4], 0.05);
  EXPECT_EQ(limited.initial_state()[5], trim_deflection(vehicle.linear)[1]);
}

TEST(Plant, DerivativeJoinsVehicleAndActuators) {
  const ActuatorParams actuator{{150.0, std::nullopt, 5.0}, {80.0, 0.1, std::nullopt}};
  const Plant plant(vehicle, actuator);
  Plant::State y;
  y << -0.2, 0.03, 0.5, 0.1, 0.02, -0.01;
  const PlantState delayed = PlantState::Zero();
  const Deflection command(0.3, 0.4);
  const double gap = vehicle.cavity.nominal_gap;
  const Plant::State dy = plant.derivative(0.0, y, delayed, gap, command);
  EXPECT_EQ(dy.head<4>(), plant_derivative(vehicle, y.head<4>(), delayed, y.tail<2>(), gap));
  EXPECT_DOUBLE_EQ(dy[4], 5.0);                   // 150 (0.3 - 0.02) = 42 clipped to 5
  EXPECT_DOUBLE_EQ(dy[5], 80.0 * (0.1 + 0.01));  // command clipped to 0.1
  // The state planes (e = L theta > gap): the force is in the derivative.
  const PlaningContact contact = plant.contact(y, delayed, gap);
  ASSERT_NE(contact.mode, PlaningMode::free_flight);
  EXPECT_EQ(plant.rates(y, contact.force, command), dy);
  EXPECT_NE(plant.rates(y, 0.0, command), dy);
}

}  // namespace

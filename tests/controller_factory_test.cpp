#include "supercav/controller_factory.hpp"

#include "supercav/feedback_linearizing_controller.hpp"
#include "supercav/scenario.hpp"

#include <gtest/gtest.h>

namespace {

using namespace supercav;

TEST(ControllerFactory, ThePapersControllerIsTheDefault) {
  EXPECT_EQ(controller_types().front(), ControllerParams{}.type);
  EXPECT_EQ(ControllerParams{}.type, "feedback_linearizing");
}

TEST(ControllerFactory, BuildsTheNamedTypeAndRefusesUnknownOnes) {
  const Vehicle vehicle = make_vehicle(VehicleParams{});
  const ActuatorParams actuator;
  const ManeuverParams maneuver;
  ControllerParams params;
  const ControllerSetup setup{vehicle, actuator, maneuver, params, 1e-4, {PlantState::Zero(), Deflection::Zero()}};
  for (const std::string& type : controller_types()) {
    params.type = type;
    EXPECT_NE(make_controller(setup), nullptr) << type;
  }
  params.type = "feedback_linearizing";
  EXPECT_NE(dynamic_cast<FeedbackLinearizingController*>(make_controller(setup).get()), nullptr);
  params.type = "pid";
  EXPECT_THROW(make_controller(setup), std::invalid_argument);
}

TEST(ControllerFactory, NamesTheTypeThatAloneReadsAKey) {
  EXPECT_EQ(controller_type_reading("controller.gains.k110"), "feedback_linearizing");
  EXPECT_EQ(controller_type_reading("controller.planing_compensation"), "feedback_linearizing");
  EXPECT_EQ(controller_type_reading("controller.receding_horizon.horizon"), "receding_horizon");
  EXPECT_EQ(controller_type_reading("controller.delay_error"), "");
  EXPECT_EQ(controller_type_reading("actuator.bandwidth"), "");
  // Every type owns real keys: a misspelt prefix would own none.
  for (const std::string& type : controller_types()) {
    std::size_t owned = 0;
    for (const std::string& key : scenario_keys()) owned += controller_type_reading(key) == type ? 1 : 0;
    EXPECT_GT(owned, 0u) << type;
  }
}

TEST(ControllerParams, ValidateNamesTheKey) {
  ControllerParams params;
  EXPECT_FALSE(params.validate());
  params.type = "pid";
  ASSERT_TRUE(params.validate());
  EXPECT_EQ(params.validate()->key, "controller.type");
  EXPECT_NE(params.validate()->reason.find("feedback_linearizing"), std::string::npos);
  params = ControllerParams{};
  params.delay_error = -1.0;
  EXPECT_EQ(params.validate()->key, "controller.delay_error");
  params = ControllerParams{};
  params.gains.k221 = -1.0;
  EXPECT_EQ(params.validate()->key, "controller.gains.k221");
}

}  // namespace

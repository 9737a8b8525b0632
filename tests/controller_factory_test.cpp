#include "supercav/controller_factory.hpp"

#include "supercav/feedback_linearizing_controller.hpp"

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

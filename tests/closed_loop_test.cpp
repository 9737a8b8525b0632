#include "supercav/closed_loop.hpp"

#include "supercav/feedback_linearizing_controller.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace {

using namespace supercav;

Scenario short_paper() {
  Scenario s = paper_scenario();
  s.simulation.duration = 0.5;
  return s;
}

// A controller that records what it was given and holds a fixed command.
class FixedCommand final : public Controller {
 public:
  explicit FixedCommand(const ControllerSetup& setup) : sample_time(setup.sample_time), vehicle(&setup.vehicle) {}
  Deflection compute(double t, const Measurement& measured, const ReferencePoint& reference) override {
    last_t = t, last = measured, ++calls;
    references.emplace_back(t, reference);
    return Deflection(0.1, 0.03);
  }
  void reset() override { calls = 0, references.clear(); }
  double sample_time;
  const Vehicle* vehicle;
  double last_t = -1.0;
  Measurement last{};
  int calls = 0;
  std::vector<std::pair<double, ReferencePoint>> references;
};

TEST(ClosedLoop, ThePlantAndTheControllerShareOneVehicleAndSampleTime) {
  Scenario s = short_paper();
  s.controller.sample_time = 1e-3;
  FixedCommand* built = nullptr;
  ClosedLoop loop(s, [&](const ControllerSetup& setup) {
    auto controller = std::make_unique<FixedCommand>(setup);
    built = controller.get();
    return controller;
  });
  ASSERT_NE(built, nullptr);
  EXPECT_EQ(built->vehicle, &loop.plant().vehicle());
  EXPECT_DOUBLE_EQ(built->sample_time, 1e-3);
  const SimulationResult r = loop.simulator().run();
  EXPECT_EQ(built->calls, 501);  // t = 0, 1 ms, ..., 500 ms (the final state is sampled too)
  // The measurement carries the actuator positions the plant holds.
  EXPECT_NEAR(built->last.delta[0], 0.1, 1e-6);
  EXPECT_EQ(r.trajectory.columns[7].back(), 0.1);
}

TEST(ClosedLoop, TheControllerIsGivenTheManeuverAtEachSample) {
  Scenario s = short_paper();
  s.controller.sample_time = 1.3e-3;  // 13 steps: most steps do not sample
  s.maneuver.start = 0.05;            // the rise, with every derivative nonzero, inside the run
  FixedCommand* built = nullptr;
  ClosedLoop loop(s, [&](const ControllerSetup& setup) {
    auto controller = std::make_unique<FixedCommand>(setup);
    built = controller.get();
    return controller;
  });
  loop.simulator().run();
  const ReferenceTrack track(s.maneuver, loop.plant().vehicle().linear.V);
  ASSERT_EQ(built->references.size(), 385u);  // t = 0, 1.3 ms, ..., 499.2 ms
  int rising = 0;
  for (const auto& [t, given] : built->references) {
    ASSERT_TRUE(given == track.at(t)) << "t = " << t;
    rising += given.z_ddot != 0.0;
  }
  EXPECT_GT(rising, 300);
  // A second run of the same simulator hands over the same points from its start.
  const auto first = built->references;
  loop.simulator().run();
  ASSERT_EQ(built->references.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    ASSERT_EQ(built->references[i].first, first[i].first);
    ASSERT_TRUE(built->references[i].second == first[i].second) << "sample " << i;
  }
}

TEST(ClosedLoop, ByDefaultTheScenarioChoosesThePapersController) {
  ClosedLoop loop(short_paper());
  EXPECT_NE(dynamic_cast<FeedbackLinearizingController*>(&loop.controller()), nullptr);
  const SimulationResult a = loop.simulator().run();
  const SimulationResult b = simulate(short_paper());
  EXPECT_EQ(a.trajectory.columns, b.trajectory.columns);
}

TEST(ClosedLoop, ASingularVehicleIsAnInputError) {
  Scenario s = short_paper();
  s.vehicle.n = 0.0;
  EXPECT_THROW(ClosedLoop loop(s), InputError);
}

}  // namespace

// Misspelt keys, degrees for radians and hertz for rad/s: the hints a new user gets.

#include "supercav/input_checks.hpp"

#include "supercav/controller_factory.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <tuple>

namespace supercav {
namespace {

TEST(EditDistance, HandWorkedCases) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("abc", "abc"), 0u);
  EXPECT_EQ(edit_distance("actuator.bandwith", "actuator.bandwidth"), 1u);
}

TEST(KeySuggestion, SpellingSectionAndLeaf) {
  EXPECT_EQ(key_suggestion("actuator.bandwith"), "did you mean actuator.bandwidth?");
  EXPECT_EQ(key_suggestion("noise.amplitude"), "did you mean cavity.noise.amplitude?");
  EXPECT_EQ(key_suggestion("vehicle.amplitude"), "did you mean cavity.noise.amplitude or maneuver.amplitude?");
  EXPECT_EQ(key_suggestion("vehicle.speed"), "`supercav keys` lists every key");
  EXPECT_EQ(key_suggestion("cavity.noise"),
            "cavity.noise is a table: did you mean cavity.noise.amplitude, cavity.noise.bandwidth or cavity.noise.seed?");
  EXPECT_EQ(key_suggestion("controller"),
            "controller is a table: did you mean controller.type, controller.delay_error, controller.sample_time or "
            "one of its 15 other keys (`supercav keys` lists them)?");
  EXPECT_EQ(key_suggestion("name"), "name and base go at the top of a scenario file or dict, not among its settings "
                                    "(the output folder of simulate and sweep is their --out)");
  EXPECT_EQ(key_suggestion("run", {"runs", "seed"}), "did you mean runs?");
  EXPECT_EQ(key_suggestion("actuator.bandwith", {"runs", "seed"}), "did you mean actuator.bandwidth?");
}

TEST(TableSuggestion, NearestTablesElseKeys) {
  EXPECT_EQ(table_suggestion("actuators"), "did you mean [actuator]?");
  EXPECT_EQ(table_suggestion("cavity.noize"), "did you mean [cavity.noise]?");
  // Nothing within two edits: the key suggestion's fallbacks.
  EXPECT_EQ(table_suggestion("noise.amplitude"), "did you mean cavity.noise.amplitude?");
}

TEST(UnitProblem, RadiansAboveAQuarterTurnAreRefused) {
  Scenario s = paper_scenario();
  s.actuator.max_deflection = 1.5;
  EXPECT_FALSE(find_unit_problem(s));
  s.actuator.max_deflection = 20.0;
  const auto problem = find_unit_problem(s);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->key, "actuator.max_deflection");
  EXPECT_EQ(problem->reason,
            "20 rad is 1146 degrees; angles are in radians and at most pi/2 = 1.571 here. If you meant 20 degrees, "
            "write 0.3491");
}

TEST(UnitWarnings, ABandwidthThatReadsAsHertz) {
  Scenario s = paper_scenario();
  EXPECT_TRUE(unit_warnings(s, true).empty());
  s.actuator.bandwidth = 30.0;  // 30 Hz meant: 188 rad/s
  ASSERT_EQ(unit_warnings(s, true).size(), 1u);
  EXPECT_EQ(unit_warnings(s, true)[0],
            "actuator.bandwidth: 30 rad/s (4.77 Hz) is far slower than the tracking poles (slowest 200 rad/s) and "
            "will likely lose the vehicle; the unit is rad/s, not Hz: 30 Hz would be 188.5");
  s.actuator.bandwidth = 10.0;  // 63 rad/s would still be too slow: not a unit mix-up
  EXPECT_TRUE(unit_warnings(s, true).empty());
  s.actuator.bandwidth = 150.0;
  EXPECT_TRUE(unit_warnings(s, true).empty());
}

TEST(UnitWarnings, ADelayErrorThatReadsAsAPercentage) {
  Scenario s = paper_scenario();
  s.controller.delay_error = 0.8;  // the largest error the delay study sweeps
  EXPECT_TRUE(unit_warnings(s, true).empty());
  s.controller.delay_error = 20.0;  // 20 % meant
  ASSERT_EQ(unit_warnings(s, true).size(), 1u);
  EXPECT_EQ(unit_warnings(s, true)[0],
            "controller.delay_error: 20 makes the controller assume a delay of 21 tau; the error is a fraction, not a "
            "percentage: 20 % would be 0.2");
}

TEST(FlightWarnings, ASettingOfAControllerTypeNotFlown) {
  Scenario s = paper_scenario();
  s.controller.receding_horizon.horizon = 0.2;  // read only by receding_horizon
  ASSERT_EQ(flight_warnings(s).size(), 1u);
  EXPECT_EQ(flight_warnings(s)[0],
            "controller.receding_horizon.horizon: has no effect: only controller.type = \"receding_horizon\" reads it");
  s.controller.type = "receding_horizon";
  EXPECT_TRUE(flight_warnings(s).empty());
  s.controller.gains.k110 = 1e5;
  s.controller.planing_compensation = false;
  EXPECT_EQ(flight_warnings(s),
            (std::vector<std::string>{
                "controller.planing_compensation: has no effect: only controller.type = \"feedback_linearizing\" reads it",
                "controller.gains.k110: has no effect: only controller.type = \"feedback_linearizing\" reads it"}));
  // The analysis reads the paper's law whatever the type: no such warnings.
  EXPECT_TRUE(unit_warnings(s, true).empty());
  // A key every type reads, or one at its default, says nothing.
  s = paper_scenario();
  s.controller.type = "receding_horizon";
  s.controller.sample_time = 2e-4;
  EXPECT_TRUE(flight_warnings(s).empty());
  EXPECT_EQ(controller_type_reading("controller.delay_error"), "");
}

TEST(FlightWarnings, TheHertzCheckOnlyWhereTheGainsFly) {
  Scenario s = paper_scenario();
  s.actuator.bandwidth = 30.0;
  EXPECT_EQ(flight_warnings(s), unit_warnings(s, true));
  ASSERT_EQ(flight_warnings(s).size(), 1u);
  // Under receding_horizon the tracking poles of controller.gains are not flown.
  s.controller.type = "receding_horizon";
  EXPECT_TRUE(flight_warnings(s).empty());
  EXPECT_EQ(unit_warnings(s, true).size(), 1u);
  // The delay error is every type's.
  s.controller.delay_error = 20.0;
  ASSERT_EQ(flight_warnings(s).size(), 1u);
  EXPECT_TRUE(flight_warnings(s)[0].starts_with("controller.delay_error: 20 makes"));
  // unit_warnings without the gains flying is flight_warnings' own unit check.
  EXPECT_EQ(unit_warnings(s, false), flight_warnings(s));
}

TEST(FlightWarnings, ADurationBetweenTwoStepsSaysWhereTheRunEnds) {
  Scenario s = paper_scenario();
  s.simulation.duration = 0.2;
  EXPECT_TRUE(flight_warnings(s).empty());  // 2000 steps of 1e-4 s, though 0.2 / 1e-4 rounds
  s.simulation.dt = 0.00015;
  ASSERT_EQ(flight_warnings(s).size(), 1u);
  EXPECT_EQ(flight_warnings(s)[0], "simulation.duration: 0.2 s is not a whole number of steps of simulation.dt = "
                                   "0.00015 s; the run ends at the next step, t = 0.2001 s");
  EXPECT_EQ(s.simulation.total_steps(), 1334u);
  s.simulation.duration = 0.2001;  // 1334 steps, to rounding
  EXPECT_TRUE(s.simulation.duration_is_whole_steps());
  EXPECT_TRUE(flight_warnings(s).empty());
  // Millions of steps: duration / dt is then off a whole number by more than 1e-9 of a step.
  s.simulation.duration = 84.1;
  s.simulation.dt = 1e-5;
  ASSERT_NE(84.1 / 1e-5, 8410000.0);
  EXPECT_TRUE(s.simulation.duration_is_whole_steps());
  EXPECT_EQ(s.simulation.total_steps(), 8410000u);
}

TEST(FlightWarnings, AControllerOfTheUsersGetsTheChecksThatDoNotDependOnTheEngines) {
  Scenario s = paper_scenario();
  s.actuator.bandwidth = 30.0;                  // slow against the paper's gains, which a function need not use
  s.controller.receding_horizon.horizon = 0.2;  // a setting of an engine controller type
  EXPECT_TRUE(custom_controller_warnings(s).empty());
  // The delay a function assumes is its own too: 20 does not make it assume 21 tau.
  s.controller.delay_error = 20.0;
  EXPECT_TRUE(custom_controller_warnings(s).empty());
  EXPECT_TRUE(std::ranges::any_of(flight_warnings(s), [](const std::string& w) {
    return w.starts_with("controller.delay_error: 20 makes");
  }));
  s.simulation.dt = 0.00015;
  ASSERT_EQ(custom_controller_warnings(s).size(), 1u);
  EXPECT_TRUE(custom_controller_warnings(s)[0].starts_with("simulation.duration: 4 s is not a whole number"));
}

TEST(PaperLawFlies, WhenTheTypeThatReadsTheGainsIsFlown) {
  const std::vector<std::string> both = {"receding_horizon", "feedback_linearizing"};
  EXPECT_TRUE(paper_law_flies(both));
  EXPECT_FALSE(paper_law_flies(std::span(both).first(1)));
}

TEST(AnalysisWarnings, AnOverrideTheAnalysisDoesNotRead) {
  Scenario s = paper_scenario();
  for (const char* key : {"maneuver.amplitude", "cavity.noise.seed", "validity.max_pitch", "simulation.duration",
                          "simulation.max_depth_error", "output.decimate", "controller.receding_horizon.horizon"}) {
    EXPECT_EQ(unanalysed_key_warning(s, key),
              fmt::format("{}: has no effect on the analysis: only a run reads it", key));
  }
  for (const char* key : {"vehicle.V", "cavity.Rc", "actuator.bandwidth", "controller.type", "controller.gains.k110",
                          "controller.delay_error", "discrete.T", "analysis.planing_angle", "simulation.dt"}) {
    EXPECT_EQ(unanalysed_key_warning(s, key), std::nullopt) << key;
  }
  // The step is the controller's sample time only while no sample time is set.
  s.controller.sample_time = 2e-4;
  EXPECT_EQ(unanalysed_key_warning(s, "simulation.dt"),
            "simulation.dt: has no effect on the analysis: the controller samples at controller.sample_time, and "
            "only a run reads the step");
  s.actuator.fin.bandwidth = 300.0;
  EXPECT_EQ(unanalysed_key_warning(s, "actuator.bandwidth"), std::nullopt);
  s.actuator.cavitator.bandwidth = 300.0;
  EXPECT_EQ(unanalysed_key_warning(s, "actuator.bandwidth"),
            "actuator.bandwidth: has no effect: actuator.fin.bandwidth and actuator.cavitator.bandwidth are both set");
}

TEST(AnalysisWarnings, UnitWarningsAndOnlyTheKeysTheUserSet) {
  Scenario s = paper_scenario();
  s.controller.delay_error = 20.0;
  // The file's own manoeuvre is expected; only the keys set say anything.
  const std::vector<std::string> none, set = {"maneuver.rise", "controller.gains.k110"};
  ASSERT_EQ(analysis_warnings(s, none).size(), 1u);
  EXPECT_TRUE(analysis_warnings(s, none)[0].starts_with("controller.delay_error: 20 makes"));
  // A file's shared actuator setting that both channels override warns without a --set.
  Scenario shared = paper_scenario();
  shared.actuator.bandwidth = 150.0;
  shared.actuator.fin.bandwidth = 300.0;
  shared.actuator.cavitator.bandwidth = 300.0;
  EXPECT_EQ(analysis_warnings(shared, none),
            std::vector<std::string>{"actuator.bandwidth: has no effect: actuator.fin.bandwidth and "
                                     "actuator.cavitator.bandwidth are both set"});
  const std::vector<std::string> twice = {"maneuver.rise", "maneuver.rise"};
  EXPECT_EQ(analysis_warnings(paper_scenario(), twice).size(), 1u);
  const std::vector<std::string> warnings = analysis_warnings(s, set);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[1], "maneuver.rise: has no effect on the analysis: only a run reads it");
}

TEST(SharedActuatorKeys, EachWarnsForRunsAndAnalysisOnceBothChannelsSetTheirOwn) {
  const std::vector<std::string> none;
  const std::vector<std::string> flown = {"feedback_linearizing"};
  // Each setting with a shared value and the channels' own (rad/s, rad, rad/s).
  const std::vector<std::tuple<std::string, double, double>> settings = {
      {"bandwidth", 150.0, 300.0}, {"max_deflection", 0.3, 0.4}, {"max_rate", 20.0, 30.0}};
  for (const auto& [leaf, shared_value, value] : settings) {
    Scenario s = paper_scenario();
    const std::string shared = "actuator." + leaf;
    set_field(s, shared, shared_value, "test");
    set_field(s, "actuator.fin." + leaf, value, "test");
    EXPECT_EQ(unread_key_warning(s, shared, flown), std::nullopt) << leaf;
    set_field(s, "actuator.cavitator." + leaf, value, "test");
    const std::string expected =
        fmt::format("{}: has no effect: actuator.fin.{} and actuator.cavitator.{} are both set", shared, leaf, leaf);
    EXPECT_EQ(unread_key_warning(s, shared, flown), expected);
    EXPECT_EQ(analysis_warnings(s, none), std::vector<std::string>{expected});
  }
}

}  // namespace
}  // namespace supercav

#include "supercav/scenario.hpp"
#include "supercav/closed_loop.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

#include <string>
#include <vector>

namespace {

using namespace supercav;

const std::filesystem::path source_dir = SUPERCAV_SOURCE_DIR;

void expect_same(const Scenario& a, const Scenario& b) {
  for (const auto& key : scenario_keys()) EXPECT_EQ(get_field(a, key), get_field(b, key)) << key;
}

// The message of the InputError thrown by parsing `text` with `sets`.
std::string error_of(const std::string& text, std::vector<std::string> sets = {}) {
  std::vector<Override> overrides;
  for (const auto& s : sets) overrides.push_back(parse_override(s));
  try {
    parse_scenario(text, "case.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scenario, EmbeddedPaperScenarioIsThePaperFile) {
  const Scenario embedded = paper_scenario();
  const Scenario file = load_scenario(source_dir / "scenarios/paper.toml");
  expect_same(embedded, file);
  EXPECT_EQ(embedded.name, "paper");
  EXPECT_EQ(embedded.maneuver.pitch_alignment, 0.9);
  EXPECT_EQ(embedded.noise.amplitude, 0.1);
  EXPECT_EQ(embedded.noise.bandwidth, 600.0);
  EXPECT_EQ(embedded.noise.seed, 1u);
}

TEST(Scenario, AFileWithoutBaseStartsFromThePaperScenario) {
  expect_same(parse_scenario("", "empty.toml"), paper_scenario());
  const Scenario s = parse_scenario("[cavity.noise]\namplitude = 0.2\n", "s.toml");
  Scenario expected = paper_scenario();
  expected.noise.amplitude = 0.2;
  expect_same(s, expected);
  expect_same(parse_scenario("base = \"paper\"\n", "paper.toml"), paper_scenario());
}

TEST(Scenario, BaseDefaultsGivesTheModelDefaults) {
  const Scenario s = parse_scenario("base = \"defaults\"\n", "empty.toml");
  expect_same(s, Scenario{});
  EXPECT_EQ(s.maneuver.pitch_alignment, 1.0);
  EXPECT_EQ(s.noise.amplitude, 0.0);
  EXPECT_FALSE(s.transom_radius.has_value());
}

TEST(Scenario, BaseFileIsRelativeToTheFileAndChains) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "supercav_scenario_base";
  std::filesystem::create_directories(dir / "sub");
  std::ofstream(dir / "slow.toml") << "base = \"defaults\"\n[actuator]\nbandwidth = 150.0\n";
  std::ofstream(dir / "sub" / "mine.toml") << "base = \"../slow.toml\"\n[maneuver]\namplitude = 10.0\n";
  const Scenario s = load_scenario(dir / "sub" / "mine.toml");
  Scenario expected;
  expected.name = "mine";
  expected.actuator.bandwidth = 150.0;
  expected.maneuver.amplitude = 10.0;
  expect_same(s, expected);
  EXPECT_EQ(s.name, "mine");
  std::filesystem::remove_all(dir);
}

TEST(Scenario, TheNameKeyNamesTheRunAndTheResolvedFileKeepsIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "supercav_scenario_name";
  std::filesystem::create_directories(dir / "out");
  std::ofstream(dir / "slow.toml") << "name = \"slow run\"\n[actuator]\nbandwidth = 150.0\n";
  std::ofstream(dir / "mine.toml") << "base = \"slow.toml\"\n";
  EXPECT_EQ(load_scenario(dir / "slow.toml").name, "slow run");
  EXPECT_EQ(load_scenario(dir / "mine.toml").name, "mine");  // a file's own name wins over its base's
  // A run folder's scenario.toml runs again under the run's name, not "scenario".
  const Scenario slow = load_scenario(dir / "slow.toml");
  std::ofstream(dir / "out" / "scenario.toml") << to_toml(slow);
  const Scenario again = load_scenario(dir / "out" / "scenario.toml");
  EXPECT_EQ(again.name, "slow run");
  EXPECT_EQ(to_toml(again), to_toml(slow));
  // A dict or the command line alone keeps the base's name unless it names the run.
  EXPECT_EQ(parse_scenario("[maneuver]\namplitude = 15.0\n", "dict").name, "paper");
  EXPECT_EQ(parse_scenario("name = \"fifteen\"\n[maneuver]\namplitude = 15.0\n", "dict").name, "fifteen");
  EXPECT_EQ(error_of("name = \"a/b\"\n"),
            "case.toml: name: expected the run's name as a string: not empty, no '/' or control character, not "
            "\".\" or \"..\"");
  EXPECT_EQ(error_of("name = 3\n"), error_of("name = \"..\"\n"));
  EXPECT_EQ(error_of("name = \"\"\n"), error_of("name = \"..\"\n"));
  // Control characters would break the resolved file's header line: refused, C1 too.
  for (const std::string_view bad : {"a\\nb", "a\\u0001b", "a\\u007fb", "a\\u0085b"}) {
    EXPECT_EQ(error_of(fmt::format("name = \"{}\"\n", bad)), error_of("name = \"..\"\n")) << bad;
  }
  std::filesystem::remove_all(dir);
}

TEST(Scenario, ANameWithQuotesAndUnicodeRoundTripsThroughTheResolvedFile) {
  for (const std::string_view name : {"Bob's \"run\"", "back\\slash", "caf\u00e9 \u00a0 \u2713 \U0001F680"}) {
    Scenario s = paper_scenario();
    s.name = std::string(name);
    const std::string resolved = to_toml(s);
    EXPECT_NE(resolved.find("\nname = \""), std::string::npos);
    EXPECT_EQ(parse_scenario(resolved, "scenario.toml").name, s.name) << resolved.substr(0, 80);
  }
  // "." (from a file called "..toml") is no name a key could give: left out, so the file still reads back.
  Scenario dot = paper_scenario();
  dot.name = ".";
  EXPECT_EQ(to_toml(dot).find("\nname = "), std::string::npos);
  EXPECT_EQ(parse_scenario(to_toml(dot), "scenario.toml").name, "paper");
  // Nor is a file's name that is not UTF-8 (names are bytes, TOML files UTF-8):
  // the header shows it with U+FFFD and the file reads back.
  Scenario bytes = paper_scenario();
  bytes.name = "bad\xffname";
  const std::string resolved = to_toml(bytes);
  EXPECT_TRUE(resolved.starts_with("# supercav scenario \"bad\xEF\xBF\xBDname\", fully resolved\n")) << resolved;
  EXPECT_EQ(resolved.find("\nname = "), std::string::npos);
  EXPECT_EQ(parse_scenario(resolved, "scenario.toml").name, "paper");
}

TEST(Scenario, AWholeNumberGivenAsAFloatWhereAnIntegerBelongs) {
  EXPECT_EQ(error_of("", {"output.decimate=7.0"}), "--set: output.decimate: expected an integer, got 7.0");
}

TEST(Scenario, PaperCaseFilesDifferFromThePaperOnlyWhereNamed) {
  const Scenario paper = paper_scenario();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no_noise", "cavity.noise.amplitude"},  {"high_noise", "cavity.noise.amplitude"},
      {"slow_noise", "cavity.noise.bandwidth"}, {"amplitude_15", "maneuver.amplitude"},
      {"amplitude_18", "maneuver.amplitude"},   {"amplitude_20", "maneuver.amplitude"}};
  for (const auto& [name, changed] : cases) {
    const Scenario s = load_scenario(source_dir / "scenarios" / (name + ".toml"));
    EXPECT_EQ(s.name, name);
    for (const auto& key : scenario_keys()) {
      if (key == changed) EXPECT_NE(get_field(s, key), get_field(paper, key)) << name;
      else EXPECT_EQ(get_field(s, key), get_field(paper, key)) << name << " " << key;
    }
  }
}

TEST(Scenario, ResolvedTomlReadsBackAsTheSameScenario) {
  Scenario s = paper_scenario();
  s.transom_radius = 0.085;
  s.actuator.max_deflection = 0.4;
  s.controller.sample_time = 2e-4;
  s.controller.planing_compensation = false;
  s.noise.seed = 123456789012345ull;
  s.maneuver.amplitude = 1.0 / 3.0;
  s.actuator.max_rate = 10.0;
  s.actuator.cavitator.bandwidth = 150.0;
  s.simulation.max_depth_error = 20.0;
  expect_same(parse_scenario(to_toml(s), "resolved.toml"), s);
  expect_same(parse_scenario(to_toml(paper_scenario()), "resolved.toml"), paper_scenario());
}

TEST(Scenario, PerChannelActuatorTablesOverrideTheSharedSettings) {
  const Scenario s = parse_scenario(
      "[actuator]\nbandwidth = 150\nmax_deflection = 0.26\n[actuator.fin]\nmax_rate = 10\n"
      "[actuator.cavitator]\nbandwidth = 90\nmax_deflection = 0.1\n",
      "case.toml");
  const ActuatorParams a = actuator_params(s.actuator);
  EXPECT_EQ(a.fin.bandwidth, 150.0);
  EXPECT_EQ(a.fin.max_deflection, 0.26);
  EXPECT_EQ(a.fin.max_rate, 10.0);
  EXPECT_EQ(a.cavitator.bandwidth, 90.0);
  EXPECT_EQ(a.cavitator.max_deflection, 0.1);
  EXPECT_FALSE(a.cavitator.max_rate);
  EXPECT_EQ(error_of("[actuator.fin]\nmax_rate = 0\n"), "case.toml: actuator.fin.max_rate: must be > 0, got 0");
  EXPECT_EQ(error_of("", {"actuator.max_rate=-1"}), "--set: actuator.max_rate: must be > 0, got -1");
}

TEST(Scenario, ControllerTypeIsANameInFilesAndOnTheCommandLine) {
  EXPECT_EQ(parse_scenario("[controller]\ntype = \"feedback_linearizing\"\n", "case.toml").controller.type,
            "feedback_linearizing");
  const std::vector<Override> bare = {parse_override("controller.type=feedback_linearizing")};
  EXPECT_EQ(parse_scenario("", "case.toml", bare).controller.type, "feedback_linearizing");
  EXPECT_NE(to_toml(paper_scenario()).find("type = \"feedback_linearizing\""), std::string::npos);
}

TEST(Scenario, OverridesApplyInOrderAndAcceptIntegersForNumbers) {
  const std::vector<Override> sets = {parse_override("maneuver.amplitude=15"),
                                      parse_override("controller.planing_compensation=false"),
                                      parse_override("cavity.Rc=0.08"), parse_override("maneuver.amplitude=18.5")};
  const Scenario s = load_scenario(std::nullopt, sets);
  EXPECT_EQ(s.maneuver.amplitude, 18.5);
  EXPECT_FALSE(s.controller.planing_compensation);
  EXPECT_EQ(s.transom_radius, 0.08);
  EXPECT_EQ(s.name, "paper");
}

TEST(Scenario, ControllerSampleTimeDefaultsToTheStep) {
  Scenario s = paper_scenario();
  EXPECT_EQ(controller_sample_time(s), 1e-4);
  s.controller.sample_time = 5e-4;
  EXPECT_EQ(controller_sample_time(s), 5e-4);
}

TEST(BadInput, MalformedTomlNamesTheLine) {
  EXPECT_EQ(error_of("[vehicle]\nV = 75\nL = = 2\n").substr(0, 18), "case.toml: line 3:");
  // A key or table given twice is named as the file spells it.
  EXPECT_EQ(error_of("[vehicle]\n  V = 75\n  V=76 # again\n"),
            "case.toml: line 3: V is given a second time; a key or table may appear only once");
  EXPECT_EQ(error_of("[vehicle]\nV = 75\n\n[vehicle] # again\n"),
            "case.toml: line 4: [vehicle] is given a second time; a key or table may appear only once");
  // Where the line cannot name it (an inline table, a quote cut short) or the clash is of kinds, toml++ does.
  EXPECT_EQ(error_of("[actuator]\nbandwidth = { a = 1, a = 2 }\n"),
            "case.toml: line 2: Error while parsing key-value pair: cannot redefine existing integer 'a'");
  EXPECT_EQ(error_of("[vehicle]\nV = 1\nV.x = 2\n"),
            "case.toml: line 3: Error while parsing key-value pair: cannot redefine existing integer as dotted "
            "key-value pair");
  EXPECT_TRUE(error_of("\"a=b\" = 1\n\"a=b\" = 2\n").starts_with("case.toml: line 2: Error while parsing key-value pair"));
}

TEST(BadInput, UnknownKeysInTheFileAndInSet) {
  EXPECT_EQ(error_of("[vehicle]\nspeed = 75\n"), "case.toml: vehicle.speed: unknown key; `supercav keys` lists every key");
  EXPECT_EQ(error_of("[vehicles]\nV = 75\n"), "case.toml: vehicles.V: unknown key; did you mean vehicle.V?");
  EXPECT_EQ(error_of("", {"vehicle.speed=75"}), "--set: vehicle.speed: unknown key; `supercav keys` lists every key");
}

// A misspelt table with no keys under it used to pass unseen; a known one is harmless.
TEST(BadInput, EmptyTablesMustBeKnown) {
  EXPECT_EQ(error_of("[actuators]\n"), "case.toml: actuators: unknown table; did you mean [actuator]?");
  EXPECT_EQ(error_of("[cavity.nosie]\n"), "case.toml: cavity.nosie: unknown table; did you mean [cavity.noise]?");
  EXPECT_EQ(error_of("[vehicle]\n[actuator]\nbandwidth = 150.0\n"), "no error");
}

TEST(BadInput, WrongTypes) {
  EXPECT_EQ(error_of("[vehicle]\nV = \"fast\"\n"), "case.toml: vehicle.V: expected a number, got \"fast\"");
  EXPECT_EQ(error_of("[vehicle]\nV = true\n"), "case.toml: vehicle.V: expected a number, got true");
  EXPECT_EQ(error_of("[controller]\nplaning_compensation = 1\n"),
            "case.toml: controller.planing_compensation: expected true or false, got 1");
  EXPECT_EQ(error_of("[output]\ndecimate = 2.5\n"), "case.toml: output.decimate: expected an integer, got 2.5");
  EXPECT_EQ(error_of("[cavity.noise]\nseed = -1\n"), "case.toml: cavity.noise.seed: must be >= 0, got -1");
  EXPECT_EQ(error_of("", {"vehicle.V=fast"}), "--set: vehicle.V: expected a number, got \"fast\"");
  // A number with a unit the scenario does not take says what to give, in the key's unit.
  const std::pair<std::string, std::string> unit_hints[] = {
      {"controller.delay_error=20%",
       "--set: controller.delay_error: '20%' is not a number, boolean or name: give the number alone, without "
       "a unit (20% would be 0.2)"},
      {"actuator.max_deflection=15deg",
       "--set: actuator.max_deflection: '15deg' is not a number, boolean or name: give the number alone, in "
       "rad (15deg would be 0.2618)"},
      {"actuator.max_deflection=0.3 rad",
       "--set: actuator.max_deflection: '0.3 rad' is not a number, boolean or name: give the number alone, in "
       "rad"},
      {"maneuver.amplitude=15deg",
       "--set: maneuver.amplitude: '15deg' is not a number, boolean or name: give the number alone, in m"},
      {"actuator.bandwidth=30Hz",
       "--set: actuator.bandwidth: '30Hz' is not a number, boolean or name: give the number alone, in rad/s "
       "(30Hz would be 188.5)"},
      {"actuator.bandwidth=200 rad/s",
       "--set: actuator.bandwidth: '200 rad/s' is not a number, boolean or name: give the number alone, in "
       "rad/s"},
      {"simulation.dt=0.1ms",
       "--set: simulation.dt: '0.1ms' is not a number, boolean or name: give the number alone, in s (0.1ms "
       "would be 0.0001)"},
      {"maneuver.amplitude=150cm",
       "--set: maneuver.amplitude: '150cm' is not a number, boolean or name: give the number alone, in m "
       "(150cm would be 1.5)"},
  };
  for (const auto& [set, expected] : unit_hints) EXPECT_EQ(error_of("", {set}), expected) << set;
  // Quoted, as a file or a Python string gives it, the same hint.
  EXPECT_EQ(error_of("[actuator]\nbandwidth = \"30Hz\"\n"),
            "case.toml: actuator.bandwidth: expected a number, got \"30Hz\": give the number alone, in rad/s (30Hz "
            "would be 188.5)");
  EXPECT_EQ(error_of("", {"controller.delay_error=\"20 %\""}),
            "--set: controller.delay_error: expected a number, got \"20 %\": give the number alone, without a unit "
            "(20 % would be 0.2)");
  EXPECT_EQ(error_of("", {"vehicle.V=fast%"}), "--set: vehicle.V: 'fast%' is not a number, boolean or name");
  EXPECT_EQ(error_of("", {"vehicle.V=nan%"}), "--set: vehicle.V: 'nan%' is not a number, boolean or name");
  // An optional key's "unset", as `supercav keys` shows it, says why it cannot be given; other text does not.
  EXPECT_EQ(error_of("", {"actuator.max_deflection=unset"}),
            "--set: actuator.max_deflection: expected a number, got \"unset\": leave the key out to keep it "
            "unset; one that a file or its base sets cannot be unset, so start from a base that leaves it unset");
  EXPECT_EQ(error_of("", {"controller.sample_time=abc"}),
            "--set: controller.sample_time: expected a number, got \"abc\"");
  EXPECT_EQ(error_of("", {"vehicle.V=[1]"}), "--set: vehicle.V: expected a number, boolean or name, got an array");
  EXPECT_EQ(error_of("", {"vehicle.V=1 2"}), "--set: vehicle.V: '1 2' is not a number, boolean or name");
  EXPECT_EQ(error_of("", {"cavity.noise.seed=9223372036854775808"}),
            "--set: cavity.noise.seed: 9223372036854775808 is outside the 64-bit integer range [-2^63, 2^63 - 1]");
  EXPECT_EQ(error_of("", {"vehicle.V=007"}), "--set: vehicle.V: '007' is not a number, boolean or name");
  EXPECT_EQ(error_of("[controller]\ntype = 3\n"), "case.toml: controller.type: expected a name, got 3");
  EXPECT_EQ(error_of("", {"controller.type=pid"}),
            "--set: controller.type: unknown controller type 'pid' (expected one of: feedback_linearizing, receding_horizon)");
}

TEST(BadInput, ARecedingHorizonLawWithoutTerminalCostIsRefusedBeforeItRuns) {
  const std::string receding = "[controller]\ntype = \"receding_horizon\"\n";
  EXPECT_EQ(error_of(receding), "no error");
  const std::string refused = error_of(receding + "[controller.receding_horizon]\nprediction_step = 0.02\n");
  EXPECT_TRUE(refused.starts_with("case.toml: controller.receding_horizon.prediction_step: gives a terminal cost whose "
                                  "Riccati equation has no stabilising solution"))
      << refused;
  EXPECT_TRUE(error_of(receding, {"controller.receding_horizon.rate_weight=1e9"})
                  .starts_with("--set: controller.receding_horizon.rate_weight: conflicts with"));
  EXPECT_EQ(error_of(receding, {"controller.receding_horizon.solve_interval=0.2"}),
            "--set: controller.receding_horizon.solve_interval: must not exceed the horizon flown, 0.12 s (the "
            "horizon in whole prediction steps), past which the plan has no moves, got 0.2");
  // 0.1 s of horizon flies 33 steps of 3 ms, 0.099 s.
  EXPECT_TRUE(error_of(receding, {"controller.receding_horizon.horizon=0.1",
                                  "controller.receding_horizon.solve_interval=0.1"})
                  .starts_with("--set: controller.receding_horizon.solve_interval: must not exceed the horizon flown, "
                               "0.099"));
  // The prediction model is the vehicle's: a vehicle key the user set is the one named.
  EXPECT_TRUE(error_of(receding, {"vehicle.V=300"}).starts_with("--set: vehicle.V: conflicts with"));
  // The check is the controller's own construction: what it refuses cannot be built.
  Scenario s = paper_scenario();
  s.controller.type = "receding_horizon";
  EXPECT_FALSE(find_problem(s));
  EXPECT_NO_THROW(ClosedLoop{s});
  s.controller.receding_horizon.prediction_step = 0.02;
  ASSERT_TRUE(find_problem(s));
  EXPECT_THROW(ClosedLoop{s}, std::invalid_argument);
}

TEST(BadInput, NonFiniteNumbersAnywhere) {
  EXPECT_EQ(error_of("[vehicle]\ng = nan\n"), "case.toml: vehicle.g: must be finite, got nan");
  EXPECT_EQ(error_of("[maneuver]\namplitude = inf\n"), "case.toml: maneuver.amplitude: must be finite, got inf");
  EXPECT_EQ(error_of("", {"controller.gains.k110=-inf"}), "--set: controller.gains.k110: must be finite, got -inf");
}

TEST(BadInput, NonPositiveQuantities) {
  for (const std::string key : {"vehicle.V", "vehicle.L", "vehicle.R", "vehicle.Rn", "vehicle.m", "vehicle.sigma",
                                "simulation.duration", "simulation.dt", "actuator.bandwidth",
                                "cavity.noise.bandwidth"}) {
    for (const std::string value : {"0", "-1.5"}) {
      const std::string msg = error_of("", {key + "=" + value});
      EXPECT_EQ(msg.rfind("--set: " + key + ": must be > 0, got ", 0), 0u) << msg;
    }
  }
}

TEST(BadInput, ValidationNamesTheFileWhenTheValueCameFromIt) {
  EXPECT_EQ(error_of("[vehicle]\nV = -75\n"), "case.toml: vehicle.V: must be > 0, got -75");
}

TEST(BadInput, CavityMustBeWiderThanTheBody) {
  EXPECT_EQ(error_of("[cavity]\nRc = 0.05\n"),
            "case.toml: cavity.Rc: Rc = 0.05 m must exceed the body radius R = 0.0508 m");
  // The derived radius fails because of the key the user changed: name that key.
  EXPECT_EQ(error_of("", {"vehicle.R=0.1"}).rfind("--set: vehicle.R: conflicts with cavity.Rc: the derived Rc = ", 0),
            0u);
  EXPECT_EQ(error_of("[vehicle]\nR = 0.1\n").rfind("case.toml: vehicle.R: conflicts with cavity.Rc: ", 0), 0u);
}

TEST(BadInput, CavityProfileMustReachTheTransom) {
  // sigma = 0.05 closes the cavity before the transom; sigma = 0.3 makes K < 0.
  for (const std::string sigma : {"0.05", "0.3", "0.7"}) {
    EXPECT_EQ(error_of("", {"vehicle.sigma=" + sigma})
                  .rfind("--set: vehicle.sigma: conflicts with cavity.Rc: the cavity profile does not reach the "
                         "transom (sigma = " + sigma, 0),
              0u)
        << sigma;
  }
  // A given radius does not need the profile.
  EXPECT_EQ(error_of("", {"vehicle.sigma=0.3", "cavity.Rc=0.09"}), "no error");
}

TEST(BadInput, CombinedChecksNameTheKeyThatWasSet) {
  EXPECT_EQ(error_of("", {"vehicle.V=1e8"}),
            "--set: vehicle.V: conflicts with simulation.dt: must not exceed the cavity delay tau = L/V = 1.8e-08 s, "
            "got 0.0001");
  EXPECT_EQ(error_of("[simulation]\ndt = 0.03\n", {"vehicle.V=70"}).substr(0, 40),
            "--set: vehicle.V: conflicts with simulat");
  EXPECT_EQ(error_of("", {"simulation.dt=2e-4"}),
            "no error");  // sample_time unset follows dt
}

TEST(BadInput, SizesThatWouldExhaustMemoryAreRefused) {
  EXPECT_EQ(error_of("", {"simulation.dt=1e-9"}),
            "--set: simulation.dt: gives 4e+09 steps over simulation.duration = 4 s; at most 1e+08 are allowed");
  EXPECT_EQ(error_of("", {"controller.delay_error=1e7"}),
            "--set: controller.delay_error: gives an assumed delay of 240000.024 s, more than 1e+08 controller "
            "samples to remember");
}

TEST(BadInput, RiseShorterThanAStep) {
  EXPECT_EQ(error_of("", {"maneuver.rise=1e-110"}),
            "--set: maneuver.rise: must be at least one step (simulation.dt = 0.0001 s), got 1e-110");
}

TEST(BadInput, DurationShorterThanAStep) {
  EXPECT_EQ(error_of("", {"simulation.duration=1e-5"}),
            "--set: simulation.duration: must be at least one step (simulation.dt = 0.0001 s), got 1e-05");
  EXPECT_EQ(error_of("", {"simulation.duration=1e-4"}), "no error");
}

TEST(BadInput, UndecoupledVehicleCannotBeFlown) {
  const std::string consequence =
      "the decoupling matrix M^-1 B_wq singular, so the inversion controller is undefined";
  Scenario s = paper_scenario();
  s.vehicle.m = 1e-300;  // the decoupling matrix underflows; m = 2 alone restores it
  try {
    simulate(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "vehicle.m");
    EXPECT_EQ(e.reason(), "1e-300 makes " + consequence);
  }
  s.vehicle.n = 1e-300;  // fins without effect too: neither default alone restores it
  try {
    simulate(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "vehicle.m");
    EXPECT_EQ(e.reason(), "vehicle.m = 1e-300, vehicle.n = 1e-300 together make " + consequence);
  }
}

TEST(BadInput, UndecoupledVehicleIsRefusedWhereTheValueWasSetWhenItIsToBeFlown) {
  const std::vector<Override> fins_without_effect = {parse_override("vehicle.n=1e-12")};
  try {
    parse_scenario("", "case.toml", fins_without_effect, {}, ScenarioUse::flown);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--set");
    EXPECT_EQ(e.key(), "vehicle.n");
  }
  try {
    parse_scenario("[vehicle]\nn = 1e-12\n", "case.toml", {}, {}, ScenarioUse::flown);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "case.toml");
    EXPECT_EQ(e.key(), "vehicle.n");
  }
  // The analysis describes such a vehicle, and a base may hold it for a layer above to mend.
  EXPECT_EQ(parse_scenario("", "case.toml", fins_without_effect).vehicle.n, 1e-12);
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "supercav_undecoupled_base";
  std::filesystem::create_directories(folder);
  std::ofstream(folder / "fins.toml") << "[vehicle]\nn = 1e-12\n";
  EXPECT_EQ(parse_scenario("base = \"fins.toml\"\n[vehicle]\nn = 0.5\n", "case.toml", {}, folder, ScenarioUse::flown)
                .vehicle.n,
            0.5);
  std::filesystem::remove_all(folder);
}

TEST(BadInput, AVehicleWhoseLinearModelOverflowsIsRefusedWhereTheValueWasSet) {
  const std::string consequence =
      "makes the vehicle's linear model not finite (A, B, gravity or planing terms)";
  EXPECT_EQ(error_of("", {"vehicle.m=1e300"}), "--set: vehicle.m: 1e+300 " + consequence);
  EXPECT_EQ(error_of("[vehicle]\nm = 1e300\n"), "case.toml: vehicle.m: 1e+300 " + consequence);
  EXPECT_EQ(error_of("[vehicle]\nm = 1e150\n"), "no error");
}

TEST(BadInput, StepLongerThanTheCavityDelay) {
  EXPECT_EQ(error_of("[simulation]\ndt = 0.03\n"),
            "case.toml: simulation.dt: must not exceed the cavity delay tau = L/V = 0.024 s, got 0.03");
}

TEST(BadInput, SampleTimeMustBeAMultipleOfTheStep) {
  EXPECT_EQ(error_of("", {"controller.sample_time=1.5e-4"}),
            "--set: controller.sample_time: must be a positive multiple of simulation.dt = 0.0001, got 0.00015");
  EXPECT_EQ(error_of("", {"controller.sample_time=5e-5"}).substr(0, 30), "--set: controller.sample_time:");
  EXPECT_EQ(error_of("", {"controller.sample_time=3e-4"}), "no error");
}

TEST(Scenario, SpacesAroundAnOverridesKeyAndValueAreNotPartOfThem) {
  const Override o = parse_override(" vehicle.m = 2.5\t");
  EXPECT_EQ(o.key, "vehicle.m");
  EXPECT_EQ(o.value, "2.5");
  EXPECT_EQ(error_of("", {"maneuver.amplitude = 12"}), "no error");
  try {
    parse_override(" = 12");
    FAIL() << "an override without a key was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--set:  = 12: expected key.path=value");
  }
}

TEST(Scenario, AByteOrderMarkBeforeTheTextIsSkipped) {
  EXPECT_EQ(error_of("\xEF\xBB\xBF[maneuver]\namplitude = 12.0\n"), "no error");
  // Anywhere else it is a character outside a string, as before.
  EXPECT_NE(error_of("[maneuver]\n\xEF\xBB\xBF" "amplitude = 12.0\n"), "no error");
}

TEST(BadInput, AMissingBaseIsAnErrorOfTheFileThatNamesIt) {
  EXPECT_EQ(error_of("base = \"Paper\"\n"),
            "case.toml: base: Paper: cannot be opened for reading: No such file or directory; did you mean \"paper\"?");
  EXPECT_EQ(error_of("base = \"no_such.toml\"\n"),
            "case.toml: base: no_such.toml: cannot be opened for reading: No such file or directory");
  // The built-in bases misspelt, or named as files that are not there.
  EXPECT_EQ(error_of("base = \"default\"\n"),
            "case.toml: base: default: cannot be opened for reading: No such file or directory; did you mean "
            "\"defaults\"?");
  EXPECT_EQ(error_of("base = \"paper.toml\"\n"),
            "case.toml: base: paper.toml: cannot be opened for reading: No such file or directory; did you mean "
            "\"paper\"?");
}

TEST(BadInput, AFileNamedWithoutItsExtensionIsSuggestedWithIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "supercav_extension_hint";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "mine.toml") << "[maneuver]\namplitude = 12.0\n";
  try {
    load_scenario(dir / "mine");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "mine").string() + ": file: cannot be opened for reading: No such file "
                                                               "or directory; did you mean " +
                                         (dir / "mine.toml").string() + "?");
  }
  EXPECT_EQ(load_scenario(dir / "mine.toml").maneuver.amplitude, 12.0);
  std::filesystem::remove_all(dir);
}

TEST(BadInput, OverrideWithoutEquals) {
  try {
    parse_override("vehicle.V");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--set: vehicle.V: expected key.path=value");
  }
}

TEST(BadInput, MissingFile) {
  try {
    load_scenario(std::filesystem::path("no/such/file.toml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "no/such/file.toml: file: cannot be opened for reading: No such file or directory");
  }
}

TEST(BadInput, OtherRanges) {
  EXPECT_EQ(error_of("", {"controller.delay_error=-1"}),
            "--set: controller.delay_error: must be > -1 (the assumed delay must stay positive), got -1");
  EXPECT_EQ(error_of("", {"controller.delay_error=-20"}),
            "--set: controller.delay_error: must be > -1 (the assumed delay must stay positive), got -20; the error "
            "is a fraction, not a percentage: -20 % would be -0.2");
  EXPECT_EQ(error_of("", {"cavity.noise.amplitude=1"}),
            "--set: cavity.noise.amplitude: must be < 1 so that the gap stays open, got 1");
  EXPECT_EQ(error_of("", {"output.decimate=0"}), "--set: output.decimate: must be >= 1, got 0");
  EXPECT_EQ(error_of("", {"actuator.max_deflection=0"}), "--set: actuator.max_deflection: must be > 0, got 0");
  EXPECT_EQ(error_of("", {"discrete.T=0"}), "--set: discrete.T: must be > 0, got 0");
}

// ---- hostile text: refused before toml++ builds anything ------------------------------

std::string deep_dotted_key(int levels) {
  std::string key = "a";
  for (int i = 0; i < levels; ++i) key += ".a";
  return key;
}

TEST(HostileText, DeepDottedKeysAreRefusedBeforeParsing) {
  // python3 -c "print('a'+'.a'*50000+' = 1')": once a stack overflow.
  EXPECT_EQ(error_of(deep_dotted_key(50000) + " = 1\n"), "case.toml: line 1: nested more than 32 levels deep");
  EXPECT_EQ(error_of("[" + deep_dotted_key(40) + "]\n"), "case.toml: line 1: nested more than 32 levels deep");
  EXPECT_EQ(error_of("x = " + std::string(50000, '[') + std::string(50000, ']') + "\n"),
            "case.toml: line 1: nested more than 32 levels deep");
  EXPECT_EQ(error_of("x = {a = {b = " + std::string(40, '{') + "\n"),
            "case.toml: line 1: nested more than 32 levels deep");
  EXPECT_EQ(error_of("", {"vehicle.m={" + deep_dotted_key(50000) + "=1}"}),
            "--set: vehicle.m: '{a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a...' is not a number, boolean or name");
}

TEST(HostileText, NestingWithinTheLimitStillParses) {
  // Dots inside strings, comments and numbers are not nesting.
  const std::string quoted = "\"" + deep_dotted_key(40) + "\"";
  EXPECT_TRUE(error_of(quoted + " = 1\n").starts_with("case.toml: " + deep_dotted_key(40) + ": unknown key"));
  EXPECT_EQ(error_of("[vehicle]\nm = 2.5 # " + deep_dotted_key(40) + "\nx = [" + std::string(40, '1') +
                     ".5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 8.5, 9.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 8.5, 9.5, 1.5, "
                     "2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 8.5, 9.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5]\n"),
            "case.toml: vehicle.x: expected a number, boolean or name, got an array");
  EXPECT_TRUE(error_of("a = '''\n" + deep_dotted_key(50) + "\n'''\n").starts_with("case.toml: a: unknown key"));
  EXPECT_TRUE(error_of("a = \"\"\"\n\\\n" + deep_dotted_key(50) + "\"\"\"\n").starts_with("case.toml: a: unknown key"));
  EXPECT_TRUE(error_of(deep_dotted_key(30) + " = 1\n").starts_with("case.toml: " + deep_dotted_key(30) + ": unknown key"));
}

TEST(HostileText, CharactersToml33MishandlesAreRefused) {
  // "[#" asserts and U+00A1-U+0499 outside strings reach __builtin_unreachable in toml++ 3.3.
  EXPECT_EQ(error_of("[#\n"), "case.toml: line 1: a comment inside a table header, which supercav does not accept");
  EXPECT_EQ(error_of("[[#]]\n"), "case.toml: line 1: a comment inside a table header, which supercav does not accept");
  // A header must start with a key: found by make fuzz, an assertion in toml++ 3.3's parse_key.
  for (const char* text : {"[\n", "[ \n", "[[\n", "[=]\n", "[,]\n", "[{]\n", "[.a]\n", "[\r\n"}) {
    EXPECT_EQ(error_of(text), "case.toml: line 1: a table header that does not start with a key, which supercav does not accept")
        << text;
  }
  EXPECT_EQ(error_of("[vehicle]\nm = 2\n[\n\n[output]\n"),
            "case.toml: line 3: a table header that does not start with a key, which supercav does not accept");
  EXPECT_EQ(error_of("[ \"vehicle\" ]\nm = 2.5\n[-a]\nb = 1\n"), "case.toml: -a.b: unknown key; `supercav keys` lists every key");
  for (const char* text : {"\u00a1 = 1\n", "a = 1\n\u0499\n", "[vehicle]\nm\u0400 = 2\n"}) {
    EXPECT_NE(error_of(text).find("a non-ASCII character outside a string or comment, which supercav does not accept"),
              std::string::npos)
        << error_of(text);
  }
  EXPECT_EQ(error_of("a = 1\n\u0499\n"),
            "case.toml: line 2: a non-ASCII character outside a string or comment, which supercav does not accept");
  // A quote right after a bare value opens no string for toml++'s value scan (found by make fuzz).
  for (const char* text : {"a = 0x7\"\u0220\"\n", "a = -inf'x\u00a1'\n", "a = 1.\"\u0499\"\n", "a = \"b\"\"\u00e9\"\n",
                           "\".m\"= 28.\".m\"=\"\u018a\\tun 28.0"}) {
    EXPECT_EQ(error_of(text),
              "case.toml: line 1: a non-ASCII character outside a string or comment, which supercav does not accept")
        << text;
  }
  // After a backslash, toml++ 3.3 asks whether the next character is Unicode whitespace (found by make fuzz).
  for (const char* text : {"a = \"\"\"0\\\ufe7f\"\"\"\n", "a = \"\"\"x \\\n\n  \u00e9\"\"\"\n", "a = \"x\\ \u0220\"\n"}) {
    EXPECT_EQ(error_of(text),
              "case.toml: line 1: a non-ASCII character after a backslash in a string, which supercav does not accept")
        << text;
  }
  EXPECT_TRUE(error_of("a = \"x\\\\\u00e9\"\n").starts_with("case.toml: a: "));  // an escaped backslash, then text
  // Inside strings and comments any UTF-8 is fine.
  EXPECT_TRUE(error_of("a = [\"\u00e9\",\"\u0220\", '\u00fc']\nb = {c=\"\u00e9\"}\n\"\u00e9\".\"\u00fc\" = 1\n")
                  .starts_with("case.toml: a: "));
  EXPECT_TRUE(error_of("# \u00a1 \u0499\n\"\u00a1\" = 1\n").starts_with("case.toml: \u00a1: unknown key"));
}

TEST(HostileText, OneKeyOnceWhicheverSpelling) {
  EXPECT_EQ(error_of("\"vehicle.m\" = 2.0\n[vehicle]\nm = 3.0\n"),
            "case.toml: vehicle.m: is given twice (a quoted and a dotted spelling name the same key)");
}

TEST(HostileText, ASetValueIsOneLineAndOneValue) {
  // --set $'vehicle.m=2\nvehicle.V=3' once set m and dropped V silently.
  EXPECT_EQ(error_of("", {"vehicle.m=2\nvehicle.V=3"}),
            "--set: vehicle.m: the value must be one line (it holds a line break)");
  EXPECT_EQ(error_of("", {"vehicle.m=2 # a comment"}), "no error");
}

TEST(HostileText, ValueKindsAreNamedInGoodGrammar) {
  EXPECT_EQ(error_of("", {"vehicle.m={ value = 2 }"}), "--set: vehicle.m: expected a number, boolean or name, got a table");
  EXPECT_EQ(error_of("[vehicle]\nm = [2]\n"), "case.toml: vehicle.m: expected a number, boolean or name, got an array");
  EXPECT_EQ(error_of("[vehicle]\nm = 1979-05-27\n"),
            "case.toml: vehicle.m: expected a number, boolean or name, got a date or time");
  EXPECT_EQ(error_of("[vehicle]\nm = {}\n"), "case.toml: vehicle.m: expected a number, boolean or name, got a table");
}

}  // namespace

#include "supercav/boundary.hpp"
#include "supercav/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using namespace supercav;

// A synthetic criterion with a known boundary: stable on one side of `edge`.
struct Threshold {
  double edge;
  bool stable_below;
  int calls = 0;
  BoundaryEvaluation operator()(double value) {
    ++calls;
    const bool stable = stable_below ? value < edge : value >= edge;
    return {value, stable, stable ? 1.0 : 0.0, {}};
  }
};

BoundaryResult bisect(Threshold& criterion, double from, double to, double tolerance) {
  return bisect_boundary(from, to, tolerance, std::ref(criterion), "test", "x");
}

std::string message_of(Threshold criterion, double from, double to, double tolerance) {
  try {
    bisect(criterion, from, to, tolerance);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Bisection, FindsAKnownBoundary) {
  Threshold criterion{0.3721, true};
  const BoundaryResult result = bisect(criterion, 0.0, 1.0, 1e-6);
  EXPECT_NEAR(result.boundary, 0.3721, 1e-6);
  EXPECT_LT(result.stable, 0.3721);
  EXPECT_GE(result.unstable, 0.3721);
  EXPECT_LE(std::abs(result.unstable - result.stable), 1e-6);
  // Both ends, then one halving per bit of 1 / tolerance.
  EXPECT_EQ(criterion.calls, 2 + static_cast<int>(std::ceil(std::log2(1.0 / 1e-6))));
  ASSERT_EQ(result.evaluations.size(), static_cast<std::size_t>(criterion.calls));
  EXPECT_EQ(result.evaluations[0].value, 0.0);
  EXPECT_EQ(result.evaluations[1].value, 1.0);
  EXPECT_EQ(result.evaluations[2].value, 0.5);
}

TEST(Bisection, WorksWithTheStableEndLast) {
  // A slowest-actuator search: stable above the edge, bracket given high to low.
  Threshold criterion{143.25, false};
  const BoundaryResult result = bisect(criterion, 300.0, 20.0, 0.01);
  EXPECT_NEAR(result.boundary, 143.25, 0.01);
  EXPECT_GE(result.stable, 143.25);
  EXPECT_LT(result.unstable, 143.25);
}

TEST(Bisection, StopsAtDoublePrecision) {
  Threshold criterion{1.0 + 3e-16, true};
  const BoundaryResult result = bisect(criterion, 1.0, 2.0, 1e-30);
  EXPECT_EQ(result.stable, 1.0);
  EXPECT_EQ(result.unstable, std::nextafter(1.0, 2.0));
}

TEST(Bisection, RejectsABracketThatDoesNotBracket) {
  EXPECT_EQ(message_of({5.0, true}, 0.0, 1.0, 1e-3),
            "test: x: --from 0 and --to 1 are both stable (tracking fractions 1 and 1); they do not bracket a boundary");
  EXPECT_EQ(message_of({-5.0, true}, 0.0, 1.0, 1e-3),
            "test: x: --from 0 and --to 1 are both unstable (tracking fractions 0 and 0); they do not bracket a boundary");
}

TEST(Bisection, RejectsBadOptions) {
  EXPECT_EQ(message_of({0.5, true}, 1.0, 1.0, 1e-3), "test: x: --from and --to must differ, got 1 twice");
  EXPECT_EQ(message_of({0.5, true}, std::nan(""), 1.0, 1e-3),
            "test: x: --from and --to must be finite numbers, got nan and 1");
  EXPECT_EQ(message_of({0.5, true}, 0.0, HUGE_VAL, 1e-3),
            "test: x: --from and --to must be finite numbers, got 0 and inf");
  EXPECT_EQ(message_of({0.5, true}, 0.0, 1.0, 0.0), "boundary: --tol: must be > 0, got 0");
  EXPECT_EQ(message_of({0.5, true}, 1.0, 0.0, 1.0),
            "boundary: --tol: must be narrower than the bracket, |to - from| = 1, got 1");
  EXPECT_EQ(message_of({0.5, true}, -1e308, 1e308, HUGE_VAL),
            "test: x: --from -1e+308 and --to 1e+308 are too far apart: their difference overflows");
}

TEST(Tracks, NeedsNoDivergenceAndAnErrorBelowTheLimit) {
  const TrackingCriterion criterion{0.05};
  Metrics m;
  m.max_abs_z_error = 0.049;
  EXPECT_TRUE(tracks(m, criterion));
  m.max_abs_z_error = 0.05;
  EXPECT_FALSE(tracks(m, criterion));
  m.max_abs_z_error = 0.01;
  m.diverged = true;
  EXPECT_FALSE(tracks(m, criterion));
}

// A short manoeuvre keeps the search quick; the verdicts at the final bracket
// are then checked against direct simulations.
Scenario short_paper_run() {
  Scenario s = paper_scenario();
  s.simulation.duration = 1.0;
  return s;
}

TEST(TrackingBoundary, AgreesWithDirectSimulationsAtTheBracket) {
  const Scenario scenario = short_paper_run();
  BoundarySearch search;
  search.key = "actuator.bandwidth";
  search.from = 40.0;
  search.to = 200.0;
  search.tolerance = 2.0;
  search.criterion.max_z_error = 0.01;
  const BoundaryResult result = find_tracking_boundary(scenario, "paper", search);
  EXPECT_LE(std::abs(result.stable - result.unstable), 2.0);
  const auto tracks_at = [&](double bandwidth) {
    Scenario s = scenario;
    s.actuator.bandwidth = bandwidth;
    return tracks(simulate(s).metrics, search.criterion);
  };
  EXPECT_TRUE(tracks_at(result.stable));
  EXPECT_FALSE(tracks_at(result.unstable));
  const nlohmann::ordered_json json = boundary_json(search, result);
  EXPECT_EQ(json["key"], "actuator.bandwidth");
  EXPECT_EQ(json["boundary"], result.boundary);
  EXPECT_EQ(json["bracket"][0], result.stable);
  EXPECT_EQ(json["bracket"][1], result.unstable);
  ASSERT_EQ(json["evaluations"].size(), result.evaluations.size());
  EXPECT_EQ(json["evaluations"][0]["metrics"][0]["noise_seed"], scenario.noise.seed);
  EXPECT_EQ(json["evaluations"][0]["metrics"][0]["max_abs_z_error"],
            result.evaluations[0].runs[0].metrics.max_abs_z_error);
}

TEST(TrackingBoundary, SeedsCountTheShareOfTrackingRuns) {
  const Scenario scenario = short_paper_run();
  BoundarySearch search;
  search.key = "actuator.bandwidth";
  search.from = 40.0;
  search.to = 200.0;
  search.tolerance = 40.0;
  search.seeds = 3;
  search.stable_fraction = 0.6;
  search.criterion.max_z_error = 0.01;
  const BoundaryResult result = find_tracking_boundary(scenario, "paper", search);
  for (const BoundaryEvaluation& e : result.evaluations) {
    ASSERT_EQ(e.runs.size(), 3u);
    int tracking = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      Scenario s = scenario;
      s.actuator.bandwidth = e.value;
      s.noise.seed = run_seed(scenario.noise.seed, k);
      EXPECT_EQ(std::get<std::int64_t>(e.runs[k].parameters[0]), static_cast<std::int64_t>(s.noise.seed));
      tracking += tracks(simulate(s).metrics, search.criterion);
    }
    EXPECT_DOUBLE_EQ(e.tracking_fraction, tracking / 3.0) << e.value;
    EXPECT_EQ(e.stable, tracking >= 2) << e.value;
  }
}

TEST(TrackingBoundary, RejectsKeysThatCannotBeSearched) {
  BoundarySearch search;
  search.from = 0.0;
  search.to = 1.0;
  const auto message = [&](std::string key) {
    search.key = std::move(key);
    try {
      find_tracking_boundary(paper_scenario(), "paper.toml", search);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("actuator.speed"), "--key: actuator.speed: not a scenario key; `supercav keys` lists every key");
  EXPECT_EQ(message("actuator.bandwith"),
            "--key: actuator.bandwith: not a scenario key; did you mean actuator.bandwidth?");
  EXPECT_EQ(message("output.decimate"), "--key: output.decimate: a boundary search needs a real-valued key");
  EXPECT_EQ(message("controller.sample_time"),
            "--key: controller.sample_time: takes only multiples of simulation.dt, which bisection cannot respect");
  EXPECT_EQ(message("actuator.bandwidth"),
            "paper.toml: actuator.bandwidth: must be > 0, got 0 (at actuator.bandwidth = 0)");
}

TEST(TrackingBoundary, WarnsForSeedsWithoutNoiseAndAKeyTheRunsDoNotRead) {
  Scenario quiet = paper_scenario();
  quiet.noise.amplitude = 0.0;
  BoundarySearch search;
  search.key = "actuator.bandwidth";
  search.seeds = 3;
  EXPECT_EQ(boundary_warnings(quiet, search),
            std::vector<std::string>{"cavity.noise.amplitude = 0, so noise seeds change nothing: --seeds 3 repeats "
                                     "each value's run 3 times"});
  search.seeds = 0;
  EXPECT_TRUE(boundary_warnings(quiet, search).empty());
  // Searching the amplitude itself puts noise back into the runs.
  search.seeds = 3;
  search.key = "cavity.noise.amplitude";
  EXPECT_TRUE(boundary_warnings(quiet, search).empty());
  search.key = "discrete.T";
  EXPECT_EQ(boundary_warnings(paper_scenario(), search),
            std::vector<std::string>{"discrete.T: has no effect on a run: only supercav analyze reads it"});
}

}  // namespace

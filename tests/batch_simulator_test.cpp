#include "supercav/batch_simulator.hpp"

#include "supercav/closed_loop.hpp"
#include "supercav/sweep.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

namespace {

using namespace supercav;

// Doubles compared by their bits: -0 differs from +0, and a NaN equals itself.
::testing::AssertionResult same_bits(double a, double b) {
  if (std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b;
}

void expect_identical(const SimulationResult& batched, const SimulationResult& single, const std::string& what) {
  std::vector<double> numbers;
  std::vector<std::string> texts;
  for_each_metric(single.metrics, [&](std::string_view, auto value) {
    if constexpr (std::is_same_v<decltype(value), std::string>) texts.push_back(value);
    else numbers.push_back(static_cast<double>(value));
  });
  std::size_t number = 0, text = 0;
  for_each_metric(batched.metrics, [&](std::string_view name, auto value) {
    if constexpr (std::is_same_v<decltype(value), std::string>) {
      EXPECT_EQ(value, texts[text++]) << what << ": " << name;
    } else {
      EXPECT_TRUE(same_bits(static_cast<double>(value), numbers[number++])) << what << ": " << name;
    }
  });
  ASSERT_EQ(batched.planing_episodes.size(), single.planing_episodes.size()) << what;
  for (std::size_t k = 0; k < single.planing_episodes.size(); ++k) {
    const PlaningEpisode &b = batched.planing_episodes[k], &s = single.planing_episodes[k];
    EXPECT_TRUE(same_bits(b.start, s.start) && same_bits(b.end, s.end) && b.mode == s.mode) << what << ": episode " << k;
  }
  ASSERT_EQ(batched.trajectory.rows(), single.trajectory.rows()) << what;
  for (std::size_t c = 0; c < single.trajectory.columns.size(); ++c) {
    for (std::size_t r = 0; r < single.trajectory.rows(); ++r) {
      ASSERT_TRUE(same_bits(batched.trajectory.columns[c][r], single.trajectory.columns[c][r]))
          << what << ": " << trajectory_columns[c] << " row " << r;
    }
  }
}

// simulate_batch of `runs` in every instruction set this processor has (the CI
// machine's may lack AVX-512; the others are then checked) against their single
// runs, which it returns.
std::vector<SimulationResult> expect_batches_equal_single_runs(const std::vector<Scenario>& runs) {
  std::vector<SimulationResult> singles;
  for (const Scenario& run : runs) singles.push_back(simulate(run));
  for (const InstructionSet set : batch_instruction_sets()) {
    const std::vector<SimulationResult> batched = simulate_batch(runs, set);
    EXPECT_EQ(batched.size(), runs.size());
    for (std::size_t i = 0; i < std::min(batched.size(), runs.size()); ++i) {
      expect_identical(batched[i], singles[i], fmt::format("{} run {}", instruction_set_name(set), i));
    }
  }
  return singles;
}

// Paper-scenario runs that differ only in the keys a lane may vary.
Scenario lane(double noise_amplitude, double noise_bandwidth, std::uint64_t seed, std::optional<double> rc,
              double max_depth_error) {
  Scenario s = paper_scenario();
  s.simulation.duration = 1.2;
  s.noise.amplitude = noise_amplitude;
  s.noise.bandwidth = noise_bandwidth;
  s.noise.seed = seed;
  s.transom_radius = rc;
  s.simulation.max_depth_error = max_depth_error;
  return s;
}

TEST(BatchSimulator, MixedLanesEqualTheirSingleRunsBitForBit) {
  // Diverging (depth-error limits of 0.1 and 0.2 mm), planing (the paper's gap
  // or a nearly closed one, with noise) and free runs (a cavity wide enough never
  // to touch), interleaved so that every batch of two, four or eight holds more
  // than one kind, and an odd count so that the last batch is partly filled.
  const std::vector<Scenario> runs = {
      lane(0.1, 600.0, 1, std::nullopt, 2e-4), lane(0.1, 600.0, 2, std::nullopt, 5.0),
      lane(0.0, 600.0, 3, 0.3, 5.0),           lane(0.9, 60.0, 4, 0.0525, 1e-4),
      lane(0.5, 600.0, 5, std::nullopt, 5.0),  lane(0.1, 60.0, 6, 0.3, 5.0),
      lane(0.9, 60.0, 7, 0.0525, 5.0)};
  const std::vector<SimulationResult> singles = expect_batches_equal_single_runs(runs);
  int diverged = 0, planing = 0, free = 0, invalid = 0;
  for (const SimulationResult& single : singles) {
    const Metrics& m = single.metrics;
    diverged += m.diverged ? 1 : 0;
    invalid += m.valid ? 0 : 1;
    planing += !m.diverged && m.planing_fraction > 0.0 ? 1 : 0;
    free += !m.diverged && m.planing_fraction == 0.0 ? 1 : 0;
  }
  EXPECT_GE(diverged, 2);
  EXPECT_GE(planing, 2);
  EXPECT_GE(free, 2);
  // Runs that leave the validity envelope, and runs that stay inside it.
  EXPECT_GE(invalid, 1);
  EXPECT_LT(invalid, static_cast<int>(runs.size()));
}

TEST(BatchSimulator, LanesCountTheirClampedSamplesAsTheirSingleRuns) {
  // A rate limit the paper's law runs into, more or less often with each lane's noise.
  std::vector<Scenario> runs;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    runs.push_back(lane(0.1 * static_cast<double>(seed), 600.0, seed, std::nullopt, 5.0));
    runs.back().actuator.max_rate = 20.0;
  }
  const std::vector<SimulationResult> singles = expect_batches_equal_single_runs(runs);
  std::vector<double> fractions;
  for (const SimulationResult& single : singles) fractions.push_back(single.metrics.clamped_fraction);
  EXPECT_GT(*std::min_element(fractions.begin(), fractions.end()), 0.0);
  EXPECT_NE(*std::min_element(fractions.begin(), fractions.end()), *std::max_element(fractions.begin(), fractions.end()));
}

TEST(BatchSimulator, InstructionSetsStartAtTheBaselineAndWiden) {
  const std::vector<InstructionSet> sets = batch_instruction_sets();
  ASSERT_FALSE(sets.empty());
  EXPECT_EQ(sets.front(), InstructionSet::baseline);
  EXPECT_EQ(batch_lanes(InstructionSet::baseline), Batch::size);
  for (std::size_t k = 1; k < sets.size(); ++k) EXPECT_GT(batch_lanes(sets[k]), batch_lanes(sets[k - 1]));
  EXPECT_EQ(widest_batch_instruction_set(), sets.back());
  // A set the build does not have is refused, not run in the wrong lanes.
  const std::vector<Scenario> one = {paper_scenario()};
  const auto unknown = static_cast<InstructionSet>(7);
  EXPECT_THROW(simulate_batch(one, unknown), std::invalid_argument);
  EXPECT_THROW(batch_lanes(unknown), std::invalid_argument);
}

TEST(BatchSimulator, ShapeIgnoresOnlyTheLaneKeys) {
  const Scenario a = lane(0.1, 600.0, 1, std::nullopt, 5.0);
  EXPECT_EQ(batch_shape(a), batch_shape(lane(0.5, 60.0, 9, 0.2, 1.0)));
  Scenario other_dt = a;
  other_dt.simulation.dt = 5e-5;
  EXPECT_NE(batch_shape(a), batch_shape(other_dt));
  Scenario other_gain = a;
  other_gain.controller.gains.k110 = 1.0;
  EXPECT_NE(batch_shape(a), batch_shape(other_gain));
  EXPECT_TRUE(batchable(a));
  EXPECT_THROW(simulate_batch(std::vector<Scenario>{a, other_dt}), std::invalid_argument);
  EXPECT_TRUE(one_batch_shape(std::vector<Scenario>{a, lane(0.5, 60.0, 9, 0.2, 1.0), a}));
  EXPECT_FALSE(one_batch_shape(std::vector<Scenario>{a, a, other_gain}));  // a later run differs
  Scenario receding = a;
  receding.controller.type = "receding_horizon";
  EXPECT_FALSE(batchable(receding));
  EXPECT_FALSE(one_batch_shape(std::vector<Scenario>{receding}));  // one run, but not batchable
}

// run_batch sends same-shape neighbours through the batch engine and the rest
// through single runs; either way each row is its run's single simulation.
TEST(BatchSimulator, SweepRowsEqualSingleRunsWhateverTheGrouping) {
  const SweepPlan plan = parse_sweep(R"(
[set]
"simulation.duration" = 0.6
[grid]
"actuator.bandwidth" = [200.0, 60.0]
"cavity.noise.amplitude" = [0.1, 0.9]
[monte_carlo]
runs = 3
seed = 5
"cavity.noise.seed" = "per-run"
)",
                                     "mixed.toml", ".");
  const std::vector<SweepRow> rows = run_batch(plan, 0, run_count(plan), 2);
  ASSERT_EQ(rows.size(), run_count(plan));
  for (const SweepRow& row : rows) {
    Scenario s = sweep_run(plan, row.run).scenario;
    s.simulation.decimate = std::numeric_limits<int>::max();
    SimulationResult single = simulate(s);
    SimulationResult batched{row.metrics, single.trajectory, single.planing_episodes};  // rows hold metrics only
    expect_identical(batched, single, "run " + std::to_string(row.run));
  }
}

}  // namespace

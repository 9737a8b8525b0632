#include "supercav/sweep.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/input_checks.hpp"

#include "supercav/io.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace supercav;
namespace fs = std::filesystem;

// Short runs keep the suite fast; every behaviour under test is independent of the duration.
constexpr std::string_view short_runs = "[set]\n\"simulation.duration\" = 0.2\n";

SweepPlan plan_of(std::string_view text, std::span<const Override> overrides = {}) {
  return parse_sweep(text, "study.toml", ".", overrides);
}

std::string message_of(std::string_view text, std::span<const Override> overrides = {}) {
  try {
    plan_of(text, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write(const fs::path& path, std::string_view text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A fresh empty folder per test.
// A folder as run_sweep leaves it before the first row: the marker only.
void make_sweep_folder(const fs::path& dir) {
  fs::create_directories(dir);
  write(dir / std::string(output_marker), sweep_folder_kind().marker_text);
}

fs::path scratch(std::string_view name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("supercav_sweep_test_{}_{}", name, ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string csv_of(const std::vector<SweepRow>& rows) {
  std::string text;
  for (const SweepRow& row : rows) text += csv_line(row);
  return text;
}

TEST(RunSeed, IsTheSplitMix64Sequence) {
  // Published first outputs of splitmix64 started at 0 (Vigna's reference code),
  // shifted right by one bit.
  EXPECT_EQ(run_seed(0, 0), 0xe220a8397b1dcdafULL >> 1);
  EXPECT_EQ(run_seed(0, 1), 0x6e789e6aa1b965f4ULL >> 1);
  EXPECT_EQ(run_seed(0, 2), 0x06c45d188009454fULL >> 1);
  EXPECT_NE(run_seed(7, 0), run_seed(8, 0));
}

TEST(ParseSweep, RangesHitBothEndsAndRoundSteps) {
  const SweepPlan plan = plan_of(R"(
[grid]
"controller.delay_error" = { from = -0.5, to = 0.5, count = 11 }
)");
  ASSERT_EQ(plan.grid.size(), 1u);
  const auto& values = plan.grid[0].values;
  ASSERT_EQ(values.size(), 11u);
  for (int i = 0; i < 11; ++i) {
    // Each value is the double nearest to (i - 5) / 10.
    EXPECT_EQ(std::get<double>(values[static_cast<std::size_t>(i)]), (i - 5) / 10.0) << i;
  }
}

TEST(ParseSweep, RangesOfInexactDecimalsGiveTheDecimals) {
  // -0.8 and 0.8 are not binary fractions: the plain weighted sum gives
  // -0.19999999999999996 and 0.050000000000000044.
  const SweepPlan plan = plan_of("[grid]\n\"controller.delay_error\" = { from = -0.8, to = 0.8, count = 33 }\n");
  const auto& values = plan.grid[0].values;
  ASSERT_EQ(values.size(), 33u);
  for (int i = 0; i < 33; ++i) {
    EXPECT_EQ(std::get<double>(values[static_cast<std::size_t>(i)]), std::stod(fmt::format("{:.2f}", -0.8 + 0.05 * i)))
        << i;
  }
  // -0.7 + 0.7000000000000001 is not zero; the grid value is.
  const SweepPlan through_zero = plan_of("[grid]\n\"controller.delay_error\" = { from = -0.7, to = 0.1, count = 9 }\n");
  EXPECT_EQ(std::get<double>(through_zero.grid[0].values[7]), 0.0);
  EXPECT_FALSE(std::signbit(std::get<double>(through_zero.grid[0].values[7])));
  // Fine ranges keep every value distinct.
  const SweepPlan fine = plan_of("[grid]\n\"maneuver.amplitude\" = { from = 1, to = 1.000001, count = 1001 }\n");
  for (std::size_t i = 1; i < 1001; ++i) {
    EXPECT_LT(std::get<double>(fine.grid[0].values[i - 1]), std::get<double>(fine.grid[0].values[i]));
  }
}

TEST(ParseSweep, CountOneGivesFrom) {
  const SweepPlan plan = plan_of("[grid]\n\"maneuver.amplitude\" = { from = 12, to = 30, count = 1 }\n");
  ASSERT_EQ(plan.grid[0].values.size(), 1u);
  EXPECT_EQ(std::get<double>(plan.grid[0].values[0]), 12.0);
}

TEST(ParseSweep, KeysKeepFileOrderAndRunsFollowTheGrid) {
  // Alphabetical order would put actuator first: the file order must win.
  const SweepPlan plan = plan_of(R"(
[grid]
"maneuver.amplitude" = [15, 18, 20]
actuator.bandwidth = [100, 200]
[monte_carlo]
runs = 2
"cavity.noise.seed" = "per-run"
)");
  EXPECT_EQ(plan.parameter_keys,
            (std::vector<std::string>{"maneuver.amplitude", "actuator.bandwidth", "cavity.noise.seed"}));
  ASSERT_EQ(run_count(plan), 12u);
  // index = grid point * runs + repetition, last axis fastest.
  const SweepRun run = sweep_run(plan, 7);  // grid point 3 = (amplitude 18, bandwidth 200), repetition 1
  EXPECT_EQ(std::get<double>(run.parameters[0]), 18.0);
  EXPECT_EQ(std::get<double>(run.parameters[1]), 200.0);
  EXPECT_EQ(run.scenario.maneuver.amplitude, 18.0);
  EXPECT_EQ(run.scenario.actuator.bandwidth, 200.0);
  EXPECT_EQ(run.seed, run_seed(0, 7));
  EXPECT_EQ(run.scenario.noise.seed, run.seed);
  EXPECT_EQ(std::get<std::int64_t>(run.parameters[2]), static_cast<std::int64_t>(run.seed));
}

TEST(ParseSweep, SetAndCommandLineOverridesLayerOnTheBase) {
  const std::vector<Override> overrides{{"cavity.noise.amplitude", "0.3"}};
  const SweepPlan plan = plan_of(R"(
[set]
"cavity.noise.amplitude" = 0.2
"actuator.bandwidth" = 300
)",
                                 overrides);
  EXPECT_EQ(plan.base.noise.amplitude, 0.3);
  EXPECT_EQ(plan.base.actuator.bandwidth, 300.0);
  EXPECT_EQ(plan.base.maneuver.amplitude, paper_scenario().maneuver.amplitude);
  EXPECT_EQ(run_count(plan), 1u);
}

TEST(LoadSweep, ResolvesBaseRelativeToTheSweepFile) {
  const fs::path dir = scratch("base");
  fs::create_directories(dir / "studies");
  write(dir / "slow.toml", "[actuator]\nbandwidth = 123.0\n");
  write(dir / "studies" / "s.toml", "base = \"../slow.toml\"\n[grid]\n\"maneuver.amplitude\" = [10]\n");
  const SweepPlan plan = load_sweep(dir / "studies" / "s.toml");
  EXPECT_EQ(plan.base.actuator.bandwidth, 123.0);
  // Keys the base file does not set come from its own base, the paper scenario.
  EXPECT_EQ(plan.base.noise.amplitude, paper_scenario().noise.amplitude);
  EXPECT_EQ(plan.name, "s");
  fs::remove_all(dir);
}

TEST(LoadSweep, EveryStudyLoads) {
  // load_sweep checks every run (memory and history limits included) before anything runs.
  for (const auto& entry : fs::directory_iterator(fs::path(SUPERCAV_SOURCE_DIR) / "studies")) {
    EXPECT_NO_THROW(load_sweep(entry.path())) << entry.path();
  }
}

TEST(SweepRun, DrawsFollowTheirDistributions) {
  const SweepPlan plan = plan_of(R"(
[monte_carlo]
runs = 20000
seed = 3
"controller.delay_error" = { uniform = [-0.2, 0.4] }
"cavity.noise.amplitude" = { normal = [0.3, 0.05] }
)");
  const std::size_t n = run_count(plan);
  double low = 1.0, high = -1.0, sum_u = 0.0, sum = 0.0, sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const SweepRun run = sweep_run(plan, i);
    const double u = run.scenario.controller.delay_error;
    const double g = run.scenario.noise.amplitude;
    low = std::min(low, u);
    high = std::max(high, u);
    sum_u += u;
    sum += g;
    sum_sq += g * g;
  }
  const double count = static_cast<double>(n);
  EXPECT_GE(low, -0.2);
  EXPECT_LT(high, 0.4);
  EXPECT_LT(low, -0.19);
  EXPECT_GT(high, 0.39);
  // Means within 5 standard errors; the sd of a normal sample within 5 % of 0.05.
  EXPECT_NEAR(sum_u / count, 0.1, 5.0 * 0.6 / std::sqrt(12.0 * count));
  const double mean = sum / count;
  EXPECT_NEAR(mean, 0.3, 5.0 * 0.05 / std::sqrt(count));
  EXPECT_NEAR(std::sqrt(sum_sq / count - mean * mean), 0.05, 0.0025);
}

TEST(SweepRun, DependsOnlyOnTheIndex) {
  const SweepPlan plan = plan_of(R"(
[monte_carlo]
runs = 50
seed = 11
"controller.delay_error" = { normal = [0.0, 0.1] }
)");
  const SweepRun later = sweep_run(plan, 37);
  for (std::size_t i = 0; i < 37; ++i) sweep_run(plan, i);
  const SweepRun again = sweep_run(plan, 37);
  EXPECT_EQ(to_toml(later.scenario), to_toml(again.scenario));
  EXPECT_EQ(later.seed, again.seed);
}

TEST(RunBatch, RowsAreTheSameWhateverTheThreadsAndChunks) {
  const SweepPlan plan = plan_of(std::string(short_runs) + R"(
[grid]
"actuator.bandwidth" = [60, 200]
[monte_carlo]
runs = 6
seed = 5
"cavity.noise.seed" = "per-run"
"controller.delay_error" = { uniform = [-0.5, 0.5] }
)");
  const std::size_t n = run_count(plan);
  const std::string one = csv_of(run_batch(plan, 0, n, 1));
  EXPECT_EQ(csv_of(run_batch(plan, 0, n, 2)), one);
  EXPECT_EQ(csv_of(run_batch(plan, 0, n, 5)), one);
  EXPECT_EQ(csv_of(run_batch(plan, 0, 5, 2)) + csv_of(run_batch(plan, 5, n - 5, 3)), one);
}

TEST(RunBatch, RunsPastTheEndAreRefusedNotMadeUp) {
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"maneuver.amplitude\" = [15, 20]\n");
  EXPECT_THROW(run_batch(plan, 1, 2, 1), std::out_of_range);
  EXPECT_THROW(run_batch(plan, 3, 0, 1), std::out_of_range);
  EXPECT_THROW(run_batch(plan, 1, std::numeric_limits<std::size_t>::max(), 1), std::out_of_range);
  EXPECT_EQ(run_batch(plan, 2, 0, 1).size(), 0u);
  EXPECT_EQ(run_batch(plan, 1, 1, 1).front().run, 1u);
}

TEST(RunBatch, RowsMatchAnIndependentSimulation) {
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"maneuver.amplitude\" = [15, 20]\n");
  const std::vector<SweepRow> rows = run_batch(plan, 0, 2, 2);
  ASSERT_EQ(rows.size(), 2u);
  Scenario scenario = plan.base;
  scenario.maneuver.amplitude = 20.0;
  const Metrics direct = simulate(scenario).metrics;
  EXPECT_EQ(rows[1].run, 1u);
  EXPECT_EQ(rows[1].metrics.max_abs_z_error, direct.max_abs_z_error);
  EXPECT_EQ(rows[1].metrics.max_immersion, direct.max_immersion);
  EXPECT_EQ(rows[1].metrics.planing_episodes, direct.planing_episodes);
}

TEST(RunBatch, MixedClaimsEqualTheSingleRuns) {
  // Grid points of three runs each: a batch-wide claim straddles points of
  // different shapes, and receding-horizon runs sit between the law's.
  const SweepPlan plan = plan_of(std::string("[set]\n\"simulation.duration\" = 0.05\n") + R"(
[grid]
"actuator.bandwidth" = [150, 200, 250]
"controller.type" = ["feedback_linearizing", "receding_horizon"]
[monte_carlo]
runs = 3
seed = 2
"cavity.noise.seed" = "per-run"
)");
  const std::size_t n = run_count(plan);
  const std::vector<SweepRow> rows = run_batch(plan, 0, n, 2);
  ASSERT_EQ(rows.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const Metrics direct = simulate(sweep_run(plan, i).scenario).metrics;
    EXPECT_EQ(rows[i].run, i);
    EXPECT_EQ(rows[i].metrics.max_abs_z_error, direct.max_abs_z_error) << i;
    EXPECT_EQ(rows[i].metrics.rms_z_error, direct.rms_z_error) << i;
    EXPECT_EQ(rows[i].metrics.max_abs_delta_c_rate, direct.max_abs_delta_c_rate) << i;
  }
}

TEST(RunBatch, NamesAreSweptAndTextMetricsQuotedInRows) {
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"controller.type\" = [\"feedback_linearizing\"]\n");
  const std::vector<SweepRow> rows = run_batch(plan, 0, 1, 1);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(csv_line(rows[0]).starts_with(fmt::format("0,{},feedback_linearizing,", rows[0].seed)));
  EXPECT_NE(resolved_sweep_toml(plan).find("\"controller.type\" = [\"feedback_linearizing\"]"), std::string::npos);
  SweepRow diverged = rows[0];
  diverged.metrics.diverged = true;
  diverged.metrics.stop_reason = "controller: \"qp\", infeasible";
  const std::string line = csv_line(diverged);
  EXPECT_NE(line.find(",\"controller: \"\"qp\"\", infeasible\","), std::string::npos) << line;
  const std::string csv = fmt::format("{}\n{}", fmt::join(result_columns(plan), ","), line);
  const auto summary = nlohmann::json::parse(summary_json(plan, csv));
  EXPECT_EQ(summary["diverged"], 1);
  EXPECT_FALSE(summary["all"]["metrics"].contains("stop_reason"));
  EXPECT_EQ(summary["all"]["metrics"]["max_abs_z_error"]["max"], diverged.metrics.max_abs_z_error);
}

// Every number of a row reads back to the identical value: the metrics' doubles
// (extremes, subnormals, -0, thirds) bit for bit through strtod, the counts and
// the largest seed exactly.
TEST(CsvLine, NumbersReadBackToTheSameValues) {
  const std::vector<double> awkward = {0.1, 1.0 / 3.0, -0.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                                       123456789012345678.0, 1e21, 1e-7, -2.5, 4.0};
  SweepRow row{123, std::numeric_limits<std::uint64_t>::max(), {}, Metrics{}};
  row.metrics.diverged = true;  // so that diverged_at and invalid_at are written, not left empty
  row.metrics.valid = false;
  row.metrics.planing_episodes = -7;
  std::vector<double> written;
  for_each_metric(row.metrics, [&](std::string_view, auto& value) {
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, double>) {
      value = awkward[written.size() % awkward.size()];
      written.push_back(value);
    }
  });
  const std::string line = csv_line(row);
  ASSERT_TRUE(line.ends_with('\n'));
  std::vector<std::string> cells;
  std::stringstream text(line.substr(0, line.size() - 1));
  for (std::string cell; std::getline(text, cell, ',');) cells.push_back(cell);
  const std::vector<std::string> columns = result_columns(plan_of(""));
  ASSERT_EQ(cells.size(), columns.size()) << line;
  EXPECT_EQ(cells[0], "123");
  EXPECT_EQ(cells[1], "18446744073709551615");
  std::size_t next_double = 0;
  for_each_metric(row.metrics, [&](std::string_view name, const auto& value) {
    const std::size_t column = std::find(columns.begin(), columns.end(), name) - columns.begin();
    ASSERT_LT(column, cells.size()) << name;
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double>) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(std::strtod(cells[column].c_str(), nullptr)),
                std::bit_cast<std::uint64_t>(written[next_double++]))
          << name << ": " << cells[column];
    } else if constexpr (std::is_same_v<T, int>) {
      EXPECT_EQ(cells[column], std::to_string(value)) << name;
    }
  });
  EXPECT_EQ(next_double, written.size());
}

TEST(RunBatch, ADivergedRunIsARow) {
  // A slow actuator with an underestimated delay loses the vehicle within a second.
  const SweepPlan plan = plan_of(R"(
[set]
"simulation.duration" = 1.5
"controller.delay_error" = -0.5
[grid]
"actuator.bandwidth" = [60, 200]
)");
  const std::vector<SweepRow> rows = run_batch(plan, 0, 2, 2);
  ASSERT_TRUE(rows[0].metrics.diverged);
  EXPECT_LT(rows[0].metrics.diverged_at, 1.5);
  EXPECT_FALSE(rows[1].metrics.diverged);
  const std::string line = csv_line(rows[0]);
  EXPECT_NE(line.find(",true," + fmt::format("{}", rows[0].metrics.diverged_at) + ","), std::string::npos) << line;
  EXPECT_NE(csv_line(rows[1]).find(",false,,"), std::string::npos);
}

TEST(ResultColumns, RunSeedParametersThenMetrics) {
  const SweepPlan plan = plan_of("[grid]\n\"maneuver.amplitude\" = [15]\n");
  const std::vector<std::string> columns = result_columns(plan);
  ASSERT_GT(columns.size(), 4u);
  EXPECT_EQ(columns[0], "run");
  EXPECT_EQ(columns[1], "seed");
  EXPECT_EQ(columns[2], "maneuver.amplitude");
  EXPECT_EQ(columns[3], "diverged");
  EXPECT_EQ(columns.back(), "max_abs_q");
}

TEST(ResolvedSweep, GivesBackTheSameRuns) {
  const SweepPlan plan = parse_sweep(R"(
base = "scenarios/no_noise.toml"
[set]
"cavity.noise.amplitude" = 0.2
[grid]
"actuator.bandwidth" = { from = 100, to = 300, count = 3 }
"controller.planing_compensation" = [true, false]
[monte_carlo]
runs = 3
seed = 9
"cavity.noise.seed" = "per-run"
"controller.delay_error" = { normal = [0.0, 0.1] }
)",
                                     "study.toml", SUPERCAV_SOURCE_DIR);
  const std::string resolved = resolved_sweep_toml(plan);
  const SweepPlan again = parse_sweep(resolved, "resolved.toml", ".");
  ASSERT_EQ(run_count(again), run_count(plan));
  EXPECT_EQ(again.parameter_keys, plan.parameter_keys);
  for (std::size_t i = 0; i < run_count(plan); ++i) {
    const SweepRun a = sweep_run(plan, i);
    SweepRun b = sweep_run(again, i);
    b.scenario.name = a.scenario.name;  // the name is the file's, not a key
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.parameters, b.parameters);
    EXPECT_EQ(to_toml(a.scenario), to_toml(b.scenario));
  }
  // The resolved file keeps the sweep's name; apart from the header comment
  // naming the file, resolving is idempotent.
  EXPECT_EQ(again.name, "study");
  EXPECT_NE(resolved_sweep_toml(again), resolved);
  EXPECT_TRUE(same_sweep_runs(resolved_sweep_toml(again), resolved));
  SweepPlan renamed = again;
  renamed.name = "other";
  EXPECT_FALSE(same_sweep_runs(resolved_sweep_toml(renamed), resolved));
}

TEST(ParseSweep, ANameAtTheTopNamesTheSweep) {
  EXPECT_EQ(plan_of("name = \"mc\"\n[grid]\n\"maneuver.amplitude\" = [15, 20]\n").name, "mc");
  EXPECT_EQ(plan_of("[grid]\n\"maneuver.amplitude\" = [15, 20]\n").name, "study");
  EXPECT_EQ(message_of("name = \"a/b\"\n"),
            "study.toml: name: expected the sweep's name as a string: not empty, no '/' or control character, not "
            "\".\" or \"..\"");
}

TEST(Summary, HandWorkedGroups) {
  const SweepPlan plan = plan_of("[grid]\n\"maneuver.amplitude\" = [15, 20]\n[monte_carlo]\nruns = 2\n");
  // Four hand-made rows: two per amplitude, one diverged at 20 m.
  const auto row = [&](std::size_t run, bool diverged, double at, double z_error) {
    SweepRow r{run, run_seed(0, run), sweep_run(plan, run).parameters, Metrics{}};
    r.metrics.diverged = diverged;
    r.metrics.diverged_at = at;
    r.metrics.max_abs_z_error = z_error;
    return csv_line(r);
  };
  const std::string csv = fmt::format("{}\n", fmt::join(result_columns(plan), ",")) + row(0, false, 0.0, 1.0) +
                          row(1, false, 0.0, 3.0) + row(2, false, 0.0, 2.0) + row(3, true, 0.5, 6.0);
  const auto summary = nlohmann::json::parse(summary_json(plan, csv));
  EXPECT_EQ(summary["runs"], 4);
  EXPECT_EQ(summary["diverged"], 1);
  EXPECT_DOUBLE_EQ(summary["all"]["metrics"]["max_abs_z_error"]["mean"].get<double>(), 3.0);
  EXPECT_EQ(summary["all"]["metrics"]["max_abs_z_error"]["min"], 1.0);
  EXPECT_EQ(summary["all"]["metrics"]["max_abs_z_error"]["max"], 6.0);
  EXPECT_EQ(summary["all"]["metrics"]["diverged_at"]["mean"], 0.5);
  const auto& by_amplitude = summary["by_value"]["maneuver.amplitude"];
  ASSERT_EQ(by_amplitude.size(), 2u);
  EXPECT_EQ(by_amplitude[0]["value"], 15.0);
  EXPECT_EQ(by_amplitude[0]["count"], 2);
  EXPECT_EQ(by_amplitude[0]["diverged"], 0);
  EXPECT_EQ(by_amplitude[0]["metrics"]["max_abs_z_error"]["mean"], 2.0);
  EXPECT_TRUE(by_amplitude[0]["metrics"]["diverged_at"].is_null());
  EXPECT_EQ(by_amplitude[1]["diverged"], 1);
  EXPECT_EQ(by_amplitude[1]["metrics"]["max_abs_z_error"]["mean"], 4.0);
  EXPECT_FALSE(summary["all"]["metrics"].contains("diverged"));
}

// ---- the sweep driver: chunks, refusal and resume --------------------------------------

const std::string driver_sweep = std::string(short_runs) + R"(
[grid]
"actuator.bandwidth" = [80, 150, 200]
[monte_carlo]
runs = 7
seed = 2
"cavity.noise.seed" = "per-run"
)";

struct Reference {
  std::string results, summary, resolved;
};

Reference uninterrupted(const SweepPlan& plan, const fs::path& dir) {
  SweepOptions options;
  options.chunk_runs = 4;
  run_sweep(plan, dir, options);
  return {read(dir / "results.csv"), read(dir / "summary.json"), read(dir / "sweep.toml")};
}

TEST(RunSweep, WritesResultsSummaryAndResolvedFile) {
  const fs::path dir = scratch("write");
  const SweepPlan plan = plan_of(driver_sweep);
  std::vector<SweepProgress> progress;
  SweepOptions options;
  options.chunk_runs = 5;
  options.threads = 2;
  options.on_progress = [&](const SweepProgress& p) { progress.push_back(p); };
  const SweepOutcome outcome = run_sweep(plan, dir / "out", options);
  EXPECT_EQ(outcome.total, 21u);
  EXPECT_EQ(outcome.resumed, 0u);
  ASSERT_EQ(progress.size(), 5u);  // 21 runs in chunks of 5
  EXPECT_EQ(progress.back().done, 21u);
  const std::string results = read(dir / "out" / "results.csv");
  EXPECT_EQ(results, fmt::format("{}\n", fmt::join(result_columns(plan), ",")) +
                         csv_of(run_batch(plan, 0, run_count(plan), 1)));
  EXPECT_EQ(read(dir / "out" / "summary.json"), summary_json(plan, results));
  EXPECT_EQ(read(dir / "out" / "sweep.toml"), resolved_sweep_toml(plan));
  fs::remove_all(dir);
}

TEST(RunSweep, RefusesAnEarlierSweepWithoutResume) {
  const fs::path dir = scratch("refuse");
  const SweepPlan plan = plan_of(driver_sweep);
  const Reference before = uninterrupted(plan, dir);
  try {
    run_sweep(plan, dir, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out: " + (dir / "results.csv").string() +
                                         ": holds this sweep, finished (" + std::to_string(run_count(plan)) +
                                         " runs); remove the folder to run it again, or choose another --out");
  }
  EXPECT_EQ(read(dir / "results.csv"), before.results);
  // Without its last row it is unfinished, and --resume finishes it.
  const std::string rows = read(dir / "results.csv");
  write(dir / "results.csv", rows.substr(0, rows.rfind('\n', rows.size() - 2) + 1));
  try {
    run_sweep(plan, dir, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out: " + (dir / "results.csv").string() + ": holds this sweep, " +
                                         std::to_string(run_count(plan) - 1) + " of " +
                                         std::to_string(run_count(plan)) +
                                         " runs done; pass --resume to finish it, or choose another --out");
  }
  // Another sweep's folder says so.
  const std::vector<Override> other{{"cavity.noise.amplitude", "0.2"}};
  try {
    run_sweep(plan_of(driver_sweep, other), dir, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out: " + (dir / "results.csv").string() +
                                         ": holds another sweep (its sweep.toml differs); remove the folder to "
                                         "start again, or choose another --out");
  }
  fs::remove(dir / "sweep.toml");
  try {
    run_sweep(plan, dir, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out: " + (dir / "results.csv").string() +
                                         ": holds a sweep without its sweep.toml; remove the folder to start "
                                         "again, or choose another --out");
  }
  fs::remove_all(dir);
}

TEST(RunSweep, ResumeRefusesAnotherSweepsFolder) {
  const fs::path dir = scratch("other");
  uninterrupted(plan_of(driver_sweep), dir);
  const std::string before = read(dir / "results.csv");
  const std::vector<Override> other{{"cavity.noise.amplitude", "0.2"}};
  SweepOptions options;
  options.resume = true;
  const auto refusal = [&](const SweepPlan& plan) {
    try {
      run_sweep(plan, dir, options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(refusal(plan_of(driver_sweep, other)),
            "--resume: " + (dir / "sweep.toml").string() +
                ": differs from this sweep (another name, base, [set], grid or --set); cannot resume: remove the folder "
                "to start again, or choose another --out");
  fs::remove(dir / "sweep.toml");
  EXPECT_EQ(refusal(plan_of(driver_sweep)),
            "--resume: " + (dir / "sweep.toml").string() + ": is missing, so results.csv cannot be checked against "
                                                          "this sweep; cannot resume");
  EXPECT_EQ(read(dir / "results.csv"), before);
  fs::remove_all(dir);
}

TEST(RunSweep, ResumeAfterAnInterruptionAtAnyByteGivesTheSameFiles) {
  const fs::path dir = scratch("resume");
  const SweepPlan plan = plan_of(driver_sweep);
  const Reference reference = uninterrupted(plan, dir / "reference");
  // A killed process leaves a prefix of what it wrote: cut the file inside the
  // header, on a line boundary, inside a row and just before a newline.
  const std::size_t header = reference.results.find('\n') + 1;
  const std::size_t third_row = reference.results.find('\n', reference.results.find('\n', header) + 1) + 1;
  for (const std::size_t cut : {std::size_t{0}, header / 2, header, third_row, third_row + 17,
                                reference.results.size() - 1, reference.results.size()}) {
    const fs::path out = dir / fmt::format("cut_{}", cut);
    make_sweep_folder(out);
    write(out / "sweep.toml", reference.resolved);
    write(out / "results.csv", reference.results.substr(0, cut));
    SweepOptions options;
    options.resume = true;
    options.threads = 2;
    options.chunk_runs = 3;
    run_sweep(plan, out, options);
    EXPECT_EQ(read(out / "results.csv"), reference.results) << "cut at byte " << cut;
    EXPECT_EQ(read(out / "summary.json"), reference.summary) << "cut at byte " << cut;
  }
  fs::remove_all(dir);
}

TEST(RunSweep, ResumeFillsHolesAndRestoresRunOrder) {
  const fs::path dir = scratch("holes");
  const SweepPlan plan = plan_of(driver_sweep);
  const Reference reference = uninterrupted(plan, dir / "reference");
  // Keep the header and rows 5, 2 and 9, out of order.
  std::vector<std::string> lines;
  std::istringstream in(reference.results);
  for (std::string line; std::getline(in, line);) lines.push_back(line + "\n");
  const fs::path out = dir / "partial";
  make_sweep_folder(out);
  write(out / "sweep.toml", reference.resolved);
  write(out / "results.csv", lines[0] + lines[6] + lines[3] + lines[10]);
  SweepOptions options;
  options.resume = true;
  const SweepOutcome outcome = run_sweep(plan, out, options);
  EXPECT_EQ(outcome.resumed, 3u);
  EXPECT_EQ(read(out / "results.csv"), reference.results);
  fs::remove_all(dir);
}

TEST(RunSweep, ResumeRejectsForeignRows) {
  const fs::path dir = scratch("foreign");
  const SweepPlan plan = plan_of(driver_sweep);
  const Reference reference = uninterrupted(plan, dir / "reference");
  const fs::path out = dir / "edited";
  make_sweep_folder(out);
  write(out / "sweep.toml", reference.resolved);
  const std::size_t header = reference.results.find('\n') + 1;
  // Row 0 with a wrong seed.
  write(out / "results.csv", reference.results.substr(0, header) + "0,12345" +
                                 reference.results.substr(reference.results.find(',', header + 2)));
  SweepOptions options;
  options.resume = true;
  try {
    run_sweep(plan, out, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "line 2");
    EXPECT_EQ(e.reason(), "is not a row of this sweep; cannot resume");
  }
  fs::remove_all(dir);
}

TEST(RunSweep, ResumeRejectsRowsWithMalformedMetrics) {
  const fs::path dir = scratch("malformed");
  const SweepPlan plan = plan_of(driver_sweep);
  const Reference reference = uninterrupted(plan, dir / "reference");
  const std::size_t header = reference.results.find('\n') + 1;
  const std::size_t row_end = reference.results.find('\n', header) + 1;
  const std::string row = reference.results.substr(header, row_end - header);
  const std::vector<std::string> columns = result_columns(plan);
  const auto column = [&](std::string_view name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  // Row 0 with one metric cell replaced.
  const auto edited = [&](std::string_view name, std::string_view cell) {
    std::vector<std::string> cells;  // the row has no quoted cells
    std::istringstream fields(row.substr(0, row.size() - 1));
    for (std::string field; std::getline(fields, field, ',');) cells.push_back(field);
    EXPECT_EQ(cells.size() + (row.ends_with(",\n") ? 1 : 0), columns.size());
    cells.resize(columns.size());
    cells[column(name)] = cell;
    return fmt::format("{}\n", fmt::join(cells, ","));
  };
  SweepOptions options;
  options.resume = true;
  int n = 0;
  for (const auto& [name, cell] : std::vector<std::pair<std::string, std::string>>{
           {"diverged", "maybe"}, {"rms_z_error", "0.1x"}, {"max_immersion", ""}, {"planing_episodes", "2.5"}}) {
    const fs::path out = dir / fmt::format("edited{}", n++);
    make_sweep_folder(out);
    write(out / "sweep.toml", reference.resolved);
    write(out / "results.csv", reference.results.substr(0, header) + edited(name, cell));
    try {
      run_sweep(plan, out, options);
      ADD_FAILURE() << name << " = '" << cell << "' was resumed";
    } catch (const InputError& e) {
      EXPECT_EQ(e.reason(), "is not a row of this sweep; cannot resume") << name;
    }
  }
  // The row as written resumes, and so does one whose diverging run overflowed a metric.
  for (const std::string& kept : {row, edited("max_abs_delta_f_rate", "inf")}) {
    const fs::path out = dir / fmt::format("kept{}", n++);
    make_sweep_folder(out);
    write(out / "sweep.toml", reference.resolved);
    write(out / "results.csv", reference.results.substr(0, header) + kept);
    EXPECT_EQ(run_sweep(plan, out, options).resumed, 1u) << kept;
  }
  fs::remove_all(dir);
}

// ---- bad input ------------------------------------------------------------------------

TEST(BadInput, UnknownTopLevelKey) {
  EXPECT_EQ(message_of("[gird]\n\"actuator.bandwidth\" = [1]\n"),
            "study.toml: gird: unknown key (expected name, base, set, grid, monte_carlo)");
}

TEST(BadInput, AScenarioFileGivenAsASweepIsNamedSo) {
  EXPECT_EQ(message_of("[actuator]\nbandwidth = 150\n"),
            "study.toml: actuator: [actuator] belongs to a scenario file, not a sweep: run a scenario with `supercav "
            "simulate`, or name it as the sweep's base and put changed keys under [set]");
}

TEST(BadInput, UnknownScenarioKeys) {
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwith\" = [100, 200]\n"),
            "study.toml: actuator.bandwith: unknown key in [grid]: not a scenario key; did you mean actuator.bandwidth?");
  EXPECT_EQ(message_of("[set]\nactuator.speed = 3\n"),
            "study.toml: actuator.speed: unknown key in [set]: not a scenario key; `supercav keys` lists every key");
  EXPECT_EQ(message_of("[set.actuators]\n"),
            "study.toml: actuators: unknown key in [set]: not a scenario key; `supercav keys` lists every key");
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 2\n\"vehicle.mass\" = { uniform = [1, 2] }\n"),
            "study.toml: vehicle.mass: unknown key in [monte_carlo]: not a scenario key; did you mean vehicle.m?");
  EXPECT_EQ(message_of("[monte_carlo]\nrun = 2\n"),
            "study.toml: run: unknown key in [monte_carlo]: not a scenario key; did you mean runs?");
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 2\n\"cavity.noise.amplitude\" = { gaussian = [0.1, 0.02] }\n"),
            "study.toml: cavity.noise.amplitude: unknown 'gaussian' in [monte_carlo]: expected \"per-run\", "
            "{ uniform = [low, high] } or { normal = [mean, standard_deviation] }");
  EXPECT_EQ(message_of("[grid]\n\"maneuver.amplitude\" = { start = 1 }\n"),
            "study.toml: maneuver.amplitude: unknown 'start' in [grid]: expected a list of values or { from, to, count }");
}

TEST(LoadSweep, BaseNamesThePaperOrTheDefaults) {
  EXPECT_EQ(plan_of("base = \"defaults\"\n[grid]\n\"maneuver.amplitude\" = [10]\n").base.noise.amplitude, 0.0);
  EXPECT_EQ(plan_of("base = \"paper\"\n[grid]\n\"maneuver.amplitude\" = [10]\n").base.noise.amplitude, 0.1);
}

TEST(BadInput, EmptyAxis) {
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = []\n"), "study.toml: actuator.bandwidth: empty axis in [grid]");
}

TEST(BadInput, CountBelowOne) {
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = { from = 1, to = 2, count = 0 }\n"),
            "study.toml: actuator.bandwidth: count must be >= 1, got 0");
}

TEST(BadInput, SweepsTooLargeToRunAreRefusedBeforeAnythingIsAllocated) {
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = { from = 1, to = 2, count = 100000000000 }\n"),
            "study.toml: actuator.bandwidth: count must be <= 10000000, got 100000000000");
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 4611686018427387904\nseed = 1\n"),
            "study.toml: monte_carlo.runs: must be <= 10000000, got 4611686018427387904");
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = { from = 100, to = 200, count = 10000 }\n"
                       "\"maneuver.amplitude\" = { from = 1, to = 2, count = 10000 }\n"),
            "study.toml: grid: the sweep has 1e+08 runs; at most 10000000 are allowed");
}

TEST(BadInput, MalformedRangesAndDistributions) {
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = { from = 1, to = 2, step = 0.5 }\n"),
            "study.toml: actuator.bandwidth: unknown range field 'step' (expected from, to, count)");
  EXPECT_EQ(message_of("[grid]\n\"output.decimate\" = { from = 1, to = 2, count = 3 }\n"),
            "study.toml: output.decimate: expected an integer, got 1.5");
  // A value quoted in the file is text, and the message quotes it as written.
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = [\"100\"]\n"),
            "study.toml: actuator.bandwidth: expected a number, got \"100\"");
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = [\"30Hz\"]\n"),
            "study.toml: actuator.bandwidth: expected a number, got \"30Hz\": give the number alone, in rad/s "
            "(30Hz would be 188.5)");
  EXPECT_EQ(message_of("[grid]\n\"controller.planing_compensation\" = [\"true\"]\n"),
            "study.toml: controller.planing_compensation: expected true or false, got \"true\"");
  EXPECT_EQ(message_of("[monte_carlo]\n\"cavity.noise.seed\" = \"per-run\"\n"),
            "study.toml: monte_carlo.runs: missing (how many runs per grid point)");
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 2\n\"actuator.bandwidth\" = \"per-run\"\n"),
            "study.toml: actuator.bandwidth: \"per-run\" applies to seed keys only");
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 2\n\"actuator.bandwidth\" = \"30Hz\"\n"),
            "study.toml: actuator.bandwidth: expected { uniform = [low, high] } or { normal = [mean, sd] }, got \"30Hz\"");
  // Quoted numbers with a unit in bounds get the unit hint too.
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 2\n\"actuator.bandwidth\" = { uniform = [\"30Hz\", 60] }\n"),
            "study.toml: actuator.bandwidth: expected a number, got \"30Hz\": give the number alone, in rad/s "
            "(30Hz would be 188.5)");
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = { from = \"30Hz\", to = 60, count = 2 }\n"),
            "study.toml: actuator.bandwidth.from: expected a number, got \"30Hz\": give the number alone, in rad/s "
            "(30Hz would be 188.5)");
  EXPECT_EQ(message_of("[monte_carlo]\nruns = 2\n\"actuator.bandwidth\" = { uniform = [300, 100] }\n"),
            "study.toml: actuator.bandwidth: uniform needs low <= high, got [300, 100]");
}

TEST(BadInput, KeySweptTwiceOrAlsoSet) {
  EXPECT_EQ(message_of("[grid]\n\"controller.delay_error\" = [0.1]\n[monte_carlo]\nruns = 2\n"
                       "\"controller.delay_error\" = { uniform = [0, 1] }\n"),
            "study.toml: controller.delay_error: is both in [grid] and in [monte_carlo]");
  const std::vector<Override> set{{"controller.delay_error", "0.2"}};
  EXPECT_EQ(message_of("[grid]\n\"controller.delay_error\" = [0.1]\n", set),
            "--set: controller.delay_error: is swept by study.toml; it cannot also be set");
}

TEST(BadInput, ARunThatFailsValidationNamesTheRun) {
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = [100, -5]\n"),
            "study.toml: actuator.bandwidth: must be > 0, got -5 (run 1: actuator.bandwidth = -5)");
}

TEST(BadInput, NothingInAGridIsDroppedOrRepeatedSilently) {
  // An empty inline table once gave a sweep of one run.
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = {}\n"),
            "study.toml: actuator.bandwidth: a range needs from, to and count");
  // Quoted and dotted spellings once gave two axes and a duplicate column.
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = [100]\nactuator.bandwidth = [200]\n"),
            "study.toml: actuator.bandwidth: is given twice (a quoted and a dotted spelling name the same key)");
  EXPECT_EQ(message_of("[grid]\n\"actuator.bandwidth\" = [10, 10, 10.0]\n"),
            "study.toml: actuator.bandwidth: the value 10 appears twice in [grid]");
  EXPECT_EQ(message_of("[grid]\n\"output.decimate\" = [2, 3, 2.0]\n"),
            "study.toml: output.decimate: the value 2 appears twice in [grid]");
}

TEST(BadInput, DeepNestingIsRefusedBeforeParsing) {
  std::string key = "a";
  for (int i = 0; i < 50000; ++i) key += ".a";
  EXPECT_EQ(message_of("[grid]\n" + key + " = [1]\n"), "study.toml: line 2: nested more than 32 levels deep");
}

TEST(Summary, SubnormalMetricsReadBackExactly) {
  // [grid] "vehicle.g" = [1e-300] with no manoeuvre and no noise once failed in std::stod.
  const SweepPlan plan = plan_of(std::string(short_runs) +
                                 "\"maneuver.amplitude\" = 0.0\n\"cavity.noise.amplitude\" = 0.0\n"
                                 "[grid]\n\"vehicle.g\" = [1e-300]\n");
  const std::vector<SweepRow> rows = run_batch(plan, 0, 1, 1);
  const std::string csv = fmt::format("{}\n", fmt::join(result_columns(plan), ",")) + csv_line(rows[0]);
  const auto summary = nlohmann::json::parse(summary_json(plan, csv));
  int subnormal = 0;
  for_each_metric(rows[0].metrics, [&](std::string_view name, auto value) {
    if constexpr (std::is_same_v<decltype(value), double>) {
      if (name == "diverged_at" || name == "invalid_at") return;  // empty cells: no such event
      subnormal += value != 0.0 && std::abs(value) < std::numeric_limits<double>::min();
      EXPECT_EQ(summary["all"]["metrics"][std::string(name)]["max"].get<double>(), value) << name;
    }
  });
  EXPECT_GT(subnormal, 0);
}

TEST(RunSweep, AFinishedSweepResumesWithoutWriting) {
  const fs::path dir = scratch("finished");
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"actuator.bandwidth\" = [100, 200]\n");
  run_sweep(plan, dir / "out", {});
  const auto stamp = [&](const char* name) { return fs::last_write_time(dir / "out" / name); };
  const auto results = stamp("results.csv"), summary = stamp("summary.json"), resolved = stamp("sweep.toml");
  SweepOptions options;
  options.resume = true;
  const SweepOutcome outcome = run_sweep(plan, dir / "out", options);
  EXPECT_EQ(outcome.resumed, 2u);
  EXPECT_EQ(stamp("results.csv"), results);
  EXPECT_EQ(stamp("summary.json"), summary);
  EXPECT_EQ(stamp("sweep.toml"), resolved);
  fs::remove_all(dir);
}

TEST(RunSweep, ASecondSweepOnALockedFolderIsRefused) {
  const fs::path dir = scratch("locked");
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"actuator.bandwidth\" = [100]\n");
  make_sweep_folder(dir / "out");
  const FolderLock held(dir / "out");
  try {
    run_sweep(plan, dir / "out", {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              fmt::format("--out: {}: is in use by process {}; wait for it to finish or choose another --out",
                          (dir / "out").string(), ::getpid()));
  }
  EXPECT_FALSE(fs::exists(dir / "out/results.csv"));
  fs::remove_all(dir);
}

TEST(RunSweep, OnlySweepFoldersAreWrittenInto) {
  const fs::path dir = scratch("foreign_folder");
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"actuator.bandwidth\" = [100]\n");
  fs::create_directories(dir / "mine");
  write(dir / "mine/thesis.tex", "x");
  EXPECT_THROW(run_sweep(plan, dir / "mine", {}), InputError);
  EXPECT_THROW(run_sweep(plan, "", {}), InputError);
  EXPECT_THROW(run_sweep(plan, ".", {}), InputError);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "mine")) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"thesis.tex"});
  fs::remove_all(dir);
}

}  // namespace

namespace {

// results.h5's columns from results.csv text written by hand: each column typed
// by its key or metric, a quoted cell unquoted, an empty diverged_at NaN.
TEST(SweepTree, TypesEveryColumnOfTheResults) {
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"controller.planing_compensation\" = [true, false]\n");
  std::string csv = fmt::format("{}\n", fmt::join(result_columns(plan), ","));
  csv += "0,7,true,false,,,true,,,0.2,0.001,0.002,0.003,0.004,0.1,0,3,10,0.01,0.02,1,2,0,0.5\n";
  csv += "1,8,false,true,0.1,\"a, \"\"b\"\"\",false,0.05,immersion,0.1,0.001,0.002,0.003,0.004,0.1,0,3,10,0.01,0.02,1,2,0,0.5\n";
  const ExportNode tree = sweep_tree(plan, csv, false);
  const ExportNode& results = tree.children[1].second;
  ASSERT_EQ(tree.children[1].first, "results");
  const auto column = [&](std::string_view name) -> const ExportNode::Value& {
    for (const auto& [key, node] : results.children) {
      if (key == name) return node.value;
    }
    throw std::out_of_range(std::string(name));
  };
  EXPECT_EQ(std::get<std::vector<std::int64_t>>(column("seed")), (std::vector<std::int64_t>{7, 8}));
  EXPECT_EQ(std::get<std::vector<bool>>(column("controller.planing_compensation")), (std::vector<bool>{true, false}));
  EXPECT_EQ(std::get<std::vector<bool>>(column("diverged")), (std::vector<bool>{false, true}));
  const auto& diverged_at = std::get<std::vector<double>>(column("diverged_at"));
  EXPECT_TRUE(std::isnan(diverged_at[0]));
  EXPECT_EQ(diverged_at[1], 0.1);
  EXPECT_EQ(std::get<std::vector<std::string>>(column("stop_reason")), (std::vector<std::string>{"", "a, \"b\""}));
  EXPECT_EQ(std::get<std::vector<bool>>(column("valid")), (std::vector<bool>{true, false}));
  EXPECT_EQ(std::get<std::vector<std::string>>(column("invalid_reason")), (std::vector<std::string>{"", "immersion"}));
  EXPECT_EQ(std::get<std::vector<std::int64_t>>(column("planing_episodes")), (std::vector<std::int64_t>{3, 3}));
  EXPECT_EQ(results.children.size(), result_columns(plan).size());
}

TEST(SweepWarnings, ASweptDurationBetweenTwoSteps) {
  EXPECT_EQ(sweep_warnings(plan_of("[grid]\n\"simulation.duration\" = [0.2, 0.20005, 0.30005]\n")),
            std::vector<std::string>{"simulation.duration: 0.20005 s is not a whole number of steps of simulation.dt "
                                     "= 0.0001 s; the run ends at the next step, t = 0.2001 s (a swept point)"});
  EXPECT_TRUE(sweep_warnings(plan_of("[grid]\n\"simulation.duration\" = [0.2, 0.3]\n")).empty());
  // A step that does not divide the base's duration.
  EXPECT_EQ(sweep_warnings(plan_of("[set]\n\"simulation.duration\" = 0.1\n[grid]\n\"simulation.dt\" = [1e-4, 3e-4]\n")).size(),
            1u);
}

TEST(SweepWarnings, ADrawnDurationOrStep) {
  EXPECT_EQ(sweep_warnings(plan_of("[monte_carlo]\nruns = 2\n\"simulation.duration\" = { uniform = [0.1, 0.2] }\n")),
            std::vector<std::string>{"simulation.duration: drawn, so simulation.duration is almost never a whole "
                                     "number of a run's steps; each run ends at its first step at or after it"});
  EXPECT_EQ(sweep_warnings(plan_of("[set]\n\"simulation.duration\" = 0.1\n[monte_carlo]\nruns = 2\n"
                                   "\"simulation.dt\" = { uniform = [1e-4, 2e-4] }\n")),
            std::vector<std::string>{"simulation.dt: drawn, so simulation.duration is almost never a whole number of "
                                     "a run's steps; each run ends at its first step at or after it"});
  // A gridded step under a drawn duration: the drawn warning alone, not a point no run flies.
  EXPECT_EQ(sweep_warnings(plan_of("[set]\n\"simulation.duration\" = 0.01\n[grid]\n\"simulation.dt\" = [1e-4, 1.5e-4]\n"
                                   "[monte_carlo]\nruns = 1\n\"simulation.duration\" = { uniform = [0.01, 0.02] }\n"))
                .size(),
            1u);
  // Both drawn: one warning names both.
  EXPECT_EQ(sweep_warnings(plan_of("[monte_carlo]\nruns = 2\n\"simulation.duration\" = { uniform = [0.1, 0.2] }\n"
                                   "\"simulation.dt\" = { uniform = [1e-4, 2e-4] }\n")),
            std::vector<std::string>{"simulation.duration, simulation.dt: drawn, so simulation.duration is almost "
                                     "never a whole number of a run's steps; each run ends at its first step at or "
                                     "after it"});
}

TEST(SweepWarnings, RepetitionsThatDrawNothingThatChangesARun) {
  const std::string runs = std::string(short_runs) + "[monte_carlo]\nruns = 3\nseed = 5\n";
  EXPECT_EQ(sweep_warnings(plan_of(runs)),
            std::vector<std::string>{"monte_carlo.runs: the 3 runs of each grid point are the same run: nothing is "
                                     "drawn (\"cavity.noise.seed\" = \"per-run\" gives each its own wall noise)"});
  const std::string seeds = runs + "\"cavity.noise.seed\" = \"per-run\"\n";
  EXPECT_TRUE(sweep_warnings(plan_of(seeds)).empty());
  const std::string quiet = std::string(short_runs) + "\"cavity.noise.amplitude\" = 0.0\n[monte_carlo]\nruns = 3\n"
                            "\"cavity.noise.seed\" = \"per-run\"\n";
  EXPECT_EQ(sweep_warnings(plan_of(quiet)),
            std::vector<std::string>{"monte_carlo.runs: the 3 runs of each grid point are the same run: "
                                     "cavity.noise.amplitude = 0, so noise seeds change nothing"});
  // Noise that a grid or a draw brings, or another drawn key, makes the runs differ.
  EXPECT_TRUE(sweep_warnings(plan_of(quiet + "\"actuator.bandwidth\" = { uniform = [150.0, 250.0] }\n")).empty());
  EXPECT_TRUE(sweep_warnings(plan_of(quiet + "[grid]\n\"cavity.noise.amplitude\" = [0.0, 0.1]\n")).empty());
  // A grid of no noise at all over a noisy base.
  const std::string noisy_base = std::string(short_runs) + "[grid]\n\"cavity.noise.amplitude\" = [0.0]\n"
                                 "[monte_carlo]\nruns = 3\n\"cavity.noise.seed\" = \"per-run\"\n";
  EXPECT_EQ(sweep_warnings(plan_of(noisy_base)),
            std::vector<std::string>{"monte_carlo.runs: the 3 runs of each grid point are the same run: "
                                     "cavity.noise.amplitude = 0, so noise seeds change nothing"});
  EXPECT_TRUE(sweep_warnings(plan_of(std::string(short_runs))).empty());
  EXPECT_EQ(sweep_warnings(plan_of("base = \"defaults\"\n" + runs)),
            std::vector<std::string>{"monte_carlo.runs: the 3 runs of each grid point are the same run: nothing is "
                                     "drawn, and cavity.noise.amplitude = 0"});
}

TEST(SweepWarnings, ASweptDecimationWithoutTrajectories) {
  const SweepPlan plan = plan_of(std::string(short_runs) + "[grid]\n\"output.decimate\" = [1, 10]\n");
  EXPECT_EQ(sweep_warnings(plan),
            std::vector<std::string>{"output.decimate: swept, but it thins only trajectories, and the rows hold "
                                     "metrics, which every step feeds, so every value gives the same metrics (only "
                                     "supercav sweep --format hdf5 --trajectories keeps trajectories)"});
  EXPECT_TRUE(sweep_warnings(plan, true).empty());
}

TEST(SweepWarnings, ASweptKeyThatNoRunsControllerReads) {
  const std::string horizon = "controller.receding_horizon.horizon: has no effect: only controller.type = "
                              "\"receding_horizon\" reads it";
  const std::string grid = std::string(short_runs) + "[grid]\n\"controller.receding_horizon.horizon\" = [0.1, 0.2]\n";
  EXPECT_EQ(sweep_warnings(plan_of(grid)), std::vector<std::string>{horizon});
  // Flown by some runs of the grid: no warning.
  EXPECT_TRUE(sweep_warnings(plan_of(grid + "\"controller.type\" = [\"feedback_linearizing\", \"receding_horizon\"]\n"))
                  .empty());
  // The base's setting counts once, and only when no run flies its type.
  const std::string set = std::string(short_runs) + "\"controller.receding_horizon.horizon\" = 0.2\n";
  EXPECT_EQ(sweep_warnings(plan_of(set + "[grid]\n\"controller.delay_error\" = [0.0, 0.1]\n")),
            std::vector<std::string>{horizon});
  EXPECT_TRUE(
      sweep_warnings(plan_of(set + "[grid]\n\"controller.type\" = [\"receding_horizon\", \"feedback_linearizing\"]\n"))
          .empty());
  // The base's other warnings stay, unless the runs override the key.
  // ([set] gives the nominal value of a swept key; the grid's values fly.)
  const std::string hertz = std::string(short_runs) + "\"actuator.bandwidth\" = 30.0\n";
  EXPECT_EQ(sweep_warnings(plan_of(hertz)).size(), 1u);
  EXPECT_TRUE(sweep_warnings(plan_of(hertz + "[grid]\n\"actuator.bandwidth\" = [150.0, 200.0]\n")).empty());
}

TEST(SweepWarnings, ADurationBetweenStepsOfTheBaseOnlyWhenTheRunsFlyItsStep) {
  const std::string base = "[set]\n\"simulation.duration\" = 0.2\n\"simulation.dt\" = 0.00015\n";
  ASSERT_EQ(sweep_warnings(plan_of(base)).size(), 1u);
  EXPECT_TRUE(sweep_warnings(plan_of(base)).at(0).starts_with("simulation.duration: 0.2 s is not a whole number"));
  EXPECT_TRUE(sweep_warnings(plan_of(base + "[grid]\n\"simulation.dt\" = [0.0001, 0.0002]\n")).empty());
  EXPECT_TRUE(sweep_warnings(plan_of(base + "[grid]\n\"simulation.duration\" = [0.3, 0.6]\n")).empty());
}

TEST(SweepWarnings, AnAxisWhoseLargestValueReadsAsAnotherUnit) {
  const std::string grid = std::string(short_runs) + "[grid]\n\"actuator.bandwidth\" = [30.0, 20.0, 31.0]\n";
  Scenario thirty_one = paper_scenario();
  thirty_one.actuator.bandwidth = 31.0;
  ASSERT_EQ(unit_warnings(thirty_one, true).size(), 1u);
  const std::string hertz = unit_warnings(thirty_one, true)[0] + " (the largest of the 3 swept values)";
  EXPECT_EQ(sweep_warnings(plan_of(grid)), std::vector<std::string>{hertz});
  // A study that reaches down into slow bandwidths from fast ones does not.
  EXPECT_TRUE(sweep_warnings(plan_of(std::string(short_runs) + "[grid]\n\"actuator.bandwidth\" = [30.0, 400.0]\n"))
                  .empty());
  // Per cent for a fraction: the largest value is the one that reads as a percentage.
  const std::vector<std::string> percent =
      sweep_warnings(plan_of(std::string(short_runs) + "[grid]\n\"controller.delay_error\" = [0.0, 10.0, 20.0]\n"));
  ASSERT_EQ(percent.size(), 1u);
  EXPECT_TRUE(percent[0].starts_with("controller.delay_error: 20 makes")) << percent[0];
  // The bandwidth check compares with the paper law's tracking poles: none when no run flies that law.
  EXPECT_TRUE(sweep_warnings(plan_of(grid + "\"controller.type\" = [\"receding_horizon\"]\n")).empty());
  EXPECT_EQ(sweep_warnings(plan_of(grid + "\"controller.type\" = [\"receding_horizon\", \"feedback_linearizing\"]\n")),
            std::vector<std::string>{hertz});
}

TEST(SweepWarnings, ADrawnKeyWhoseRangeReadsAsAnotherUnit) {
  const std::string drawn = std::string(short_runs) + "[monte_carlo]\nruns = 4\n";
  Scenario thirty = paper_scenario();
  thirty.actuator.bandwidth = 30.0;
  ASSERT_EQ(unit_warnings(thirty, true).size(), 1u);
  // A uniform range typed in hertz: its upper end reads as hertz.
  EXPECT_EQ(sweep_warnings(plan_of(drawn + "\"actuator.bandwidth\" = { uniform = [20.0, 30.0] }\n")),
            std::vector<std::string>{unit_warnings(thirty, true)[0] + " (the upper end of its uniform range)"});
  EXPECT_TRUE(sweep_warnings(plan_of(drawn + "\"actuator.bandwidth\" = { uniform = [30.0, 300.0] }\n")).empty());
  // A normal draw in per cent: two standard deviations above its mean read as a
  // percentage, whether the mean does or not.
  for (const auto& [draw, value] : {std::pair{"[10.0, 0.5]", "11"}, std::pair{"[0.0, 10.0]", "20"}}) {
    const std::vector<std::string> percent =
        sweep_warnings(plan_of(drawn + fmt::format("\"controller.delay_error\" = {{ normal = {} }}\n", draw)));
    ASSERT_EQ(percent.size(), 1u) << draw;
    EXPECT_TRUE(percent[0].starts_with(fmt::format("controller.delay_error: {} makes", value))) << percent[0];
    EXPECT_TRUE(percent[0].ends_with(" (the mean plus two standard deviations of its normal draw)")) << percent[0];
  }
  EXPECT_TRUE(sweep_warnings(plan_of(drawn + "\"controller.delay_error\" = { normal = [0.1, 0.05] }\n")).empty());
  // Two deviations past the largest double are no value to check: no warning, and no refusal.
  // (The draws of this seed are finite; 2 * 0.9e308 is not.)
  EXPECT_TRUE(sweep_warnings(plan_of(drawn + "\"maneuver.hold\" = { normal = [1.0, 0.9e308] }\n")).empty());
}

}  // namespace

#pragma once
/// Parameter sweeps and Monte Carlo studies: a sweep file expands into numbered
/// runs, each a scenario with its own deterministic seed (docs/studies.md).

#include "supercav/scenario.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// A parsed, validated sweep file.
struct SweepPlan {
  std::string source;                         ///< file name for messages
  Scenario base;                              ///< base scenario with [set] and --set applied
  std::vector<std::string> parameter_keys;    ///< swept and sampled keys, in file order
  // Further members are the implementation's (grid axes, Monte Carlo settings, ...).
};

/// Reads a sweep file; `base` is resolved relative to the file; `overrides`
/// (from --set) take precedence over the file's [set]. Throws InputError.
SweepPlan load_sweep(const std::filesystem::path& file, std::span<const Override> overrides = {});

/// Same from TOML text; `base_dir` resolves a relative `base`.
SweepPlan parse_sweep(std::string_view toml_text, std::string_view source,
                      const std::filesystem::path& base_dir, std::span<const Override> overrides = {});

/// Number of runs: grid points times Monte Carlo repetitions.
std::size_t run_count(const SweepPlan& plan);

/// One run of the sweep: its index, seed, the values of `parameter_keys` and the scenario.
struct SweepRun {
  std::size_t index;
  std::uint64_t seed;
  std::vector<FieldValue> parameters;
  Scenario scenario;
};

/// Run `index` (0-based) of the plan; depends only on the plan and the index.
SweepRun sweep_run(const SweepPlan& plan, std::size_t index);

/// One result row: run, seed, parameter values and the run's metrics.
struct SweepRow {
  std::size_t run;
  std::uint64_t seed;
  std::vector<FieldValue> parameters;
  Metrics metrics;
};

/// Simulates runs [first, first + count) on `threads` threads (0: all cores) and
/// returns their rows in run order. Diverged runs are rows, never errors.
std::vector<SweepRow> run_batch(const SweepPlan& plan, std::size_t first, std::size_t count,
                                unsigned threads = 0);

/// Column names of results.csv: run, seed, parameter keys, then every metric.
std::vector<std::string> result_columns(const SweepPlan& plan);

}  // namespace supercav

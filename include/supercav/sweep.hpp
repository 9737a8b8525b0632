#pragma once
/// Parameter sweeps and Monte Carlo studies: a sweep file expands into numbered
/// runs, each a scenario with its own deterministic seed (docs/studies.md).

#include "supercav/export.hpp"
#include "supercav/scenario.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// One [grid] axis: a scenario key and the values it takes, in file order.
/// A range `{ from = a, to = b, count = n }` is expanded to
/// v_i = (a (n-1-i) + b i) / (n-1), i = 0..n-1 (n = 1 gives a), each snapped to
/// the shortest decimal within 8 ulps of max(|a|, |b|): both ends are exact and
/// decimal steps give the decimals one would type (-0.8 to 0.8 in 33 values
/// gives -0.2, not -0.19999999999999996).
struct GridAxis {
  std::string key;
  std::vector<FieldValue> values;
};

/// How a [monte_carlo] key is drawn for each run.
struct Distribution {
  enum class Kind {
    per_run_seed,  ///< "per-run": the run's own seed (seed keys only)
    uniform,       ///< { uniform = [low, high] }
    normal,        ///< { normal = [mean, standard_deviation] }
  };
  Kind kind = Kind::per_run_seed;
  double first = 0.0;   ///< low or mean
  double second = 0.0;  ///< high or standard deviation
};

/// A [monte_carlo] key and its distribution.
struct SampledKey {
  std::string key;
  Distribution distribution;
};

/// A parsed, validated sweep file.
///
/// Runs are numbered grid point by grid point (the first axis varies slowest, the
/// last fastest), each grid point repeated `repetitions` times in a row:
/// index = grid_point * repetitions + repetition.
struct SweepPlan {
  std::string source;                         ///< file name for messages
  Scenario base;                              ///< base scenario with [set] and --set applied
  std::vector<std::string> parameter_keys;    ///< swept and sampled keys, in file order
  std::string name = "sweep";                 ///< the file's stem: default output folder
  std::vector<GridAxis> grid;                 ///< [grid] axes, in file order
  std::size_t repetitions = 1;                ///< [monte_carlo] runs per grid point
  std::uint64_t seed = 0;                     ///< [monte_carlo] seed, from which every run seed derives
  std::vector<SampledKey> sampled;            ///< [monte_carlo] keys, in file order
};

/// Reads a sweep file; `base` is resolved relative to the file; `overrides`
/// (from --set) take precedence over the file's [set]. Every run's scenario is
/// validated, so a plan that loads has only valid runs. Throws InputError
/// ("file: key: reason") for unknown keys, empty axes, count < 1, keys that are
/// not scenario keys, a --set on a swept key and runs that fail validation.
SweepPlan load_sweep(const std::filesystem::path& file, std::span<const Override> overrides = {});

/// Same from TOML text; `base_dir` resolves a relative `base`.
SweepPlan parse_sweep(std::string_view toml_text, std::string_view source,
                      const std::filesystem::path& base_dir, std::span<const Override> overrides = {});

/// Number of runs: grid points times Monte Carlo repetitions.
std::size_t run_count(const SweepPlan& plan);

/// The plan's one-line warnings: the base scenario's flight_warnings that
/// hold for every controller type the runs fly, except those of keys the runs
/// sweep or sample (and its duration's when the runs sweep dt); the
/// unit_warnings of each [grid] axis' largest value, of each [monte_carlo]
/// uniform range's upper end and of each normal draw's mean plus two standard
/// deviations (a bandwidth typed in hertz); and the swept or sampled keys
/// that only a type no run flies reads; and [monte_carlo] repetitions that
/// draw nothing that changes a run (no key, or a noise seed without noise);
/// and a swept output.decimate when the sweep does not `keeps_trajectories`.
std::vector<std::string> sweep_warnings(const SweepPlan& plan, bool keeps_trajectories = false);

/// Seed of run `index`: the (index+1)-th output of splitmix64 started at
/// `sweep_seed` (Steele, Lea, Flood 2014), shifted right by one bit so that it fits
/// a non-negative int64 (noise seeds, CSV readers). Neighbouring indices give
/// unrelated seeds, and a run's seed does not depend on which thread runs it.
std::uint64_t run_seed(std::uint64_t sweep_seed, std::size_t index);

/// One run of the sweep: its index, seed, the values of `parameter_keys` and the scenario.
struct SweepRun {
  std::size_t index;
  std::uint64_t seed;
  std::vector<FieldValue> parameters;
  Scenario scenario;
};

/// Run `index` (0-based) of the plan; depends only on the plan and the index.
/// Sampled keys draw from a splitmix64 stream started at the run seed, one draw
/// per uniform key and two per normal key (Box-Muller), in file order.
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
/// Throws std::out_of_range when the runs reach past run_count(plan).
std::vector<SweepRow> run_batch(const SweepPlan& plan, std::size_t first, std::size_t count,
                                unsigned threads = 0);

/// Column names of results.csv: run, seed, parameter keys, then every metric.
std::vector<std::string> result_columns(const SweepPlan& plan);

/// The results.csv line of `row` (with its newline): booleans as true/false,
/// numbers in their shortest exact form, diverged_at empty for a run that did
/// not diverge.
std::string csv_line(const SweepRow& row);

/// The plan as a self-contained sweep file: every scenario key of the base in
/// [set], grid axes as explicit lists, [monte_carlo] as given. Sweeping it gives
/// the same rows; `resume` uses it to recognise its own output folder.
std::string resolved_sweep_toml(const SweepPlan& plan);

/// Whether two resolved sweep files describe the same sweep: its name and
/// runs, all but their header comment, which names the file as typed
/// (./mc.toml, an absolute path or a sweep folder's own sweep.toml, which
/// carries the name, are the same sweep).
bool same_sweep_runs(std::string_view resolved, std::string_view other);

/// summary.json from the text of a complete results.csv: counts and mean / min /
/// max of every numeric metric over all runs, and the same per value of every
/// grid axis. Statistics include diverged runs (their metrics cover the time
/// before divergence); diverged_at is summarised over diverged runs only.
std::string summary_json(const SweepPlan& plan, std::string_view results_csv);

/// results.h5's tree from the text of a complete results.csv: name, results
/// (one column per results.csv column: numbers as doubles, diverged_at NaN for
/// runs that finished; integers as int64; flags as booleans; text as strings),
/// units (of each column; "-" for run and seed), sweep_toml (the resolved plan)
/// and, with `trajectories`, runs: one group per run ("run_0042") with the tree
/// of `supercav simulate --format hdf5`. The trajectories are simulated again
/// from the plan (runs are deterministic), one after another, and the whole
/// tree is held in memory.
ExportNode sweep_tree(const SweepPlan& plan, std::string_view results_csv, bool trajectories);

/// Progress of a running sweep, reported after each chunk.
struct SweepProgress {
  std::size_t done;             ///< runs in results.csv, including resumed ones
  std::size_t total;            ///< run_count(plan)
  std::size_t done_this_time;   ///< runs simulated by this call
  double elapsed;               ///< s since this call started
};

/// How `run_sweep` runs.
struct SweepOptions {
  unsigned threads = 0;          ///< 0: all cores
  bool resume = false;           ///< finish the sweep already in the folder
  std::size_t chunk_runs = 0;    ///< runs per committed chunk; 0: 64 per thread
  bool hdf5 = false;             ///< also write results.h5 (sweep_tree) when done
  bool trajectories = false;     ///< results.h5 holds every run's trajectory
  std::function<void(const SweepProgress&)> on_progress;  ///< called after each chunk
};

/// What `run_sweep` did.
struct SweepOutcome {
  std::size_t total = 0;       ///< runs in the sweep
  std::size_t resumed = 0;     ///< rows found in the folder and kept
  std::size_t diverged = 0;    ///< diverged runs among all rows
  unsigned threads = 0;        ///< threads used
  double elapsed = 0.0;        ///< s
};

/// Runs the sweep into `dir`: sweep.toml (the resolved plan) first, then
/// results.csv grown chunk by chunk (each chunk written and fsync'ed before the
/// next starts), finally results.csv rewritten sorted by run, summary.json and,
/// with `hdf5`, results.h5.
///
/// Without `resume`, a folder that already holds a results.csv is refused. With
/// `resume`, the folder's sweep.toml must match the plan; complete rows are kept,
/// a partial last line (a killed process) is dropped, and only the missing run
/// indices are simulated, so the result equals an uninterrupted sweep. Throws
/// InputError for a refused folder or unreadable results, before writing anything.
SweepOutcome run_sweep(const SweepPlan& plan, const std::filesystem::path& dir, const SweepOptions& options);

}  // namespace supercav

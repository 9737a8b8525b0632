#pragma once
/// Stability boundaries: bisection on one scenario key for the value where runs
/// stop tracking the manoeuvre, e.g. the slowest actuator that still stabilises
/// (docs/studies.md).

#include "supercav/sweep.hpp"

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// When a run counts as tracking the manoeuvre.
struct TrackingCriterion {
  /// m: limit on max |z - z_ref|. 5 cm is above the nominal gap (3.9 cm) and ten
  /// times the worst error of a tracking paper run, yet well below the errors of
  /// runs that lose the manoeuvre without diverging (decimetres).
  double max_z_error = 0.05;
  /// Count runs that leave the validity envelope as tracking too (by default
  /// such a run does not track: its numbers are outside what the model describes).
  bool allow_invalid = false;
};

/// True when the run did not diverge, max |z - z_ref| < criterion.max_z_error
/// and (unless allow_invalid) it stayed inside the validity envelope.
bool tracks(const Metrics& metrics, const TrackingCriterion& criterion);

/// The verdict at one value of the searched key.
struct BoundaryEvaluation {
  double value = 0.0;
  bool stable = false;
  double tracking_fraction = 0.0;  ///< share of `runs` that track
  /// One row per noise seed (one row without seeds); parameters[0] is the noise seed.
  std::vector<SweepRow> runs;
};

/// Outcome of a bisection.
struct BoundaryResult {
  double boundary = 0.0;   ///< midpoint of the final bracket
  double stable = 0.0;     ///< stable end of the final bracket
  double unstable = 0.0;   ///< unstable end of the final bracket
  std::vector<BoundaryEvaluation> evaluations;  ///< in evaluation order, the two ends first
};

/// Bisection on [from, to]: evaluates both ends, which must differ in
/// stability, then halves the bracket until |stable - unstable| <= tolerance
/// (or the midpoint no longer differs from an end in double precision). Assumes
/// one boundary inside; with several it finds one of them. Throws
/// InputError(source, key, ...) when from == to, tolerance <= 0 or both ends
/// are alike.
BoundaryResult bisect_boundary(double from, double to, double tolerance,
                               const std::function<BoundaryEvaluation(double)>& evaluate,
                               std::string_view source, std::string_view key);

/// A tracking-boundary search over one real-valued scenario key.
struct BoundarySearch {
  std::string key;
  double from = 0.0;
  double to = 0.0;
  std::optional<double> tolerance;  ///< in the key's unit; default |to - from| / 1000
  std::size_t seeds = 0;            ///< 0: one run with the scenario's own noise seed
  double stable_fraction = 1.0;     ///< with seeds: share of runs that must track, in (0, 1]
  TrackingCriterion criterion;
  unsigned threads = 0;             ///< for the seeded runs of one value; 0: all cores
  /// Called after each evaluated value (progress on a terminal, say).
  std::function<void(const BoundaryEvaluation&)> on_evaluation;
};

/// What a search of `scenario` may not do as the user meant, as warnings: a
/// searched key the runs do not read (unread_key_warning), and --seeds on a
/// scenario without wall noise, where every seed flies the same run.
std::vector<std::string> boundary_warnings(const Scenario& scenario, const BoundarySearch& search);

/// Finds where runs of `scenario` stop tracking as `search.key` goes from
/// `from` to `to`. With seeds, each value runs N times with noise seeds
/// run_seed(scenario.noise.seed, k), k = 0..N-1, and is stable when at least
/// `stable_fraction` of them track. Throws InputError (source `source` or the
/// option's name) for an unknown or non-real key, bad options, an invalid
/// scenario at an evaluated value, or a bracket that does not bracket.
BoundaryResult find_tracking_boundary(const Scenario& scenario, std::string_view source,
                                      const BoundarySearch& search);

/// The result as {key, boundary, bracket: [stable, unstable], criterion,
/// evaluations: [{value, stable, tracking_fraction, metrics: [{noise_seed, ...metrics.json}]}]}.
nlohmann::ordered_json boundary_json(const BoundarySearch& search, const BoundaryResult& result);

}  // namespace supercav

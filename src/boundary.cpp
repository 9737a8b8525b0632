#include "supercav/boundary.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/input_checks.hpp"
#include "supercav/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace supercav {

namespace {

[[noreturn]] void fail(std::string_view source, std::string_view key, std::string reason) {
  throw InputError(std::string(source), std::string(key), std::move(reason));
}

// The runs of one value as a sweep: a one-value grid over the noise seed without
// seeds, a per-run noise seed with them; either way parameters[0] is the noise seed.
SweepPlan evaluation_plan(const Scenario& scenario, std::string_view source, const BoundarySearch& search,
                          double value) {
  SweepPlan plan;
  plan.source = std::string(source);
  plan.name = "boundary";
  plan.base = scenario;
  set_field(plan.base, search.key, value, source);
  if (auto problem = find_problem(plan.base, ScenarioUse::flown)) {
    fail(source, problem->key, fmt::format("{} (at {} = {})", problem->reason, search.key, value));
  }
  plan.parameter_keys = {std::string(noise_seed_key)};
  if (search.seeds == 0) {
    plan.grid = {{std::string(noise_seed_key), {static_cast<std::int64_t>(scenario.noise.seed)}}};
  } else {
    plan.repetitions = search.seeds;
    plan.seed = scenario.noise.seed;
    plan.sampled = {{std::string(noise_seed_key), {Distribution::Kind::per_run_seed, 0.0, 0.0}}};
  }
  return plan;
}

void check_search(const Scenario& scenario, const BoundarySearch& search) {
  if (!is_scenario_key(search.key)) {
    fail("--key", search.key, "not a scenario key; " + key_suggestion(search.key));
  }
  if (const auto value = get_field(scenario, search.key); value && !std::holds_alternative<double>(*value)) {
    fail("--key", search.key, "a boundary search needs a real-valued key");
  }
  // Bisection midpoints are almost never multiples of dt, so every search would fail halfway.
  if (search.key == "controller.sample_time") {
    fail("--key", search.key, "takes only multiples of simulation.dt, which bisection cannot respect");
  }
  if (search.seeds > 0 && !(search.stable_fraction > 0.0 && search.stable_fraction <= 1.0)) {
    fail("boundary", "--stable-fraction", fmt::format("must be in (0, 1], got {}", search.stable_fraction));
  }
  if (!(search.criterion.max_z_error > 0.0)) {
    fail("boundary", "--max-z-error", fmt::format("must be > 0, got {}", search.criterion.max_z_error));
  }
}

}  // namespace

bool tracks(const Metrics& metrics, const TrackingCriterion& criterion) {
  return !metrics.diverged && metrics.max_abs_z_error < criterion.max_z_error &&
         (criterion.allow_invalid || metrics.valid);
}

BoundaryResult bisect_boundary(double from, double to, double tolerance,
                               const std::function<BoundaryEvaluation(double)>& evaluate, std::string_view source,
                               std::string_view key) {
  if (!(std::isfinite(from) && std::isfinite(to))) {
    fail(source, key, fmt::format("--from and --to must be finite numbers, got {} and {}", from, to));
  }
  if (from == to) fail(source, key, fmt::format("--from and --to must differ, got {} twice", from));
  if (!std::isfinite(to - from)) {
    fail(source, key, fmt::format("--from {} and --to {} are too far apart: their difference overflows", from, to));
  }
  if (!(tolerance > 0.0)) fail("boundary", "--tol", fmt::format("must be > 0, got {}", tolerance));
  // Else the search would stop after the two ends, and report the middle of --from and --to.
  if (tolerance >= std::abs(to - from)) {
    fail("boundary", "--tol",
         fmt::format("must be narrower than the bracket, |to - from| = {}, got {}", std::abs(to - from), tolerance));
  }

  BoundaryResult result;
  result.evaluations.push_back(evaluate(from));
  result.evaluations.push_back(evaluate(to));
  const BoundaryEvaluation& a = result.evaluations[0];
  const BoundaryEvaluation& b = result.evaluations[1];
  if (a.stable == b.stable) {
    fail(source, key,
         fmt::format("--from {} and --to {} are both {} (tracking fractions {:.3g} and {:.3g}); "
                     "they do not bracket a boundary",
                     from, to, a.stable ? "stable" : "unstable", a.tracking_fraction, b.tracking_fraction));
  }
  double stable = a.stable ? from : to;
  double unstable = a.stable ? to : from;
  for (;;) {
    const double middle = 0.5 * (stable + unstable);
    if (std::abs(stable - unstable) <= tolerance || middle == stable || middle == unstable) break;
    result.evaluations.push_back(evaluate(middle));
    (result.evaluations.back().stable ? stable : unstable) = middle;
  }
  result.boundary = 0.5 * (stable + unstable);
  result.stable = stable;
  result.unstable = unstable;
  return result;
}

std::vector<std::string> boundary_warnings(const Scenario& scenario, const BoundarySearch& search) {
  std::vector<std::string> warnings;
  const std::array flown = {scenario.controller.type};
  if (std::optional<std::string> warning = unread_key_warning(scenario, search.key, flown)) {
    warnings.push_back(std::move(*warning));
  }
  const std::optional<std::string> seeds_idle =
      why_seeds_fly_one_run(scenario.noise, search.key == noise_amplitude_key);
  if (search.seeds > 1 && seeds_idle) {
    warnings.push_back(fmt::format("{}: --seeds {} repeats each value's run {} times", *seeds_idle, search.seeds,
                                   search.seeds));
  }
  return warnings;
}

BoundaryResult find_tracking_boundary(const Scenario& scenario, std::string_view source,
                                      const BoundarySearch& search) {
  check_search(scenario, search);
  const auto evaluate = [&](double value) {
    const SweepPlan plan = evaluation_plan(scenario, source, search, value);
    BoundaryEvaluation evaluation;
    evaluation.value = value;
    evaluation.runs = run_batch(plan, 0, run_count(plan), search.threads);
    const auto tracking = std::count_if(evaluation.runs.begin(), evaluation.runs.end(),
                                        [&](const SweepRow& row) { return tracks(row.metrics, search.criterion); });
    evaluation.tracking_fraction = static_cast<double>(tracking) / static_cast<double>(evaluation.runs.size());
    evaluation.stable = search.seeds == 0 ? tracking == 1 : evaluation.tracking_fraction >= search.stable_fraction;
    if (search.on_evaluation) search.on_evaluation(evaluation);
    return evaluation;
  };
  const double tolerance = search.tolerance.value_or(std::abs(search.to - search.from) / 1000.0);
  return bisect_boundary(search.from, search.to, tolerance, evaluate, source, search.key);
}

nlohmann::ordered_json boundary_json(const BoundarySearch& search, const BoundaryResult& result) {
  nlohmann::ordered_json evaluations = nlohmann::ordered_json::array();
  for (const BoundaryEvaluation& e : result.evaluations) {
    nlohmann::ordered_json metrics = nlohmann::ordered_json::array();
    for (const SweepRow& row : e.runs) {
      nlohmann::ordered_json run{{"noise_seed", std::get<std::int64_t>(row.parameters[0])}};
      run.update(metrics_json(row.metrics));
      metrics.push_back(std::move(run));
    }
    evaluations.push_back({{"value", e.value},
                           {"stable", e.stable},
                           {"tracking_fraction", e.tracking_fraction},
                           {"metrics", std::move(metrics)}});
  }
  return {{"key", search.key},
          {"boundary", result.boundary},
          {"bracket", {result.stable, result.unstable}},
          {"criterion",
           {{"max_z_error", search.criterion.max_z_error},
            {"allow_invalid", search.criterion.allow_invalid},
            {"seeds", search.seeds},
            {"stable_fraction", search.seeds ? search.stable_fraction : 1.0}}},
          {"evaluations", std::move(evaluations)}};
}

}  // namespace supercav

#include "supercav/sweep.hpp"

#include "supercav/input_checks.hpp"
#include "supercav/io.hpp"
#include "supercav/number_text.hpp"
#include "sweep_internal.hpp"
#include "toml_input.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>

// The plan: a sweep file parsed, checked and expanded into numbered runs.

namespace supercav {

namespace fs = std::filesystem;
using namespace sweep_detail;

namespace {

// splitmix64 (Steele, Lea, Flood 2014): a 64-bit counter through a strong
// finaliser. Chosen because output k is computable directly, so a run's seed
// needs no state shared between threads.
constexpr std::uint64_t splitmix_gamma = 0x9e3779b97f4a7c15ULL;

std::uint64_t splitmix_finalise(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return splitmix_finalise(state_ += splitmix_gamma); }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

// What a scenario key holds, as far as sweep values are concerned.
enum class KeyKind { real, integer, boolean, text };

KeyKind key_kind(const Scenario& base, std::string_view key) {
  const std::optional<FieldValue> value = get_field(base, key);
  if (!value) return KeyKind::real;  // only optional doubles can be unset
  if (std::holds_alternative<bool>(*value)) return KeyKind::boolean;
  if (std::holds_alternative<std::int64_t>(*value)) return KeyKind::integer;
  if (std::holds_alternative<std::string>(*value)) return KeyKind::text;
  return KeyKind::real;
}

// A number for scenario key `key`, or for its `part` ("from" of a range) when given.
double require_number(const toml::node& node, std::string_view source, std::string_view key,
                      std::string_view part = {}) {
  const std::string named = part.empty() ? std::string(key) : fmt::format("{}.{}", key, part);
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  if (const auto* d = node.as_floating_point()) {
    if (!std::isfinite(d->get())) fail(source, named, fmt::format("must be finite, got {}", d->get()));
    return d->get();
  }
  if (const auto* text = node.as_string()) fail(source, named, not_a_number_reason(text->get(), key));
  fail(source, named, "expected a number");
}

// The value converted to the key's type, so that rows, summary and the
// resolved file spell it the same way whichever literal the file used.
FieldValue normalise(const FieldValue& value, KeyKind kind, std::string_view source, std::string_view key) {
  // As the file spells it: "100" in quotes is text, not the number it reads as.
  const std::string text = toml_value_text(value);
  if (kind == KeyKind::boolean) {
    if (!std::holds_alternative<bool>(value)) fail(source, key, fmt::format("expected true or false, got {}", text));
    return value;
  }
  if (kind == KeyKind::text) {
    if (!std::holds_alternative<std::string>(value)) fail(source, key, fmt::format("expected a name, got {}", text));
    return value;
  }
  if (kind == KeyKind::integer) {
    if (std::holds_alternative<std::int64_t>(value)) return value;
    const auto* d = std::get_if<double>(&value);
    if (!d || std::nearbyint(*d) != *d || std::abs(*d) >= 0x1.0p62) {
      fail(source, key, fmt::format("expected an integer, got {}", text));
    }
    return static_cast<std::int64_t>(*d);
  }
  if (const auto* i = std::get_if<std::int64_t>(&value)) return static_cast<double>(*i);
  const auto* d = std::get_if<double>(&value);
  if (!d) fail(source, key, not_a_number_reason(value, key));
  if (!std::isfinite(*d)) fail(source, key, fmt::format("must be finite, got {}", text));
  return value;
}

// What a value in each section may be, for a table that is none of them.
std::string_view expected_value(std::string_view section) {
  if (section == "grid") return "a list of values or { from, to, count }";
  if (section == "monte_carlo") return "\"per-run\", { uniform = [low, high] } or { normal = [mean, standard_deviation] }";
  return "a number or boolean";
}

void require_scenario_key(std::string_view source, std::string_view section, const std::string& key) {
  if (is_scenario_key(key)) return;
  // A table under a scenario key whose words the section does not know, e.g.
  // { gaussian = [0.1, 0.02] }, arrives as the dotted key "...amplitude.gaussian".
  for (auto dot = key.rfind('.'); dot != std::string::npos; dot = key.rfind('.', dot - 1)) {
    const std::string parent = key.substr(0, dot);
    if (is_scenario_key(parent)) {
      fail(source, parent, fmt::format("unknown '{}' in [{}]: expected {}", key.substr(dot + 1), section,
                                       expected_value(section)));
    }
    if (dot == 0) break;
  }
  const std::vector<std::string> section_words =
      section == "monte_carlo" ? std::vector<std::string>{"runs", "seed"} : std::vector<std::string>{};
  fail(source, key,
       fmt::format("unknown key in [{}]: not a scenario key; {}", section, key_suggestion(key, section_words)));
}

const toml::table& require_table(const toml::node& node, std::string_view source, std::string_view key) {
  if (const auto* table = node.as_table()) return *table;
  fail(source, key, "expected a table");
}

// The shortest decimal within `tolerance` of v, so that a range written in
// decimals gives the decimals one would type (-0.2, not -0.19999999999999996).
double shortest_decimal_near(double v, double tolerance) {
  if (std::abs(v) <= tolerance) return 0.0;
  for (int digits = 1; digits < 17; ++digits) {
    const std::optional<double> candidate = parse_number(fmt::format("{:.{}g}", v, digits));
    if (candidate && std::abs(*candidate - v) <= tolerance) return *candidate;
  }
  return v;
}

std::vector<FieldValue> parse_range(const toml::table& range, std::string_view source, const std::string& key) {
  for (const auto& [field, node] : range) {
    const std::string_view f = field.str();
    if (f != "from" && f != "to" && f != "count") {
      fail(source, key, fmt::format("unknown range field '{}' (expected from, to, count)", f));
    }
  }
  if (!range.contains("from") || !range.contains("to") || !range.contains("count")) {
    fail(source, key, "a range needs from, to and count");
  }
  const double from = require_number(*range.get("from"), source, key, "from");
  const double to = require_number(*range.get("to"), source, key, "to");
  const auto* count_node = range.get("count")->as_integer();
  if (!count_node) fail(source, key, "count must be an integer");
  const std::int64_t count = count_node->get();
  if (count < 1) fail(source, key, fmt::format("count must be >= 1, got {}", count));
  if (count > max_runs) fail(source, key, fmt::format("count must be <= {}, got {}", max_runs, count));
  // A few ulps of the range's scale: far below the spacing of any sensible
  // count, far above the rounding error of the weighted sum.
  const double tolerance = 8.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(from), std::abs(to));
  std::vector<FieldValue> values;
  values.reserve(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    // Weighted form rather than from + i*step, so both ends are exact.
    const double value = count == 1 ? from
                                     : (from * static_cast<double>(count - 1 - i) + to * static_cast<double>(i)) /
                                           static_cast<double>(count - 1);
    values.emplace_back(shortest_decimal_near(value, tolerance));
  }
  return values;
}

GridAxis parse_axis(const TomlEntry& entry, const Scenario& base, std::string_view source) {
  require_scenario_key(source, "grid", entry.key);
  std::vector<FieldValue> values;
  if (const auto* array = entry.node->as_array()) {
    if (array->empty()) fail(source, entry.key, "empty axis in [grid]");
    for (const auto& element : *array) values.push_back(scalar_value(element, source, entry.key));
  } else if (const auto* range = entry.node->as_table()) {
    values = parse_range(*range, source, entry.key);
  } else {
    fail(source, entry.key, "a [grid] axis is a list of values or { from, to, count }");
  }
  const KeyKind kind = key_kind(base, entry.key);
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = normalise(values[i], kind, source, entry.key);
    // Compared after normalising, so 10 and 10.0 are the same value of a real key.
    if (std::find(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values[i]) !=
        values.begin() + static_cast<std::ptrdiff_t>(i)) {
      fail(source, entry.key, fmt::format("the value {} appears twice in [grid]", csv_value(values[i])));
    }
  }
  return {entry.key, std::move(values)};
}

std::pair<double, double> parse_pair(const toml::node& node, std::string_view source, const std::string& key,
                                     std::string_view what) {
  const auto* array = node.as_array();
  if (!array || array->size() != 2) fail(source, key, fmt::format("{} needs a list of two numbers", what));
  return {require_number(*array->get(0), source, key), require_number(*array->get(1), source, key)};
}

SampledKey parse_sampled(const TomlEntry& entry, const Scenario& base, std::string_view source) {
  require_scenario_key(source, "monte_carlo", entry.key);
  const KeyKind kind = key_kind(base, entry.key);
  if (const auto* text = entry.node->as_string()) {
    const bool seed_key = kind == KeyKind::integer && entry.key.ends_with(".seed");
    if (text->get() != "per-run") {
      fail(source, entry.key,
           seed_key ? fmt::format("unknown value '{}' (expected \"per-run\")", text->get())
                    : fmt::format("expected {{ uniform = [low, high] }} or {{ normal = [mean, sd] }}, got {}",
                                  toml_string(text->get())));
    }
    if (!seed_key) fail(source, entry.key, "\"per-run\" applies to seed keys only");
    return {entry.key, {Distribution::Kind::per_run_seed, 0.0, 0.0}};
  }
  const auto* spec = entry.node->as_table();
  if (!spec) fail(source, entry.key, "expected \"per-run\", { uniform = [low, high] } or { normal = [mean, sd] }");
  if (spec->size() != 1) fail(source, entry.key, "a distribution has exactly one of uniform, normal");
  if (kind != KeyKind::real) fail(source, entry.key, "only real-valued keys can be drawn from a distribution");
  if (const auto* uniform = spec->get("uniform")) {
    const auto [low, high] = parse_pair(*uniform, source, entry.key, "uniform");
    if (!(low <= high)) fail(source, entry.key, fmt::format("uniform needs low <= high, got [{}, {}]", low, high));
    return {entry.key, {Distribution::Kind::uniform, low, high}};
  }
  if (const auto* normal = spec->get("normal")) {
    const auto [mean, sd] = parse_pair(*normal, source, entry.key, "normal");
    if (sd < 0.0) fail(source, entry.key, fmt::format("normal needs a standard deviation >= 0, got {}", sd));
    return {entry.key, {Distribution::Kind::normal, mean, sd}};
  }
  fail(source, entry.key, fmt::format("unknown distribution '{}' (expected uniform, normal)",
                                      spec->cbegin()->first.str()));
}

void parse_monte_carlo(const toml::table& table, SweepPlan& plan) {
  bool has_runs = false;
  for (const TomlEntry& entry : dotted_entries(table, plan.source, {"uniform", "normal"})) {
    if (entry.key == "runs" || entry.key == "seed") {
      const auto* integer = entry.node->as_integer();
      if (!integer) fail(plan.source, "monte_carlo." + entry.key, "expected an integer");
      const std::int64_t v = integer->get();
      if (entry.key == "runs") {
        if (v < 1) fail(plan.source, "monte_carlo.runs", fmt::format("must be >= 1, got {}", v));
        if (v > max_runs) fail(plan.source, "monte_carlo.runs", fmt::format("must be <= {}, got {}", max_runs, v));
        plan.repetitions = static_cast<std::size_t>(v);
        has_runs = true;
      } else {
        if (v < 0) fail(plan.source, "monte_carlo.seed", fmt::format("must be >= 0, got {}", v));
        plan.seed = static_cast<std::uint64_t>(v);
      }
      continue;
    }
    plan.sampled.push_back(parse_sampled(entry, plan.base, plan.source));
  }
  if (!has_runs) fail(plan.source, "monte_carlo.runs", "missing (how many runs per grid point)");
}

// Rejects a sweep whose runs would not all be valid scenarios, before anything
// runs; a key the runs share is named where it was set (`origins`).
void validate_runs(const SweepPlan& plan, const KeyOrigins& origins) {
  const std::size_t total = run_count(plan);
  for (std::size_t i = 0; i < total; ++i) {
    const SweepRun run = sweep_run(plan, i);
    if (auto problem = find_problem(run.scenario, ScenarioUse::flown)) {
      std::string values;
      for (std::size_t k = 0; k < plan.parameter_keys.size(); ++k) {
        values += fmt::format("{}{} = {}", k ? ", " : "", plan.parameter_keys[k], csv_value(run.parameters[k]));
      }
      const auto origin = origins.find(problem->key);
      fail(origin == origins.end() ? plan.source : origin->second, problem->key,
           fmt::format("{} (run {}: {})", problem->reason, i, values));
    }
  }
}

}  // namespace

SweepPlan parse_sweep(std::string_view toml_text, std::string_view source, const fs::path& base_dir,
                      std::span<const Override> overrides) {
  const toml::table table = parse_toml(toml_text, source);
  SweepPlan plan;
  plan.source = std::string(source);
  if (const std::string stem = fs::path(source).stem().string(); !stem.empty()) plan.name = stem;

  for (const auto& [name, node] : table) {
    const std::string_view key = name.str();
    if (key != "name" && key != "base" && key != "set" && key != "grid" && key != "monte_carlo") {
      if (is_scenario_table(key)) {
        fail(source, key,
             fmt::format("[{}] belongs to a scenario file, not a sweep: run a scenario with `supercav simulate`, or "
                         "name it as the sweep's base and put changed keys under [set]",
                         key));
      }
      fail(source, key, "unknown key (expected name, base, set, grid, monte_carlo)");
    }
  }
  // The resolved file a sweep folder keeps names its sweep, so that it sweeps under the same name.
  if (const toml::node* node = table.get("name")) {
    const auto* name = node->as_string();
    if (!name || !is_run_name(name->get())) {
      fail(source, "name", fmt::format("expected the sweep's name as a string: {}", run_name_rule));
    }
    plan.name = name->get();
  }

  // Base scenario, then [set], then the overrides (--set); a failing range check names the layer
  // that last set the key.
  KeyOrigins origin;
  if (const auto* base = table.get("base")) {
    const auto* path = base->as_string();
    if (!path) fail(source, "base", "expected \"paper\", \"defaults\" or a scenario file name");
    plan.base = base_scenario(path->get(), base_dir, source);
  } else {
    plan.base = paper_scenario();
  }
  if (const auto* set = table.get("set")) {
    for (const TomlEntry& entry : dotted_entries(require_table(*set, source, "set"), source)) {
      require_scenario_key(source, "set", entry.key);
      set_field(plan.base, entry.key, scalar_value(*entry.node, source, entry.key), source);
      origin[entry.key] = plan.source;
    }
  }

  if (const auto* grid = table.get("grid")) {
    for (const TomlEntry& entry : dotted_entries(require_table(*grid, source, "grid"), source, {"from", "to", "count"})) {
      plan.grid.push_back(parse_axis(entry, plan.base, source));
    }
  }
  if (const auto* monte_carlo = table.get("monte_carlo")) {
    parse_monte_carlo(require_table(*monte_carlo, source, "monte_carlo"), plan);
  }
  for (const GridAxis& axis : plan.grid) plan.parameter_keys.push_back(axis.key);
  for (const SampledKey& sampled : plan.sampled) {
    if (std::find(plan.parameter_keys.begin(), plan.parameter_keys.end(), sampled.key) != plan.parameter_keys.end()) {
      fail(source, sampled.key, "is both in [grid] and in [monte_carlo]");
    }
    plan.parameter_keys.push_back(sampled.key);
  }

  for (const Override& o : overrides) {
    if (std::find(plan.parameter_keys.begin(), plan.parameter_keys.end(), o.key) != plan.parameter_keys.end()) {
      fail(o.source, o.key, fmt::format("is swept by {}; it cannot also be set", source));
    }
  }
  apply_overrides(plan.base, overrides, origin);
  validate(plan.base, origin, plan.source, overrides);
  // Multiplied in doubles so that a product beyond 64 bits cannot wrap around.
  double runs = static_cast<double>(plan.repetitions);
  for (const GridAxis& axis : plan.grid) runs *= static_cast<double>(axis.values.size());
  if (runs > static_cast<double>(max_runs)) {
    fail(plan.source, "grid", fmt::format("the sweep has {:.3g} runs; at most {} are allowed", runs, max_runs));
  }
  validate_runs(plan, origin);
  return plan;
}

SweepPlan load_sweep(const fs::path& file, std::span<const Override> overrides) {
  return parse_sweep(read_input_file(file), file.string(), file.parent_path(), overrides);
}

std::size_t run_count(const SweepPlan& plan) {
  std::size_t points = 1;
  for (const GridAxis& axis : plan.grid) points *= axis.values.size();
  return points * plan.repetitions;
}

std::vector<std::string> sweep_warnings(const SweepPlan& plan, bool keeps_trajectories) {
  // The values of `key` the runs fly: its grid axis', else `base`, the base scenario's.
  const auto flown_values = [&]<typename T>(std::string_view key, const T& base) {
    const auto axis = std::ranges::find(plan.grid, key, &GridAxis::key);
    if (axis == plan.grid.end()) return std::vector<T>{base};
    std::vector<T> values;
    for (const FieldValue& value : axis->values) values.push_back(std::get<T>(value));
    return values;
  };
  const std::vector<std::string> flown = flown_values("controller.type", plan.base.controller.type);
  std::vector<std::string> warnings;
  for (std::size_t i = 0; i < flown.size(); ++i) {
    Scenario flying = plan.base;
    flying.controller.type = flown[i];
    const std::vector<std::string> found = flight_warnings(flying);
    if (i == 0) {
      warnings = found;
    } else {
      std::erase_if(warnings, [&](const std::string& w) { return std::ranges::find(found, w) == found.end(); });
    }
  }
  // A base value that every run overrides is not flown; nor is the base's step
  // when the duration's warning came from it.
  const auto swept = [&](std::string_view key) {
    return std::ranges::find(plan.parameter_keys, key) != plan.parameter_keys.end();
  };
  std::erase_if(warnings, [&](const std::string& w) {
    return std::ranges::any_of(plan.parameter_keys, [&](const std::string& key) { return w.starts_with(key + ":"); }) ||
           (w.starts_with("simulation.duration:") && swept("simulation.dt"));
  });
  // A swept or drawn key typed in the wrong unit: its largest value (a grid's,
  // a uniform range's upper end, a normal draw's mean plus two standard
  // deviations, which 98 % of draws stay below) reads as one (a bandwidth
  // grid in hertz is slow throughout; a delay-error grid in per cent has values
  // >= 1). A study that merely reaches into slow bandwidths does not warn.
  struct Representative {
    const std::string& key;
    double value;
    std::string which;  // how the value stands for the key's values, for the message
  };
  std::vector<Representative> representatives;
  for (const GridAxis& axis : plan.grid) {
    const auto largest = std::ranges::max_element(axis.values, std::less<>{}, [](const FieldValue& v) {
      const double* number = std::get_if<double>(&v);
      return number ? *number : -std::numeric_limits<double>::infinity();
    });
    if (largest == axis.values.end() || !std::holds_alternative<double>(*largest)) continue;
    representatives.push_back({axis.key, std::get<double>(*largest),
                               axis.values.size() > 1
                                   ? fmt::format(" (the largest of the {} swept values)", axis.values.size())
                                   : std::string()});
  }
  for (const SampledKey& sampled : plan.sampled) {
    const Distribution& d = sampled.distribution;
    if (d.kind == Distribution::Kind::uniform) {
      representatives.push_back({sampled.key, d.second, " (the upper end of its uniform range)"});
    } else if (d.kind == Distribution::Kind::normal) {
      representatives.push_back(
          {sampled.key, d.first + 2.0 * d.second, " (the mean plus two standard deviations of its normal draw)"});
    }
  }
  const bool gains_fly = paper_law_flies(flown);
  for (const Representative& r : representatives) {
    if (!std::isfinite(r.value)) continue;  // a mean plus two deviations past the largest double reads in no unit
    Scenario point = plan.base;
    set_field(point, r.key, r.value, plan.source);
    for (std::string& warning : unit_warnings(point, gains_fly)) {
      if (!warning.starts_with(r.key + ":")) continue;
      warnings.push_back(std::move(warning) + r.which);
    }
  }
  for (const std::string& key : plan.parameter_keys) {
    std::optional<std::string> warning = unread_key_warning(plan.base, key, flown);
    if (warning && std::ranges::find(warnings, *warning) == warnings.end()) warnings.push_back(std::move(*warning));
  }
  // A grid of durations or steps warns for its first point between two steps.
  std::optional<std::string> timing;
  for (const double duration : flown_values("simulation.duration", plan.base.simulation.duration)) {
    for (const double dt : flown_values("simulation.dt", plan.base.simulation.dt)) {
      SimulationOptions point = plan.base.simulation;
      point.duration = duration;
      point.dt = dt;
      if (!timing) timing = duration_warning(point);
    }
  }
  const auto is_timing_key = [](std::string_view key) {
    return key == "simulation.duration" || key == "simulation.dt";
  };
  const bool timing_gridded = std::ranges::any_of(plan.grid, is_timing_key, &GridAxis::key);
  std::vector<std::string> timing_drawn;
  for (const SampledKey& sampled : plan.sampled) {
    if (is_timing_key(sampled.key)) timing_drawn.push_back(sampled.key);
  }
  // A drawn duration or step makes the grid's points other than the ones checked.
  if (timing && timing_gridded && timing_drawn.empty()) warnings.push_back(std::move(*timing) + " (a swept point)");
  if (!timing_drawn.empty()) {
    warnings.push_back(fmt::format("{}: drawn, so simulation.duration is almost never a whole number of a run's "
                                   "steps; each run ends at its first step at or after it",
                                   fmt::join(timing_drawn, ", ")));
  }
  // Repetitions that draw nothing, or only a noise seed without noise, fly one
  // run again and again; a grid of amplitudes [0.0] is as quiet as a base without noise.
  NoiseParams flown_noise = plan.base.noise;
  const std::vector<double> amplitudes = flown_values(noise_amplitude_key, plan.base.noise.amplitude);
  const auto noisy = std::ranges::find_if(amplitudes, [](double amplitude) { return amplitude != 0.0; });
  flown_noise.amplitude = noisy == amplitudes.end() ? 0.0 : *noisy;
  const bool amplitude_drawn =
      std::ranges::any_of(plan.sampled, [](const SampledKey& sampled) { return sampled.key == noise_amplitude_key; });
  const std::optional<std::string> seeds_idle = why_seeds_fly_one_run(flown_noise, amplitude_drawn);
  const bool draws = std::ranges::any_of(plan.sampled, [&](const SampledKey& sampled) {
    return !seeds_idle || sampled.key != noise_seed_key;
  });
  if (plan.repetitions > 1 && !draws) {
    warnings.push_back(fmt::format(
        "monte_carlo.runs: the {} runs of each grid point are the same run: {}", plan.repetitions,
        !plan.sampled.empty() ? *seeds_idle
        : !seeds_idle ? "nothing is drawn (\"cavity.noise.seed\" = \"per-run\" gives each its own wall noise)"
                      : "nothing is drawn, and cavity.noise.amplitude = 0"));
  }
  if (swept("output.decimate") && !keeps_trajectories) {
    warnings.push_back(
        "output.decimate: swept, but it thins only trajectories, and the rows hold metrics, which every step feeds, "
        "so every value gives the same metrics (only supercav sweep --format hdf5 --trajectories keeps "
        "trajectories)");
  }
  return warnings;
}

std::uint64_t run_seed(std::uint64_t sweep_seed, std::size_t index) {
  return splitmix_finalise(sweep_seed + (static_cast<std::uint64_t>(index) + 1) * splitmix_gamma) >> 1;
}

SweepRun sweep_run(const SweepPlan& plan, std::size_t index) {
  assert(index < run_count(plan));
  SweepRun run{index, run_seed(plan.seed, index), {}, plan.base};
  run.parameters.reserve(plan.parameter_keys.size());

  // Grid point in mixed radix, last axis fastest.
  std::size_t point = index / plan.repetitions;
  std::vector<FieldValue> grid_values(plan.grid.size());
  for (std::size_t a = plan.grid.size(); a-- > 0;) {
    const std::vector<FieldValue>& values = plan.grid[a].values;
    grid_values[a] = values[point % values.size()];
    point /= values.size();
  }
  for (std::size_t a = 0; a < plan.grid.size(); ++a) run.parameters.push_back(grid_values[a]);

  SplitMix64 draws(run.seed);
  for (const SampledKey& sampled : plan.sampled) {
    const Distribution& d = sampled.distribution;
    switch (d.kind) {
      case Distribution::Kind::per_run_seed:
        run.parameters.emplace_back(static_cast<std::int64_t>(run.seed));
        break;
      case Distribution::Kind::uniform:
        run.parameters.emplace_back(d.first + (d.second - d.first) * draws.uniform());
        break;
      case Distribution::Kind::normal: {
        // Box-Muller, cosine branch; 1 - u keeps the logarithm's argument in (0, 1].
        const double radius = std::sqrt(-2.0 * std::log(1.0 - draws.uniform()));
        const double angle = 2.0 * std::numbers::pi * draws.uniform();
        run.parameters.emplace_back(d.first + d.second * radius * std::cos(angle));
        break;
      }
    }
  }
  for (std::size_t k = 0; k < plan.parameter_keys.size(); ++k) {
    set_field(run.scenario, plan.parameter_keys[k], run.parameters[k], plan.source);
  }
  return run;
}

namespace {

// A resolved sweep file without its header comment, which names the file as typed.
std::string_view resolved_runs(std::string_view resolved) {
  while (resolved.starts_with('#')) {
    const std::size_t end = resolved.find('\n');
    resolved.remove_prefix(end == std::string_view::npos ? resolved.size() : end + 1);
  }
  return resolved;
}

}  // namespace

bool same_sweep_runs(std::string_view resolved, std::string_view other) {
  return resolved_runs(resolved) == resolved_runs(other);
}

std::string resolved_sweep_toml(const SweepPlan& plan) {
  std::string out = fmt::format(
      "# supercav sweep {} ({}), fully resolved: every scenario key of the base is\n"
      "# listed in [set]; sweeping this file gives the same runs and rows.\n\n{}[set]\n",
      toml_string(plan.name), toml_string(plan.source),
      // A file's stem that is not a name the file can hold stays the stem of the file swept.
      is_run_name(plan.name) ? fmt::format("name = {}\n\n", toml_string(plan.name)) : std::string());
  for (const std::string& key : scenario_keys()) {
    if (const std::optional<FieldValue> value = get_field(plan.base, key)) {
      out += fmt::format("\"{}\" = {}\n", key, toml_value_text(*value));
    } else {
      out += fmt::format("# \"{}\" unset (derived)\n", key);
    }
  }
  if (!plan.grid.empty()) {
    out += "\n[grid]\n";
    for (const GridAxis& axis : plan.grid) {
      std::vector<std::string> values;
      for (const FieldValue& v : axis.values) values.push_back(toml_value_text(v));
      out += fmt::format("\"{}\" = [{}]\n", axis.key, fmt::join(values, ", "));
    }
  }
  if (plan.repetitions > 1 || !plan.sampled.empty() || plan.seed != 0) {
    out += fmt::format("\n[monte_carlo]\nruns = {}\nseed = {}\n", plan.repetitions, plan.seed);
    for (const SampledKey& s : plan.sampled) {
      const Distribution& d = s.distribution;
      const std::string a = toml_value_text(d.first), b = toml_value_text(d.second);
      switch (d.kind) {
        case Distribution::Kind::per_run_seed: out += fmt::format("\"{}\" = \"per-run\"\n", s.key); break;
        case Distribution::Kind::uniform: out += fmt::format("\"{}\" = {{ uniform = [{}, {}] }}\n", s.key, a, b); break;
        case Distribution::Kind::normal: out += fmt::format("\"{}\" = {{ normal = [{}, {}] }}\n", s.key, a, b); break;
      }
    }
  }
  return out;
}

}  // namespace supercav

#include "supercav/input_checks.hpp"

#include "supercav/analysis.hpp"
#include "supercav/controller.hpp"
#include "supercav/controller_factory.hpp"
#include "supercav/quantities.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <numbers>

namespace supercav {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

namespace {

std::string_view leaf_of(std::string_view key) { return key.substr(key.rfind('.') + 1); }

std::string one_of(const std::vector<std::string>& keys) {
  std::string text;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    text += i == 0 ? "" : i + 1 == keys.size() ? " or " : ", ";
    text += keys[i];
  }
  return text;
}


// The actuator settings a file may give once for both channels, and each channel
// for itself (actuator.fin.bandwidth), which then wins.
constexpr std::array<std::string_view, 3> shared_actuator_keys = {"actuator.bandwidth", "actuator.max_deflection",
                                                                  "actuator.max_rate"};

// For a shared actuator setting (actuator.bandwidth, say) that serves only the
// channels without their own: the two channel keys when both set theirs.
std::optional<std::pair<std::string, std::string>> channels_overriding(const Scenario& scenario,
                                                                       std::string_view key) {
  if (std::ranges::find(shared_actuator_keys, key) == shared_actuator_keys.end()) return std::nullopt;
  std::string fin = fmt::format("actuator.fin.{}", leaf_of(key));
  std::string cavitator = fmt::format("actuator.cavitator.{}", leaf_of(key));
  if (!get_field(scenario, fin) || !get_field(scenario, cavitator)) return std::nullopt;
  return std::pair{std::move(fin), std::move(cavitator)};
}

// A shared actuator setting that neither channel reads, as a warning.
std::optional<std::string> overridden_shared_key_warning(const Scenario& scenario, std::string_view key) {
  const auto channels = channels_overriding(scenario, key);
  if (!channels) return std::nullopt;
  return fmt::format("{}: has no effect: {} and {} are both set", key, channels->first, channels->second);
}

// An actuator bandwidth that reads as hertz against the tracking poles of
// controller.gains.
std::vector<std::string> bandwidth_warnings(const Scenario& scenario) {
  std::vector<std::string> warnings;
  const std::vector<std::complex<double>> poles = tracking_poles(scenario.controller.gains);
  if (poles.empty()) return warnings;
  double slowest = std::abs(poles.front().real());
  for (const auto& p : poles) slowest = std::min(slowest, std::abs(p.real()));
  for (const Quantity& q : scenario_key_quantities) {
    if (!q.name.starts_with("actuator.") || !q.name.ends_with("bandwidth")) continue;
    if (channels_overriding(scenario, q.name)) continue;  // no run reads it
    const std::optional<FieldValue> value = get_field(scenario, q.name);
    const double* bandwidth = value ? std::get_if<double>(&*value) : nullptr;
    if (!bandwidth) continue;
    const double as_hertz = 2.0 * std::numbers::pi * *bandwidth;
    if (*bandwidth < slowest / 2.0 && as_hertz >= slowest / 2.0) {
      warnings.push_back(fmt::format(
          "{}: {} rad/s ({:.3g} Hz) is far slower than the tracking poles (slowest {:g} rad/s) and will likely lose "
          "the vehicle; the unit is rad/s, not Hz: {} Hz would be {:.4g}",
          q.name, *bandwidth, *bandwidth / (2.0 * std::numbers::pi), slowest, *bandwidth, as_hertz));
    }
  }
  return warnings;
}

// A percentage where a fraction belongs: 20 for 20 % makes the assumed delay 21 tau.
std::optional<std::string> delay_error_warning(const Scenario& scenario) {
  const double error = scenario.controller.delay_error;
  if (error < 1.0) return std::nullopt;
  return fmt::format("controller.delay_error: {:g} makes the controller assume a delay of {:g} tau; {}", error,
                     1.0 + error, delay_error_percentage_hint(error));
}

}  // namespace

std::optional<std::string> why_seeds_fly_one_run(const NoiseParams& noise, bool amplitude_varies) {
  if (noise.amplitude != 0.0 || amplitude_varies) return std::nullopt;
  return fmt::format("{} = 0, so noise seeds change nothing", noise_amplitude_key);
}

std::optional<std::string> duration_warning(const SimulationOptions& simulation) {
  if (simulation.duration_is_whole_steps()) return std::nullopt;
  return fmt::format("simulation.duration: {:g} s is not a whole number of steps of simulation.dt = {:g} s; the run "
                     "ends at the next step, t = {:.10g} s",
                     simulation.duration, simulation.dt, static_cast<double>(simulation.total_steps()) * simulation.dt);
}

std::vector<std::string> closest(std::string_view name, const std::vector<std::string>& candidates,
                                 std::size_t within) {
  std::vector<std::string> close;
  std::size_t best = within ? within : std::max<std::size_t>(2, name.size() / 4);
  for (const std::string& candidate : candidates) {
    const std::size_t distance = edit_distance(name, candidate);
    if (distance < best) close.clear(), best = distance;
    if (distance == best) close.push_back(candidate);
  }
  return close;
}

std::optional<std::string> unread_key_warning(const Scenario& scenario, std::string_view key,
                                              std::span<const std::string> flown) {
  // An unknown key is refused elsewhere, with a "did you mean".
  if (!is_scenario_key(key)) return std::nullopt;
  if (key.starts_with("analysis.") || key == "discrete.T") {
    return fmt::format("{}: has no effect on a run: only supercav analyze reads it", key);
  }
  if (std::optional<std::string> warning = overridden_shared_key_warning(scenario, key)) return warning;
  const std::string_view reader = controller_type_reading(key);
  if (reader.empty() || std::ranges::find(flown, reader) != flown.end()) return std::nullopt;
  return fmt::format("{}: has no effect: only controller.type = \"{}\" reads it", key, reader);
}

std::optional<std::string> unanalysed_key_warning(const Scenario& scenario, std::string_view key) {
  if (std::optional<std::string> warning = overridden_shared_key_warning(scenario, key)) return warning;
  constexpr std::array run_only = {"cavity.noise.", "controller.receding_horizon.", "maneuver.", "validity.",
                                   "simulation.duration", "simulation.max_depth_error", "output.decimate"};
  const bool read_by_runs_only =
      std::ranges::any_of(run_only, [&](std::string_view prefix) { return key.starts_with(prefix); });
  if (read_by_runs_only) return fmt::format("{}: has no effect on the analysis: only a run reads it", key);
  // The step is the controller's sample time unless the scenario gives one.
  if (key == "simulation.dt" && scenario.controller.sample_time) {
    return "simulation.dt: has no effect on the analysis: the controller samples at controller.sample_time, "
           "and only a run reads the step";
  }
  return std::nullopt;
}

std::vector<std::string> analysis_warnings(const Scenario& scenario, std::span<const std::string> set_keys) {
  std::vector<std::string> warnings = unit_warnings(scenario, true);
  // A shared actuator setting that neither channel reads is a mistake wherever it was given.
  const Scenario defaults;
  for (const std::string_view key : shared_actuator_keys) {
    if (get_field(scenario, key) == get_field(defaults, key)) continue;
    if (std::optional<std::string> warning = overridden_shared_key_warning(scenario, key)) {
      warnings.push_back(std::move(*warning));
    }
  }
  for (const std::string& key : set_keys) {
    // A key set twice warns once.
    std::optional<std::string> warning = unanalysed_key_warning(scenario, key);
    if (warning && std::ranges::find(warnings, *warning) == warnings.end()) warnings.push_back(std::move(*warning));
  }
  return warnings;
}

std::string key_suggestion(std::string_view key, const std::vector<std::string>& section_words) {
  if (key == "name" || key == "base") {
    return "name and base go at the top of a scenario file or dict, not among its settings (the output folder of "
           "simulate and sweep is their --out)";
  }
  if (const std::vector<std::string> word = closest(key, section_words); !word.empty()) {
    return fmt::format("did you mean {}?", one_of(word));
  }
  const std::vector<std::string> keys = scenario_keys();
  std::vector<std::string> inside, ending, same_leaf;
  for (const std::string& candidate : keys) {
    if (candidate.size() > key.size() && candidate.starts_with(key) && candidate[key.size()] == '.') {
      inside.push_back(candidate);
    }
    if (candidate.size() > key.size() && candidate.ends_with(key) && candidate[candidate.size() - key.size() - 1] == '.') {
      ending.push_back(candidate);
    }
    if (leaf_of(candidate) == leaf_of(key)) same_leaf.push_back(candidate);
  }
  // A long table gets a few of its keys, not all.
  constexpr std::size_t listed = 4;
  if (inside.size() > listed) {
    const std::size_t others = inside.size() - (listed - 1);
    inside.resize(listed - 1);
    inside.push_back(fmt::format("one of its {} other keys (`supercav keys` lists them)", others));
  }
  if (!inside.empty()) return fmt::format("{} is a table: did you mean {}?", key, one_of(inside));
  const std::vector<std::string> close = closest(key, keys);
  const std::vector<std::string>& guesses = !close.empty() ? close : !ending.empty() ? ending : same_leaf;
  if (guesses.empty()) return "`supercav keys` lists every key";
  return fmt::format("did you mean {}?", one_of(guesses));
}

std::string table_suggestion(std::string_view table) {
  std::vector<std::string> close = closest(table, scenario_tables());
  if (close.empty()) return key_suggestion(table);
  for (std::string& name : close) name = "[" + name + "]";
  return fmt::format("did you mean {}?", one_of(close));
}

std::optional<FieldProblem> find_unit_problem(const Scenario& scenario) {
  constexpr double quarter_turn = std::numbers::pi / 2.0;
  for (const Quantity& q : scenario_key_quantities) {
    if (q.unit != "rad") continue;
    const std::optional<FieldValue> value = get_field(scenario, q.name);
    const double* angle = value ? std::get_if<double>(&*value) : nullptr;
    if (!angle || std::abs(*angle) <= quarter_turn) continue;
    return FieldProblem{std::string(q.name),
                        fmt::format("{} rad is {:.4g} degrees; angles are in radians and at most pi/2 = 1.571 here. "
                                    "If you meant {} degrees, write {:.4g}",
                                    *angle, *angle * 180.0 / std::numbers::pi, *angle,
                                    *angle * std::numbers::pi / 180.0)};
  }
  return std::nullopt;
}

std::vector<std::string> unit_warnings(const Scenario& scenario, bool gains_fly) {
  std::vector<std::string> warnings;
  if (gains_fly) warnings = bandwidth_warnings(scenario);
  if (std::optional<std::string> warning = delay_error_warning(scenario)) warnings.push_back(std::move(*warning));
  return warnings;
}

bool paper_law_flies(std::span<const std::string> flown) {
  return std::ranges::find(flown, controller_type_reading("controller.gains.")) != flown.end();
}

std::vector<std::string> custom_controller_warnings(const Scenario& scenario) {
  std::vector<std::string> warnings;
  if (std::optional<std::string> warning = duration_warning(scenario.simulation)) warnings.push_back(std::move(*warning));
  return warnings;
}

std::vector<std::string> flight_warnings(const Scenario& scenario) {
  const std::array flown = {scenario.controller.type};
  std::vector<std::string> warnings = unit_warnings(scenario, paper_law_flies(flown));
  std::ranges::move(custom_controller_warnings(scenario), std::back_inserter(warnings));
  const Scenario defaults;
  for (const std::string& key : scenario_keys()) {
    if (get_field(scenario, key) == get_field(defaults, key)) continue;
    if (std::optional<std::string> warning = unread_key_warning(scenario, key, flown)) {
      warnings.push_back(std::move(*warning));
    }
  }
  return warnings;
}

}  // namespace supercav

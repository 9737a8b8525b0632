#include "supercav/scenario.hpp"

#include "supercav/dynamics.hpp"
#include "supercav/history.hpp"
#include "supercav/input_checks.hpp"
#include "supercav/io.hpp"
#include "supercav/number_text.hpp"
#include "supercav/quantities.hpp"
#include "supercav/receding_horizon_controller.hpp"
#include "supercav/recorder.hpp"
#include "toml_input.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <type_traits>
#include <utility>

namespace supercav {

namespace {

constexpr std::string_view embedded_paper_toml =
#include "paper_scenario.inc"
    ;

template <class T>
constexpr bool is_one_of_doubles = std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>;

// ASCII letters in lower case, for hints that ignore case.
std::string lower_case(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// "unset", "none" or "null" in any case: what a user writes for an optional key without a value.
bool is_unset_word(const FieldValue& value) {
  const auto* text = std::get_if<std::string>(&value);
  if (!text) return false;
  const std::string lower = lower_case(*text);
  return lower == "unset" || lower == "none" || lower == "null";
}

// "20%", "15deg", "30Hz": a number with a unit the scenario does not take, and,
// where the suffix is of the key's unit, what it is in that unit.
std::string unit_suffix_hint(std::string_view literal, std::string_view key) {
  struct UnitSuffix {
    std::string_view suffix, unit;
    double factor;  // to the unit
  };
  constexpr double per_degree = std::numbers::pi / 180.0;
  constexpr std::array<UnitSuffix, 12> suffixes{{{"rad/s", "rad/s", 1.0},
                                                 {"Hz", "rad/s", 2.0 * std::numbers::pi},
                                                 {"m/s", "m/s", 1.0},
                                                 {"deg", "rad", per_degree},
                                                 {"\u00b0", "rad", per_degree},
                                                 {"rad", "rad", 1.0},
                                                 {"%", "1", 0.01},
                                                 {"ms", "s", 1e-3},
                                                 {"mm", "m", 1e-3},
                                                 {"cm", "m", 0.01},
                                                 {"s", "s", 1.0},
                                                 {"m", "m", 1.0}}};
  const Quantity* quantity = find_quantity(scenario_key_quantities, key);
  if (!quantity || quantity->unit == "-") return {};  // a name or a count, not a quantity
  const std::string_view unit = quantity->unit;
  // A suffix matches only when what is left parses as a number, so "5ms" is
  // not read as metres, whatever the order.
  for (const auto& [suffix, suffix_unit, factor] : suffixes) {
    if (!literal.ends_with(suffix)) continue;
    std::string_view number = literal.substr(0, literal.size() - suffix.size());
    while (number.ends_with(' ')) number.remove_suffix(1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), value);
    if (error != std::errc() || end != number.data() + number.size() || !std::isfinite(value)) continue;
    const std::string unit_text = unit == "1" ? "without a unit" : fmt::format("in {}", unit);
    if (suffix_unit != unit || factor == 1.0) return fmt::format(": give the number alone, {}", unit_text);
    return fmt::format(": give the number alone, {} ({} would be {:.4g})", unit_text, literal, value * factor);
  }
  return {};
}

template <class Field>
void assign(Field& field, const FieldValue& value, std::string_view source, std::string_view key) {
  const auto fail = [&](std::string reason) {
    throw InputError(std::string(source), std::string(key), std::move(reason));
  };
  if constexpr (is_one_of_doubles<Field>) {
    double number = 0.0;
    if (const auto* d = std::get_if<double>(&value)) number = *d;
    else if (const auto* i = std::get_if<std::int64_t>(&value)) number = static_cast<double>(*i);
    else if (std::is_same_v<Field, std::optional<double>> && is_unset_word(value)) {
      // As `keys` and scenario.toml show an optional key without a value.
      fail(fmt::format("expected a number, got {}: leave the key out to keep it unset; one that a file or its "
                       "base sets cannot be unset, so start from a base that leaves it unset",
                       value_text(value)));
    } else {
      fail(not_a_number_reason(value, key));
    }
    if (!std::isfinite(number)) fail("must be finite, got " + value_text(value));
    field = number;
  } else if constexpr (std::is_same_v<Field, bool>) {
    if (const auto* b = std::get_if<bool>(&value)) field = *b;
    else fail("expected true or false, got " + value_text(value));
  } else if constexpr (std::is_same_v<Field, std::string>) {
    if (const auto* text = std::get_if<std::string>(&value)) field = *text;
    else fail("expected a name, got " + value_text(value));
  } else {
    const auto* i = std::get_if<std::int64_t>(&value);
    // value_text drops a whole double's ".0": "expected an integer, got 7" would contradict itself.
    if (!i) fail("expected an integer, got " + toml_value_text(value));
    if constexpr (std::is_same_v<Field, std::uint64_t>) {
      if (*i < 0) fail("must be >= 0, got " + value_text(value));
      field = static_cast<std::uint64_t>(*i);
    } else {
      if (*i < std::numeric_limits<Field>::min() || *i > std::numeric_limits<Field>::max()) {
        fail("out of range, got " + value_text(value));
      }
      field = static_cast<Field>(*i);
    }
  }
}

// A name such as receding_horizon, which --set accepts without TOML's quotes.
bool is_bare_word(std::string_view text) {
  const auto word_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  return !text.empty() && std::isalpha(static_cast<unsigned char>(text[0])) && std::all_of(text.begin(), text.end(), word_char);
}

// Digits with an optional sign and no leading zero: a TOML integer unless it overflows.
bool is_integer_literal(std::string_view text) {
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) text.remove_prefix(1);
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  return !text.empty() && (text[0] != '0' || text.size() == 1) && std::all_of(text.begin(), text.end(), digit);
}

// "rad/s, actuator bandwidth" (or the label alone for a pure number) for the
// comment after a key in a written scenario.
std::string unit_comment(std::string_view key) {
  const Quantity* q = find_quantity(scenario_key_quantities, key);
  if (!q) return "";
  return q->unit == "-" || q->unit == "1" ? std::string(q->label) : fmt::format("{}, {}", q->unit, q->label);
}

std::string section_of(std::string_view key) { return std::string(key.substr(0, key.rfind('.'))); }
std::string leaf_of(std::string_view key) { return std::string(key.substr(key.rfind('.') + 1)); }

// A bound on steps and remembered samples, so that absurd inputs are refused
// instead of exhausting memory (1e8 steps of 1e-4 s are almost three hours).
constexpr double max_steps = 1e8;

// What one run may reserve up front (each worker of a sweep reserves its own).
constexpr std::size_t max_reserved_bytes = std::size_t{2} << 30;

// The trajectory record and the two delay histories, which a run reserves
// before its first step; the larger part names the key to change. Requires the
// step and sample counts checked against max_steps.
std::optional<FieldProblem> memory_problem(const Scenario& s, double tau, double assumed_delay) {
  const auto total_steps = static_cast<std::size_t>(std::ceil(s.simulation.duration / s.simulation.dt));
  const std::size_t record = Recorder::reserved_bytes(s.simulation.decimate, total_steps);
  const std::size_t histories = StateHistory::reserved_bytes(s.simulation.dt, tau) +
                                StateHistory::reserved_bytes(controller_sample_time(s), assumed_delay);
  if (record + histories <= max_reserved_bytes) return std::nullopt;
  const std::string reason =
      fmt::format("the run would reserve {} bytes ({} for the trajectory record, {} for the delay histories), more "
                  "than the limit of {} bytes (2 GiB)",
                  record + histories, record, histories, max_reserved_bytes);
  if (record >= histories) return FieldProblem{"simulation.duration", reason, {"simulation.dt", "output.decimate"}};
  return FieldProblem{"simulation.dt", reason, {"vehicle.L", "vehicle.V", "controller.delay_error"}};
}

bool is_multiple(double span, double step) {
  const double ratio = span / step;
  return ratio >= 1.0 - 1e-9 && std::abs(ratio - std::round(ratio)) <= 1e-9 * ratio;
}

}  // namespace

std::string not_a_number_reason(const FieldValue& value, std::string_view key) {
  // "30Hz" quoted, as a TOML file or a Python string gives it, gets --set's hint.
  const auto* text = std::get_if<std::string>(&value);
  return "expected a number, got " + toml_value_text(value) + (text ? unit_suffix_hint(*text, key) : std::string());
}

std::string value_text(const FieldValue& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>) return fmt::format("{:?}", v);
        else return fmt::format("{}", v);
      },
      value);
}

std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : utf8_text(text)) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (byte < 0x20 || byte == 0x7f) out += fmt::format("\\u{:04X}", byte);
    else out += c;  // UTF-8 passes through: TOML strings are UTF-8
  }
  return out + '"';
}

std::string toml_value_text(const FieldValue& value) {
  if (const auto* text = std::get_if<std::string>(&value)) return toml_string(*text);
  std::string text = value_text(value);
  if (std::holds_alternative<double>(value) && text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

InputError::InputError(std::string source, std::string key, std::string reason)
    : std::runtime_error(source + ": " + key + ": " + reason),
      source_(std::move(source)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

std::vector<std::string> scenario_tables() {
  std::set<std::string> tables;
  for (const std::string& key : scenario_keys()) {
    for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) tables.insert(key.substr(0, dot));
  }
  return {tables.begin(), tables.end()};
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> keys;
  Scenario s;
  for_each_field(s, [&](std::string_view key, auto&) { keys.emplace_back(key); });
  return keys;
}

bool is_scenario_key(std::string_view key) {
  bool found = false;
  Scenario s;
  for_each_field(s, [&](std::string_view name, auto&) { found = found || name == key; });
  return found;
}

void set_field(Scenario& scenario, std::string_view key, const FieldValue& value, std::string_view source) {
  bool found = false;
  for_each_field(scenario, [&](std::string_view name, auto& field) {
    if (name != key) return;
    found = true;
    assign(field, value, source, key);
  });
  if (!found) throw InputError(std::string(source), std::string(key), "unknown key; " + key_suggestion(key));
}

std::optional<FieldValue> get_field(const Scenario& scenario, std::string_view key) {
  std::optional<FieldValue> result;
  bool found = false;
  for_each_field(scenario, [&](std::string_view name, const auto& field) {
    if (name != key) return;
    found = true;
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, std::optional<double>>) {
      if (field) result = *field;
    } else if constexpr (std::is_same_v<Field, double> || std::is_same_v<Field, bool> ||
                         std::is_same_v<Field, std::string>) {
      result = field;
    } else {
      result = static_cast<std::int64_t>(field);
    }
  });
  if (!found) throw InputError("scenario", std::string(key), "unknown key");
  return result;
}

FieldValue parse_value(std::string_view literal, std::string_view source, std::string_view key) {
  const auto refuse = [&] {
    // A long literal is cut: the message stays one readable line.
    const std::string shown = literal.size() <= 40 ? std::string(literal) : fmt::format("{}...", literal.substr(0, 40));
    throw InputError(std::string(source), std::string(key),
                     fmt::format("'{}' is not a number, boolean or name{}", shown, unit_suffix_hint(literal, key)));
  };
  // One line, one value: "2\nvehicle.V=3" would otherwise set a second key unseen.
  if (literal.find_first_of("\n\r") != std::string_view::npos) {
    throw InputError(std::string(source), std::string(key), "the value must be one line (it holds a line break)");
  }
  toml::table table;
  try {
    table = parse_toml("value = " + std::string(literal), source);
  } catch (const InputError&) {
    if (is_bare_word(literal)) return std::string(literal);
    if (is_integer_literal(literal)) {
      throw InputError(std::string(source), std::string(key),
                       fmt::format("{} is outside the 64-bit integer range [-2^63, 2^63 - 1]", literal));
    }
    refuse();
  }
  if (table.size() != 1) refuse();
  return scalar_value(*table.get("value"), source, key);
}

Override parse_override(std::string_view text) {
  // Spaces around the key and the value, as in a TOML file ("vehicle.m = 2"), are not part of them.
  const auto trimmed = [](std::string_view part) {
    const auto first = part.find_first_not_of(" \t");
    return first == std::string_view::npos ? std::string_view() : part.substr(first, part.find_last_not_of(" \t") - first + 1);
  };
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || trimmed(text.substr(0, eq)).empty()) {
    throw InputError("--set", std::string(text), "expected key.path=value");
  }
  return {std::string(trimmed(text.substr(0, eq))), std::string(trimmed(text.substr(eq + 1)))};
}

std::optional<FieldProblem> ActuatorSettings::validate() const {
  const auto unset_or_positive = [](std::string_view key, const std::optional<double>& value) {
    return value ? first_not_positive({{key, *value}}) : std::nullopt;
  };
  if (auto problem = first_not_positive({{"actuator.bandwidth", bandwidth}})) return problem;
  const std::pair<std::string_view, const std::optional<double>*> optional_positive[] = {
      {"actuator.max_deflection", &max_deflection},
      {"actuator.max_rate", &max_rate},
      {"actuator.fin.bandwidth", &fin.bandwidth},
      {"actuator.fin.max_deflection", &fin.max_deflection},
      {"actuator.fin.max_rate", &fin.max_rate},
      {"actuator.cavitator.bandwidth", &cavitator.bandwidth},
      {"actuator.cavitator.max_deflection", &cavitator.max_deflection},
      {"actuator.cavitator.max_rate", &cavitator.max_rate},
  };
  for (const auto& [key, value] : optional_positive) {
    if (auto problem = unset_or_positive(key, *value)) return problem;
  }
  return std::nullopt;
}

ActuatorParams actuator_params(const ActuatorSettings& settings) {
  const auto channel = [&](const ActuatorOverride& own) {
    return ActuatorChannel{own.bandwidth.value_or(settings.bandwidth),
                           own.max_deflection ? own.max_deflection : settings.max_deflection,
                           own.max_rate ? own.max_rate : settings.max_rate};
  };
  return ActuatorParams{channel(settings.fin), channel(settings.cavitator)};
}

std::optional<FieldProblem> AnalysisParams::validate(double body_radius) const {
  for (const auto& [key, value] : {std::pair{"analysis.bandwidth_from", bandwidth_from},
                                   std::pair{"analysis.sample_time_from", sample_time_from}}) {
    if (!(value > 0.0)) return FieldProblem{key, fmt::format("the bisection range must be > 0, got {}", value)};
  }
  if (!(bandwidth_to > bandwidth_from)) {
    return FieldProblem{"analysis.bandwidth_to",
                        fmt::format("must be > analysis.bandwidth_from = {}, got {}", bandwidth_from, bandwidth_to),
                        {"analysis.bandwidth_from"}};
  }
  if (!(sample_time_to > sample_time_from)) {
    return FieldProblem{"analysis.sample_time_to",
                        fmt::format("must be > analysis.sample_time_from = {}, got {}", sample_time_from,
                                    sample_time_to),
                        {"analysis.sample_time_from"}};
  }
  // The planing formula describes a transom partly outside the cavity: 0 < h0 < R.
  if (planing_immersion && !(*planing_immersion > 0.0 && *planing_immersion < body_radius)) {
    return FieldProblem{"analysis.planing_immersion",
                        fmt::format("the frozen contact must plane, 0 < h0 < R = {} m, got {}", body_radius,
                                    *planing_immersion),
                        {"vehicle.R"}};
  }
  if (planing_angle && !(std::abs(*planing_angle) < 0.5)) {
    return FieldProblem{"analysis.planing_angle",
                        fmt::format("must lie in the small-angle range |alpha0| < 0.5 rad, got {}", *planing_angle)};
  }
  return std::nullopt;
}

namespace {

// The vehicle key whose default alone restores `holds` (a property of the
// paper's vehicle); failing that, the first vehicle key that differs from its
// default, the others related. `lacks` ends the reason, e.g. "makes the
// vehicle's linear model not finite".
FieldProblem vehicle_problem(const Scenario& scenario, bool (*holds)(const LinearModel&), std::string_view lacks) {
  const Scenario defaults;
  std::vector<std::string> changed, values;
  for (const std::string& key : scenario_keys()) {
    const std::optional<FieldValue> value = get_field(scenario, key), default_value = get_field(defaults, key);
    if (!key.starts_with("vehicle.") || value == default_value) continue;
    Scenario trial = scenario;
    set_field(trial, key, *default_value, "default");
    if (holds(linear_model(trial.vehicle))) return {key, fmt::format("{} makes {}", value_text(*value), lacks)};
    changed.push_back(key);
    values.push_back(fmt::format("{} = {}", key, value_text(*value)));
  }
  std::string reason = fmt::format("{} together make {}", fmt::join(values, ", "), lacks);
  if (changed.empty()) return {"vehicle", std::move(reason)};
  // One of the keys, so that the message names where it was given.
  std::string first = changed.front();
  changed.erase(changed.begin());
  return {std::move(first), std::move(reason), std::move(changed)};
}

std::optional<FieldProblem> find_range_problem(const Scenario& s) {
  for (auto problem : {s.vehicle.validate(), s.noise.validate(), s.actuator.validate(), s.controller.validate(),
                       s.maneuver.validate(), s.simulation.validate()}) {
    if (problem) return problem;
  }
  if (!is_finite_model(linear_model(s.vehicle))) {
    return vehicle_problem(s, is_finite_model,
                           "the vehicle's linear model not finite (A, B, gravity or planing terms)");
  }
  const std::vector<std::string> profile_keys = {"vehicle.sigma", "vehicle.Cx0", "vehicle.Rn", "vehicle.L",
                                                 "vehicle.R"};
  const CavityGeometry cavity = cavity_geometry(s.vehicle, s.transom_radius);
  if (!s.transom_radius) {
    // Logvinovich's profile holds for a cavity longer than the body and a positive K.
    const double K = 1.0 - 4.5 * s.vehicle.sigma / (1.0 + s.vehicle.sigma);
    if (cavity.half_length <= 0.0 || K <= 0.0 || s.vehicle.L >= 2.0 * cavity.half_length ||
        !std::isfinite(cavity.transom_radius)) {
      return FieldProblem{"cavity.Rc",
                          fmt::format("the cavity profile does not reach the transom (sigma = {}, cavity length "
                                      "2 Lk = {} m, body length L = {} m); set cavity.Rc directly",
                                      s.vehicle.sigma, 2.0 * cavity.half_length, s.vehicle.L),
                          profile_keys};
    }
  }
  if (cavity.transom_radius <= s.vehicle.R) {
    return FieldProblem{"cavity.Rc",
                        fmt::format("{}Rc = {} m must exceed the body radius R = {} m",
                                    s.transom_radius ? "" : "the derived ", cavity.transom_radius, s.vehicle.R),
                        profile_keys};
  }
  if (auto problem = find_unit_problem(s)) return problem;
  const double tau = cavity_delay(s.vehicle);
  if (s.simulation.dt > tau) {
    return FieldProblem{"simulation.dt",
                        fmt::format("must not exceed the cavity delay tau = L/V = {} s, got {}", tau, s.simulation.dt),
                        {"vehicle.L", "vehicle.V"}};
  }
  if (s.simulation.duration / s.simulation.dt > max_steps) {
    return FieldProblem{"simulation.dt",
                        fmt::format("gives {:.3g} steps over simulation.duration = {} s; at most {:.0e} are allowed",
                                    s.simulation.duration / s.simulation.dt, s.simulation.duration, max_steps),
                        {"simulation.duration"}};
  }
  if (tau / s.simulation.dt > max_steps) {
    return FieldProblem{"simulation.dt",
                        fmt::format("gives {:.3g} steps of the cavity delay tau = L/V = {} s to remember; at most "
                                    "{:.0e} are allowed",
                                    tau / s.simulation.dt, tau, max_steps),
                        {"vehicle.L", "vehicle.V"}};
  }
  if (s.controller.sample_time && !is_multiple(*s.controller.sample_time, s.simulation.dt)) {
    return FieldProblem{"controller.sample_time",
                        fmt::format("must be a positive multiple of simulation.dt = {}, got {}", s.simulation.dt,
                                    *s.controller.sample_time),
                        {"simulation.dt"}};
  }
  const double assumed_delay = tau * (1.0 + s.controller.delay_error);
  if (assumed_delay / controller_sample_time(s) > max_steps) {
    return FieldProblem{"controller.delay_error",
                        fmt::format("gives an assumed delay of {} s, more than {:.0e} controller samples to remember",
                                    assumed_delay, max_steps),
                        {"controller.sample_time", "simulation.dt"}};
  }
  if (s.controller.type == "receding_horizon") {
    if (auto problem = s.controller.receding_horizon.validate(assumed_delay, controller_sample_time(s))) return problem;
  }
  if (auto problem = memory_problem(s, tau, assumed_delay)) return problem;
  if (s.controller.type == "receding_horizon") {
    const ActuatorParams actuator = actuator_params(s.actuator);
    const Vector2 bandwidth(actuator.fin.bandwidth, actuator.cavitator.bandwidth);
    const LinearModel linear = make_vehicle(s.vehicle, s.transom_radius).linear;
    // A vehicle that cannot be decoupled is refused when the loop is built, with its own reason.
    if (has_invertible_decoupling(linear)) {
      if (auto problem = terminal_weight_problem(linear, bandwidth, s.controller.receding_horizon)) {
        // The prediction model is the vehicle's too.
        for (const std::string& key : scenario_keys()) {
          if (key.starts_with("vehicle.")) problem->related.push_back(key);
        }
        problem->related.push_back("cavity.Rc");
        return problem;
      }
    }
  }
  if (s.simulation.duration < s.simulation.dt) {
    return FieldProblem{"simulation.duration",
                        fmt::format("must be at least one step (simulation.dt = {} s), got {}", s.simulation.dt,
                                    s.simulation.duration),
                        {"simulation.dt"}};
  }
  if (s.maneuver.rise < s.simulation.dt) {
    return FieldProblem{"maneuver.rise",
                        fmt::format("must be at least one step (simulation.dt = {} s), got {}", s.simulation.dt,
                                    s.maneuver.rise),
                        {"simulation.dt"}};
  }
  if (s.discrete_sample_time && *s.discrete_sample_time <= 0.0) {
    return FieldProblem{"discrete.T", fmt::format("must be > 0, got {}", *s.discrete_sample_time)};
  }
  if (auto problem = s.analysis.validate(s.vehicle.R)) return problem;
  return std::nullopt;
}

}  // namespace

// In exact arithmetic M^-1 B_wq is invertible for every valid vehicle (its
// determinant is -n C^2 V^4 / (L det M)); it turns singular numerically when a
// parameter far out of range overflows, underflows or leaves the fins without
// effect (vehicle.n = 1e-12).
std::optional<FieldProblem> flight_problem(const Scenario& s) {
  if (has_invertible_decoupling(linear_model(s.vehicle))) return std::nullopt;
  return vehicle_problem(s, has_invertible_decoupling,
                         "the decoupling matrix M^-1 B_wq singular, so the inversion controller is undefined");
}

std::optional<FieldProblem> find_problem(const Scenario& s, ScenarioUse use) {
  if (auto problem = find_range_problem(s)) return problem;
  if (use == ScenarioUse::flown) return flight_problem(s);
  return std::nullopt;
}

void apply_overrides(Scenario& scenario, std::span<const Override> overrides, KeyOrigins& origins) {
  for (const Override& o : overrides) {
    set_field(scenario, o.key, parse_value(o.value, o.source, o.key), o.source);
    origins[o.key] = o.source;
  }
}

void validate(const Scenario& scenario, const KeyOrigins& origins, std::string_view fallback,
              std::span<const Override> overrides, ScenarioUse use) {
  const auto problem = find_problem(scenario, use);
  if (!problem) return;
  const auto origin_of = [&](const std::string& key) -> const std::string* {
    const auto it = origins.find(key);
    return it == origins.end() ? nullptr : &it->second;
  };
  std::vector<std::string> candidates = {problem->key};
  candidates.insert(candidates.end(), problem->related.begin(), problem->related.end());
  // The overrides are the last layer, so a key they set is the likeliest cause.
  const auto overridden = [&](const std::string& key) {
    return std::any_of(overrides.begin(), overrides.end(), [&](const Override& o) { return o.key == key; });
  };
  const std::string* blamed = nullptr;
  for (const auto& key : candidates) {
    if (overridden(key)) {
      blamed = &key;
      break;
    }
  }
  if (!blamed && !origin_of(problem->key)) {
    for (const auto& key : problem->related) {
      if (origin_of(key)) {
        blamed = &key;
        break;
      }
    }
  }
  if (!blamed || *blamed == problem->key) {
    const auto* origin = origin_of(problem->key);
    throw InputError(origin ? *origin : std::string(fallback), problem->key, problem->reason);
  }
  throw InputError(*origin_of(*blamed), *blamed, fmt::format("conflicts with {}: {}", problem->key, problem->reason));
}

namespace {

// A chain of bases longer than this is a cycle (a.toml based on itself, say).
constexpr int max_base_depth = 16;

// The sections only a sweep file has: a scenario reader that meets one tells
// the user which command reads it instead of failing on its first value.
constexpr std::string_view sweep_sections[] = {"grid", "monte_carlo", "set"};

// A layer is validated for `use`; a base only as analysed, since the layers
// above it may still change the vehicle.
Scenario parse_layer(std::string_view toml_text, std::string_view source, std::span<const Override> overrides,
                     const std::filesystem::path& base_dir, int depth, ScenarioUse use,
                     std::string_view file_name = {});

Scenario load_layer(const std::filesystem::path& file, std::span<const Override> overrides, int depth,
                    ScenarioUse use) {
  return parse_layer(read_input_file(file), file.string(), overrides, file.parent_path(), depth, use,
                     file.stem().string());
}

Scenario base_layer(std::string_view base, const std::filesystem::path& base_dir, std::string_view source,
                    int depth) {
  if (base == "paper") return paper_scenario();
  if (base == "defaults") return Scenario{};
  if (depth >= max_base_depth) {
    throw InputError(std::string(source), "base",
                     fmt::format("more than {} bases in a chain; does a file name itself as its base?", max_base_depth));
  }
  const std::filesystem::path file = base_dir / std::filesystem::path(base);
  try {
    return load_layer(file, {}, depth + 1, ScenarioUse::analysed);
  } catch (const InputError& e) {
    // A base that cannot be read is an error of the file that names it.
    if (e.source() != file.string() || e.key() != "file") throw;
    // "Paper", "default" and "paper.toml" (where no such file is) are the built-in bases misspelt.
    const std::string lower = lower_case(std::filesystem::path(base).stem().string());
    const std::vector<std::string> builtin =
        e.reason().find("did you mean") == std::string::npos ? closest(lower, {"paper", "defaults"}, 1)
                                                             : std::vector<std::string>{};
    throw InputError(std::string(source), "base",
                     fmt::format("{}: {}{}", file.string(), e.reason(),
                                 builtin.size() == 1 ? fmt::format("; did you mean \"{}\"?", builtin.front())
                                                     : std::string()));
  }
}

// The run's name: the file's `name` key, else the file's own name, else the
// base's (a dict or the command line alone).
Scenario parse_layer(std::string_view toml_text, std::string_view source, std::span<const Override> overrides,
                     const std::filesystem::path& base_dir, int depth, ScenarioUse use, std::string_view file_name) {
  toml::table table = parse_toml(toml_text, source);
  for (const std::string_view section : sweep_sections) {
    if (table.get(section)) {
      throw InputError(std::string(source), std::string(section),
                       fmt::format("[{}] belongs to a sweep file, not a scenario: run this file with `supercav "
                                   "sweep` (supercav.sweep in Python)",
                                   section));
    }
  }
  // Without a base a file starts from the paper scenario, like the command line
  // and the Python keyword arguments, so that a one-key file changes one key.
  std::string base = "paper";
  if (const toml::node* node = table.get("base")) {
    const auto* name = node->as_string();
    if (!name) {
      throw InputError(std::string(source), "base", "expected \"paper\", \"defaults\" or a scenario file name");
    }
    base = name->get();
    table.erase("base");
  }
  std::string run_name(file_name);
  if (const toml::node* node = table.get("name")) {
    const auto* name = node->as_string();
    if (!name || !is_run_name(name->get())) {
      throw InputError(std::string(source), "name",
                       fmt::format("expected the run's name as a string: {}", run_name_rule));
    }
    run_name = name->get();
    table.erase("name");
  }
  Scenario scenario = base_layer(base, base_dir, source, depth);
  if (!run_name.empty()) scenario.name = std::move(run_name);
  KeyOrigins origin;
  for (const TomlEntry& entry : dotted_entries(table, source)) {
    if (const auto* header = entry.node->as_table(); header && header->empty() && !header->is_inline()) {
      throw InputError(std::string(source), entry.key, "unknown table; " + table_suggestion(entry.key));
    }
    set_field(scenario, entry.key, scalar_value(*entry.node, source, entry.key), source);
    origin[entry.key] = std::string(source);
  }
  apply_overrides(scenario, overrides, origin);
  validate(scenario, origin, source, overrides, use);
  return scenario;
}

}  // namespace

Scenario parse_scenario(std::string_view toml_text, std::string_view source, std::span<const Override> overrides,
                        const std::filesystem::path& base_dir, ScenarioUse use) {
  return parse_layer(toml_text, source, overrides, base_dir, 0, use);
}

Scenario base_scenario(std::string_view base, const std::filesystem::path& base_dir, std::string_view source) {
  return base_layer(base, base_dir, source, 0);
}

Scenario paper_scenario() {
  // The embedded file spells out every key, so the defaults are only its canvas.
  Scenario s = parse_layer("base = \"defaults\"\n" + std::string(embedded_paper_toml), "<paper scenario>", {}, {},
                           0, ScenarioUse::flown);
  s.name = "paper";
  return s;
}

Scenario load_scenario(const std::optional<std::filesystem::path>& file, std::span<const Override> overrides,
                       ScenarioUse use) {
  if (!file) {
    Scenario s = parse_scenario("", "<paper scenario>", overrides, {}, use);
    s.name = "paper";
    return s;
  }
  return load_layer(*file, overrides, 0, use);
}

std::string to_toml(const Scenario& scenario) {
  const CavityGeometry cavity = cavity_geometry(scenario.vehicle, scenario.transom_radius);
  const auto derived = [&](std::string_view key) -> std::string {
    if (key == "cavity.Rc") return fmt::format("{} (Logvinovich profile)", toml_value_text(cavity.transom_radius));
    if (key == "controller.sample_time") return fmt::format("{} (= simulation.dt)", toml_value_text(scenario.simulation.dt));
    if (key == "discrete.T") return fmt::format("{} (= tau = L/V)", toml_value_text(cavity_delay(scenario.vehicle)));
    if (key.starts_with("actuator.fin.") || key.starts_with("actuator.cavitator.")) {
      return fmt::format("unset (= actuator.{})", leaf_of(key));
    }
    if (key == "validity.max_immersion") return fmt::format("{} (= vehicle.R)", toml_value_text(scenario.vehicle.R));
    if (key.starts_with("analysis.planing_")) return "unset (at the deepest point of the paper run)";
    return "unset (no limit)";
  };
  // A name from a file's name that no name key could give ("." from "..toml")
  // stays out, so that the file still reads back.
  std::string out = fmt::format("# supercav scenario {}, fully resolved\n", toml_string(scenario.name));
  if (is_run_name(scenario.name)) out += fmt::format("name = {}\n", toml_string(scenario.name));
  std::string section;
  for_each_field(scenario, [&](std::string_view key, const auto& field) {
    if (section_of(key) != section) {
      section = section_of(key);
      out += fmt::format("\n[{}]\n", section);
    }
    using Field = std::decay_t<decltype(field)>;
    const std::string leaf = leaf_of(key);
    std::string line;
    if constexpr (std::is_same_v<Field, std::optional<double>>) {
      if (field) line = fmt::format("{} = {}", leaf, toml_value_text(*field));
      else line = fmt::format("# {} = {}", leaf, derived(key));
    } else if constexpr (std::is_same_v<Field, double>) {
      line = fmt::format("{} = {}", leaf, toml_value_text(field));
    } else if constexpr (std::is_same_v<Field, bool>) {
      line = fmt::format("{} = {}", leaf, field ? "true" : "false");
    } else if constexpr (std::is_same_v<Field, std::string>) {
      line = fmt::format("{} = {:?}", leaf, field);
    } else {
      line = fmt::format("{} = {}", leaf, field);
    }
    out += fmt::format("{:<31} # {}\n", line, unit_comment(key));
  });
  return out;
}

double controller_sample_time(const Scenario& scenario) {
  return scenario.controller.sample_time.value_or(scenario.simulation.dt);
}

bool is_run_name(std::string_view name) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string_view::npos) return false;
  if (!is_utf8(name)) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto byte = static_cast<unsigned char>(name[i]);
    if (byte < 0x20 || byte == 0x7f) return false;
    // U+0080..U+009F are 0xC2 0x80..0x9F in UTF-8.
    if (byte == 0xc2 && i + 1 < name.size() && static_cast<unsigned char>(name[i + 1]) <= 0x9f) return false;
  }
  return true;
}

}  // namespace supercav

#pragma once
/// Scenarios: every input of a run as one typed struct, parsed and validated
/// once at the edge (TOML files, `--set key.path=value`, Python dicts, sweeps).

#include "supercav/controller.hpp"
#include "supercav/dynamics.hpp"
#include "supercav/field_problem.hpp"
#include "supercav/noise.hpp"
#include "supercav/reference.hpp"
#include "supercav/simulator.hpp"
#include "supercav/vehicle.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace supercav {

/// Bad input: carries where it came from (a file, "--set", a sweep file), the
/// dotted key and the reason. what() is the one-line message "source: key: reason".
class InputError : public std::runtime_error {
 public:
  InputError(std::string source, std::string key, std::string reason);
  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_, key_, reason_;
};

/// One channel's settings in [actuator.fin] or [actuator.cavitator]; each set
/// value overrides the one [actuator] gives both channels.
struct ActuatorOverride {
  std::optional<double> bandwidth;       ///< rad/s
  std::optional<double> max_deflection;  ///< rad
  std::optional<double> max_rate;        ///< rad/s
};

/// Scenario section [actuator] as written: settings for both channels and
/// per-channel overrides. `actuator_params` resolves them.
struct ActuatorSettings {
  double bandwidth = 200.0;              ///< omega_a, rad/s
  std::optional<double> max_deflection;  ///< rad, none by default
  std::optional<double> max_rate;        ///< rad/s, none by default
  ActuatorOverride fin;
  ActuatorOverride cavitator;

  /// The first setting that is not > 0 ("actuator.*").
  std::optional<FieldProblem> validate() const;
};

/// The two channels the settings describe: each override replaces the shared value.
ActuatorParams actuator_params(const ActuatorSettings& settings);

/// Settings of `supercav analyze` beyond the model (scenario section [analysis]).
struct AnalysisParams {
  double bandwidth_from = 1.0;       ///< rad/s: slow end of the loop's actuator-bandwidth bisection
  double bandwidth_to = 1e4;         ///< rad/s: fast end
  double sample_time_from = 1e-6;    ///< s: short end of the loop's sample-time bisection
  double sample_time_to = 0.1;       ///< s: long end
  std::optional<double> planing_immersion;  ///< h0 of the frozen planing contact, m (unset: the paper run's deepest point)
  std::optional<double> planing_angle;      ///< alpha0 of the frozen contact, rad (unset: the paper run's deepest point)

  /// The first bad setting ("analysis.*"): a bisection end <= 0 or a `_to` not
  /// above its `_from`; a contact outside the planing region 0 < h0 < R
  /// (`body_radius`), or an angle outside the small-angle range |alpha0| < 0.5 rad.
  std::optional<FieldProblem> validate(double body_radius) const;
};

/// A complete run description. Default member values are the model's defaults
/// (no wall noise, pitch_alignment = 1); `paper_scenario()` is the paper's case.
struct Scenario {
  std::string name = "default";           ///< used for the output folder
  VehicleParams vehicle;
  std::optional<double> transom_radius;   ///< cavity.Rc override, m
  NoiseParams noise;
  ActuatorSettings actuator;
  ControllerParams controller;
  ManeuverParams maneuver;
  SimulationOptions simulation;
  std::optional<double> discrete_sample_time;  ///< discrete.T for the analysis, s (unset: tau)
  AnalysisParams analysis;
};

/// Calls f(key, field) for every scenario key in file order; `field` is a
/// reference to a double, std::optional<double>, bool, int, std::uint64_t or
/// std::string.
template <class S, class F>
void for_each_field(S& s, F&& f) {
  f("vehicle.g", s.vehicle.g);
  f("vehicle.m", s.vehicle.m);
  f("vehicle.n", s.vehicle.n);
  f("vehicle.Cx0", s.vehicle.Cx0);
  f("vehicle.sigma", s.vehicle.sigma);
  f("vehicle.Rn", s.vehicle.Rn);
  f("vehicle.R", s.vehicle.R);
  f("vehicle.L", s.vehicle.L);
  f("vehicle.V", s.vehicle.V);
  f("vehicle.rho", s.vehicle.rho);
  f("cavity.Rc", s.transom_radius);
  f("cavity.noise.amplitude", s.noise.amplitude);
  f("cavity.noise.bandwidth", s.noise.bandwidth);
  f("cavity.noise.seed", s.noise.seed);
  f("actuator.bandwidth", s.actuator.bandwidth);
  f("actuator.max_deflection", s.actuator.max_deflection);
  f("actuator.max_rate", s.actuator.max_rate);
  f("actuator.fin.bandwidth", s.actuator.fin.bandwidth);
  f("actuator.fin.max_deflection", s.actuator.fin.max_deflection);
  f("actuator.fin.max_rate", s.actuator.fin.max_rate);
  f("actuator.cavitator.bandwidth", s.actuator.cavitator.bandwidth);
  f("actuator.cavitator.max_deflection", s.actuator.cavitator.max_deflection);
  f("actuator.cavitator.max_rate", s.actuator.cavitator.max_rate);
  f("controller.type", s.controller.type);
  f("controller.delay_error", s.controller.delay_error);
  f("controller.sample_time", s.controller.sample_time);
  f("controller.planing_compensation", s.controller.planing_compensation);
  f("controller.gains.k110", s.controller.gains.k110);
  f("controller.gains.k111", s.controller.gains.k111);
  f("controller.gains.k220", s.controller.gains.k220);
  f("controller.gains.k221", s.controller.gains.k221);
  f("controller.receding_horizon.horizon", s.controller.receding_horizon.horizon);
  f("controller.receding_horizon.prediction_step", s.controller.receding_horizon.prediction_step);
  f("controller.receding_horizon.move_steps", s.controller.receding_horizon.move_steps);
  f("controller.receding_horizon.solve_interval", s.controller.receding_horizon.solve_interval);
  f("controller.receding_horizon.depth_weight", s.controller.receding_horizon.depth_weight);
  f("controller.receding_horizon.pitch_weight", s.controller.receding_horizon.pitch_weight);
  f("controller.receding_horizon.input_weight", s.controller.receding_horizon.input_weight);
  f("controller.receding_horizon.rate_weight", s.controller.receding_horizon.rate_weight);
  f("controller.receding_horizon.immersion_limit", s.controller.receding_horizon.immersion_limit);
  f("controller.receding_horizon.immersion_weight", s.controller.receding_horizon.immersion_weight);
  f("maneuver.amplitude", s.maneuver.amplitude);
  f("maneuver.start", s.maneuver.start);
  f("maneuver.rise", s.maneuver.rise);
  f("maneuver.hold", s.maneuver.hold);
  f("maneuver.pitch_alignment", s.maneuver.pitch_alignment);
  f("simulation.duration", s.simulation.duration);
  f("simulation.dt", s.simulation.dt);
  f("simulation.max_depth_error", s.simulation.max_depth_error);
  f("output.decimate", s.simulation.decimate);
  f("validity.max_immersion", s.simulation.validity.max_immersion);
  f("validity.max_pitch", s.simulation.validity.max_pitch);
  f("validity.max_planing_angle", s.simulation.validity.max_planing_angle);
  f("validity.max_angle_of_attack", s.simulation.validity.max_angle_of_attack);
  f("discrete.T", s.discrete_sample_time);
  f("analysis.bandwidth_from", s.analysis.bandwidth_from);
  f("analysis.bandwidth_to", s.analysis.bandwidth_to);
  f("analysis.sample_time_from", s.analysis.sample_time_from);
  f("analysis.sample_time_to", s.analysis.sample_time_to);
  f("analysis.planing_immersion", s.analysis.planing_immersion);
  f("analysis.planing_angle", s.analysis.planing_angle);
}

/// All scenario keys, in file order.
std::vector<std::string> scenario_keys();
/// Whether `key` is one of them.
bool is_scenario_key(std::string_view key);
/// The tables that hold scenario keys, sorted: "actuator", "actuator.fin",
/// "cavity", "cavity.noise", ... (every prefix of a key up to a dot).
std::vector<std::string> scenario_tables();

/// A value for one key before it is checked against the key's type.
using FieldValue = std::variant<bool, std::int64_t, double, std::string>;

/// The value as messages and results.csv spell it: true/false, integers, and
/// doubles in their shortest form that reads back exactly.
std::string value_text(const FieldValue& value);

/// "expected a number, got X" for a value of the number key `key` that is not
/// one, with the hint of a quoted number with a unit ("30Hz": give the number
/// alone, in rad/s (30Hz would be 188.5)).
std::string not_a_number_reason(const FieldValue& value, std::string_view key);

/// `text` as a TOML basic string: quoted, with '"', '\\' and control
/// characters escaped.
std::string toml_string(std::string_view text);

/// As value_text, but as TOML: a double always reads back as a float ("3.0",
/// not "3"), a string is toml_string.
std::string toml_value_text(const FieldValue& value);

/// Sets `key` to `value`; throws InputError(source, key, ...) for an unknown key,
/// a wrong type or a non-finite number. Does not check ranges (see validate).
void set_field(Scenario& scenario, std::string_view key, const FieldValue& value,
               std::string_view source);

/// The current value of `key` as written to a file (unset optionals: nullopt).
/// Throws InputError("scenario", key, ...) for an unknown key.
std::optional<FieldValue> get_field(const Scenario& scenario, std::string_view key);

/// Parses a TOML value literal ("0.2", "true", "15", "\"name\"") as given to
/// --set; a bare word ("receding_horizon") is taken as a string.
FieldValue parse_value(std::string_view literal, std::string_view source, std::string_view key);

/// Where each key's value came from (a file name, "--set", ...), for messages.
using KeyOrigins = std::map<std::string, std::string, std::less<>>;

/// A `key.path=value` override, split but not yet applied. `source` names where
/// it was given in messages: "--set" on the command line, e.g.
/// "supercav.simulate keyword argument" from Python.
struct Override {
  std::string key;
  std::string value;
  std::string source = "--set";
};

/// Applies `overrides` in order (the last layer) and records each key's origin.
void apply_overrides(Scenario& scenario, std::span<const Override> overrides, KeyOrigins& origins);

/// Splits "key.path=value"; throws InputError("--set", text, ...) without '='.
Override parse_override(std::string_view text);

/// What a scenario is read for, which decides the checks it must pass.
enum class ScenarioUse {
  analysed,  ///< described by the analysis, which reports a vehicle whose inputs do not decouple
  flown,     ///< simulated: the inversion controller needs an invertible decoupling matrix too
};

/// The first failing range check of `scenario`: each section's own validate(),
/// then the checks that combine sections, then for a flown `use` the
/// decoupling matrix M^-1 B_wq; nullopt when it is valid. A vehicle property
/// that fails names the vehicle key whose default alone restores it; failing
/// that, the first of the vehicle keys that differ from their defaults, the
/// others related.
std::optional<FieldProblem> find_problem(const Scenario& scenario, ScenarioUse use = ScenarioUse::analysed);

/// The check a flown use adds: the decoupling matrix; nullopt when it is invertible.
std::optional<FieldProblem> flight_problem(const Scenario& scenario);

/// Throws InputError for the first failing check, naming the key to change and
/// where it was set. That is the checked key, unless a combined check fails and
/// a related key was set by one of `overrides` (or only a related key was set at
/// all): then the message names that key, e.g. "--set: vehicle.V: conflicts with
/// simulation.dt: ...". Keys without an origin are blamed on `fallback`.
void validate(const Scenario& scenario, const KeyOrigins& origins, std::string_view fallback,
              std::span<const Override> overrides = {}, ScenarioUse use = ScenarioUse::analysed);

/// A name that can be an output folder's and that a file's first lines can
/// hold: no separator, no control character (C0, DEL, C1), UTF-8 (a TOML file
/// is; a file's name need not be). `run_name_rule` says so in a message.
bool is_run_name(std::string_view name);
inline constexpr std::string_view run_name_rule = "not empty, no '/' or control character, not \".\" or \"..\"";

/// The paper scenario (the embedded copy of scenarios/paper.toml).
Scenario paper_scenario();

/// Reads a scenario: from `file` (or the embedded paper scenario without one),
/// then the overrides in order, then validation for `use`. Errors name the file
/// or "--set", the key and the reason. The name is the file's stem or "paper".
///
/// A file starts from its `base`: "paper" (the default: the embedded paper
/// scenario), "defaults" (the model's defaults, `Scenario{}`) or another
/// scenario file, relative to this one; then its own keys apply. A file with
/// a sweep's [grid], [set] or [monte_carlo] is refused with a pointer to `sweep`.
Scenario load_scenario(const std::optional<std::filesystem::path>& file,
                       std::span<const Override> overrides = {}, ScenarioUse use = ScenarioUse::analysed);

/// Parses TOML text as load_scenario does a file; `source` names it in errors
/// and `base_dir` resolves a relative `base`.
Scenario parse_scenario(std::string_view toml_text, std::string_view source,
                        std::span<const Override> overrides = {}, const std::filesystem::path& base_dir = {},
                        ScenarioUse use = ScenarioUse::analysed);

/// The scenario a `base` names ("paper", "defaults" or a file relative to
/// `base_dir`); `source` names the file that asked, in errors.
Scenario base_scenario(std::string_view base, const std::filesystem::path& base_dir, std::string_view source);

/// The scenario as TOML, every key written; derived values of unset optional
/// keys appear as comments. Parsing the result gives back the same scenario.
std::string to_toml(const Scenario& scenario);

/// The controller's sample time, s: controller.sample_time or dt.
double controller_sample_time(const Scenario& scenario);

}  // namespace supercav

#pragma once
/// Checks that catch what a new user gets wrong most: misspelt or misplaced keys,
/// degrees where radians are meant, hertz where rad/s are meant.

#include "supercav/scenario.hpp"

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// Levenshtein distance between `a` and `b` (insertions, deletions, substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The likeliest intended keys for an unknown scenario key: "did you mean
/// actuator.bandwidth?". Candidates are the keys within two edits (or a quarter
/// of its length), else the keys that end with it ("noise.amplitude" ->
/// cavity.noise.amplitude), else the keys with its last part ("amplitude" ->
/// cavity.noise.amplitude or maneuver.amplitude); without any, a pointer to
/// `supercav keys`. A table's name gets its keys ("cavity.noise is a table: did
/// you mean cavity.noise.amplitude, ...?"); `section_words`, the words of the
/// file section the key is in (runs, seed in [monte_carlo]), come first.
std::string key_suggestion(std::string_view key, const std::vector<std::string>& section_words = {});
/// The candidates nearest to `name` within `within` edits (0: two, or a quarter
/// of its length): the guesses of a "did you mean" hint, empty when none is close.
std::vector<std::string> closest(std::string_view name, const std::vector<std::string>& candidates,
                                 std::size_t within = 0);
/// The same for an unknown table name: "did you mean [actuator]?" among the
/// tables that hold scenario keys, else key_suggestion(table).
std::string table_suggestion(std::string_view table);

/// An angle in radians beyond pi/2: almost certainly degrees. The reason names
/// the degree value the number would be and the radians it probably meant.
std::optional<FieldProblem> find_unit_problem(const Scenario& scenario);

/// Values that are valid but look like a unit mix-up, as one-line warnings
/// "key: reason": an actuator bandwidth that reads as hertz, slower than half
/// the slowest tracking pole of controller.gains while 2 pi times it would
/// not be (only when `gains_fly`: the paper's law, which those poles describe,
/// flies or is analysed); a delay error that reads as a percentage.
std::vector<std::string> unit_warnings(const Scenario& scenario, bool gains_fly);

/// "simulation.duration: ... is not a whole number of steps ...; the run ends
/// at the next step, t = ..." for a duration between two steps, since the run
/// goes on past the time asked for.
std::optional<std::string> duration_warning(const SimulationOptions& simulation);

/// Why runs that differ only in their noise seed all fly one run
/// ("cavity.noise.amplitude = 0, so noise seeds change nothing"), or nothing
/// when their seeds matter: without wall noise (amplitude 0 in `noise`, and
/// `amplitude_varies` false: no run sets another amplitude) no draw reaches the gap.
std::optional<std::string> why_seeds_fly_one_run(const NoiseParams& noise, bool amplitude_varies);

/// Whether the paper's law, which controller.gains describe, is among the
/// controller types flown.
bool paper_law_flies(std::span<const std::string> flown);

/// The warnings of a run flown by the scenario's own controller: unit_warnings
/// (the bandwidth check only when the paper's law, whose poles it compares
/// with, flies), a duration between two steps (the run ends at the next),
/// and each setting of another controller type
/// (controller.gains.* under receding_horizon, say), set away from its
/// default, that the controller flown does not read.
std::vector<std::string> flight_warnings(const Scenario& scenario);

/// The warnings of a run flown by a controller of the user's (a Python
/// function): a duration between two steps. The controller settings (gains,
/// assumed delay, controller types) are not checked, since what the function
/// reads is its own.
std::vector<std::string> custom_controller_warnings(const Scenario& scenario);

/// "key: has no effect: only controller.type = "X" reads it" when the one
/// controller type that reads the key is none of the types flown, and the
/// like for a key only supercav analyze reads (analysis.*, discrete.T) and
/// for a shared actuator setting that both channels of `scenario` set for
/// themselves; nullopt when the runs read the key.
std::optional<std::string> unread_key_warning(const Scenario& scenario, std::string_view key,
                                              std::span<const std::string> flown);

/// "key: has no effect on the analysis: only a run reads it" for a key the
/// analysis does not read (the manoeuvre, the wall noise, the validity
/// envelope, the receding-horizon settings, the run's length and output; the
/// step when controller.sample_time is set), and the shared-actuator warning
/// of unread_key_warning; nullopt for a key the analysis reads.
std::optional<std::string> unanalysed_key_warning(const Scenario& scenario, std::string_view key);

/// The warnings of supercav analyze: unit_warnings and, for each key the user
/// overrode (`set_keys`: a file's own run settings are expected), unanalysed_key_warning.
std::vector<std::string> analysis_warnings(const Scenario& scenario, std::span<const std::string> set_keys);

}  // namespace supercav

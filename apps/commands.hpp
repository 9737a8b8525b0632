#pragma once
// Subcommands of the supercav CLI. Each add_*_command registers its options on
// `app` and, when chosen, stores the work to run in `action`; main runs it and
// turns errors into exit codes (bad input 2, anything else 1).

#include "supercav/scenario.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace supercav::cli {

using Action = std::function<int()>;

/// The scenario a subcommand reads: optional FILE and repeated --set.
struct ScenarioArgs {
  std::optional<std::string> file;
  std::vector<std::string> sets;
};

/// Adds the FILE positional and the --set option to `command`.
void add_scenario_options(CLI::App* command, ScenarioArgs& args);

/// Loads and validates the scenario named by `args` for `use` (throws
/// InputError) and prints the warnings of that use: flight_warnings for a run
/// with its own controller, analysis_warnings for the analysis of the paper's
/// law on it, whatever the controller type.
Scenario load_scenario(const ScenarioArgs& args, ScenarioUse use);

/// Each warning on stderr as "supercav: warning: ...".
void print_warnings(const std::vector<std::string>& warnings);

/// Adds the repeated --set KEY=VALUE option, one value per --set, so that a
/// FILE after it stays the positional argument.
CLI::Option* add_set_option(CLI::App* command, std::vector<std::string>& sets, const std::string& help);

/// `out` when given, else out/<name>; a name that is no folder name ("." or
/// "..", from a file called "..toml") or is longer than `longest_name` bytes
/// (max_run_folder_name, max_folder_name) needs --out (InputError).
std::filesystem::path output_folder(const std::optional<std::string>& out, const std::string& name,
                                    std::size_t longest_name);

/// Most threads --jobs accepts; --jobs 0 is all cores, as the default and
/// Python's jobs=0.
inline constexpr std::uint64_t max_jobs = 1024;

/// Accepts a whole number from `min` to `max` ("-1", "1e3" and "2.0" are refused).
CLI::Validator count_in_range(std::uint64_t min, std::uint64_t max);

void add_simulate_command(CLI::App& app, Action& action);
void add_analyze_command(CLI::App& app, Action& action);
void add_sweep_command(CLI::App& app, Action& action);     ///< supercav sweep FILE [--jobs N] [--out DIR] [--resume]
void add_boundary_command(CLI::App& app, Action& action);  ///< supercav boundary [FILE] --key K --from A --to B
void add_keys_command(CLI::App& app, Action& action);      ///< supercav keys [--json]

}  // namespace supercav::cli

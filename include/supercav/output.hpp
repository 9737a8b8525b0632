#pragma once
/// Run outputs on disk: trajectory.csv, planing_episodes.csv, metrics.json,
/// scenario.toml (or an export).

#include "supercav/closed_loop.hpp"
#include "supercav/export.hpp"
#include "supercav/scenario.hpp"
#include "supercav/simulator.hpp"

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// Metrics as a JSON object in report order; an event time of an event that did
/// not happen is null (is_unset_event_time).
nlohmann::ordered_json metrics_json(const Metrics& metrics);

/// What a user of run `name` must be told: that it left the validity envelope
/// (when, and the check that failed), that it diverged (when, and why). Empty for a run
/// that did neither. The command prints them, Python warns with them.
std::vector<std::string> run_warnings(std::string_view name, const Metrics& metrics);

/// The CSV header line of `trajectory_columns`, with its newline.
std::string trajectory_csv_header();

/// Appends rows [first, end) of the trajectory to `out` as CSV lines; mode as an integer.
void append_trajectory_csv_rows(std::string& out, const Trajectory& trajectory, std::size_t first, std::size_t end);

/// The whole trajectory as CSV: the header, then every row.
std::string trajectory_csv(const Trajectory& trajectory);

/// planing_episodes.csv: a header "start,end,mode", then one line per episode
/// (times in s, mode 1 bottom or 2 top as in the trajectory's mode column).
std::string planing_episodes_csv(std::span<const PlaningEpisode> episodes);

/// Writes one run into the run folder `dir` (StagedFolder: it appears whole or
/// not at all): for csv trajectory.csv (streamed in blocks of rows),
/// planing_episodes.csv, metrics.json and scenario.toml; otherwise export.hpp's run_files. An earlier
/// run folder is replaced only with `replace` (--force); anything else at `dir`
/// is refused (InputError, nothing written). Throws std::runtime_error on an I/O
/// failure, leaving `dir` as it was.
void write_run(const std::filesystem::path& dir, const Scenario& scenario, const SimulationResult& result,
               ExportFormat format, bool replace);

}  // namespace supercav

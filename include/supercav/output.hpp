#pragma once
/// Run outputs on disk: trajectory.csv, metrics.json, scenario.toml.

#include "supercav/export.hpp"
#include "supercav/scenario.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/simulator.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace supercav {

/// Metrics as a JSON object in report order; diverged_at is null for a run that
/// did not diverge.
nlohmann::ordered_json metrics_json(const Metrics& metrics);

/// The trajectory as CSV with a header of `trajectory_columns`; mode as an integer.
std::string trajectory_csv(const Trajectory& trajectory);

/// Writes `files` (name -> contents) into `dir` so that `dir` appears whole or
/// not at all: everything goes to a sibling temporary folder first, which then
/// replaces `dir`. A trailing slash is ignored; ".", ".." or "/" throw InputError.
/// Throws std::runtime_error on an I/O failure, leaving `dir` as it was.
void write_folder_atomically(const std::filesystem::path& dir,
                             const std::vector<std::pair<std::string, std::string>>& files);

/// The files of one run in `format` (export.hpp's run_files; by default
/// trajectory.csv, metrics.json and scenario.toml), written atomically.
void write_run(const std::filesystem::path& dir, const Scenario& scenario, const SimulationResult& result,
               ExportFormat format = ExportFormat::csv);

}  // namespace supercav

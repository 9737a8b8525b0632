#pragma once
/// One-file exports of a run for other tools: MATLAB/Octave .mat (level 5) and
/// HDF5. Both hold the same tree: name, trajectory (one column vector per
/// trajectory column), planing_episodes (columns start, end, mode), metrics (scalars), scenario (nested by the dots of its
/// keys; unset keys absent), scenario_toml (the resolved scenario's text),
/// units (the unit of every trajectory column and metric) and supercav_version.

#include "supercav/scenario.hpp"
#include "supercav/simulator.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace supercav {

/// `supercav simulate --format`: the classic folder (trajectory.csv,
/// metrics.json, scenario.toml), run.mat or run.h5.
enum class ExportFormat { csv, mat, hdf5 };

/// "csv", "mat" or "hdf5"; throws InputError("--format", text, ...) otherwise.
ExportFormat parse_export_format(std::string_view text);

/// A node of the exported tree: a group of named children or one value (a
/// scalar number, flag, integer or text, or a column of any of these).
struct ExportNode {
  using Value = std::variant<std::monostate, std::vector<double>, double, bool, std::int64_t, std::string,
                             std::vector<bool>, std::vector<std::int64_t>, std::vector<std::string>>;
  using Children = std::vector<std::pair<std::string, ExportNode>>;

  // Declared, not an aggregate: clang cannot decide whether a recursive
  // aggregate is default-constructible (std::pair asks while it is incomplete).
  explicit ExportNode(Value value = {}, Children children = {});

  Value value;  ///< std::monostate for a group
  Children children;

  /// The child `name`, appended as an empty group when absent.
  ExportNode& child(std::string_view name);
};

/// The tree of one run (see the file comment).
ExportNode run_tree(const Scenario& scenario, const SimulationResult& result);

/// The tree as the bytes of a MAT-file, level 5 (readable by MATLAB, Octave's
/// `load` and scipy.io.loadmat): each top-level child a variable, groups as
/// structs, number columns as n-by-1 doubles, flags as logicals, integers as
/// int64, text as char rows (a text column as an n-by-1 cell array). Field names
/// must be at most 31 characters.
std::string mat_file(const ExportNode& root);

/// The tree as the bytes of an HDF5 file (built in memory): groups as groups,
/// values as datasets, columns one-dimensional (text as variable-length UTF-8
/// strings, flags as h5py's boolean enum).
std::string hdf5_file(const ExportNode& root);

/// The files of a run folder in `format` but for trajectory.csv, which
/// write_run streams in blocks: planing_episodes.csv, metrics.json and
/// scenario.toml for csv; run.mat or run.h5 plus scenario.toml (so the folder can
/// still be rerun) otherwise.
std::vector<std::pair<std::string, std::string>> run_files(const Scenario& scenario, const SimulationResult& result,
                                                           ExportFormat format);

}  // namespace supercav

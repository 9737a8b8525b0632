#include "supercav/output.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/number_text.hpp"

#include "supercav/export.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace supercav {

namespace fs = std::filesystem;

nlohmann::ordered_json metrics_json(const Metrics& metrics) {
  nlohmann::ordered_json j;
  for_each_metric(metrics, [&](std::string_view name, auto value) { j[std::string(name)] = value; });
  if (!metrics.diverged) j["diverged_at"] = nullptr;
  return j;
}

std::string trajectory_csv(const Trajectory& trajectory) {
  std::string out;
  for (std::size_t c = 0; c < trajectory_columns.size(); ++c) {
    out += c ? "," : "";
    out += trajectory_columns[c];
  }
  out += '\n';
  constexpr std::size_t mode_column = 11;
  static_assert(trajectory_columns[mode_column] == "mode");
  // One reservation for the whole text: every cell fits max_number_chars and its separator.
  out.reserve(out.size() + trajectory.rows() * trajectory_columns.size() * (max_number_chars + 1));
  for (std::size_t r = 0; r < trajectory.rows(); ++r) {
    for (std::size_t c = 0; c < trajectory_columns.size(); ++c) {
      const double v = trajectory.columns[c][r];
      if (c) out += ',';
      if (c == mode_column) append_integer(out, static_cast<long long>(v));
      else append_number(out, v);
    }
    out += '\n';
  }
  return out;
}

void write_folder_atomically(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& files) {
  fs::path target = dir.lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // "runs/x/" names runs/x
  if (target.empty() || target == "." || target == ".." || target.filename() == "..") {
    throw InputError("--out", dir.string(), "must name a folder to create or replace");
  }
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string tag = fmt::format(".{}.tmp-{}", target.filename().string(), ::getpid());
  const fs::path staging = parent / tag;
  const fs::path retired = parent / (tag + "-old");
  try {
    fs::create_directories(parent);
    fs::remove_all(staging);
    fs::create_directory(staging);
    for (const auto& [name, contents] : files) {
      std::ofstream out(staging / name, std::ios::binary);
      out << contents;
      out.close();
      if (!out) throw std::runtime_error(fmt::format("{}: cannot write {}", target.string(), name));
    }
    if (fs::exists(target)) fs::rename(target, retired);
    fs::rename(staging, target);
    fs::remove_all(retired);
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    if (!fs::exists(target, ignored) && fs::exists(retired, ignored)) fs::rename(retired, target, ignored);
    const auto* fs_error = dynamic_cast<const fs::filesystem_error*>(&e);
    throw std::runtime_error(fs_error ? fmt::format("{}: {}", target.string(), fs_error->code().message())
                                      : std::string(e.what()));
  }
}

void write_run(const fs::path& dir, const Scenario& scenario, const SimulationResult& result, ExportFormat format) {
  write_folder_atomically(dir, run_files(scenario, result, format));
}

}  // namespace supercav

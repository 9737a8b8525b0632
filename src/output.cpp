#include "supercav/output.hpp"

#include "supercav/io.hpp"
#include "supercav/number_text.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace supercav {

namespace fs = std::filesystem;

nlohmann::ordered_json metrics_json(const Metrics& metrics) {
  nlohmann::ordered_json j;
  for_each_metric(metrics, [&](std::string_view name, auto value) {
    if (is_unset_event_time(metrics, name)) j[std::string(name)] = nullptr;
    else j[std::string(name)] = value;
  });
  return j;
}

std::vector<std::string> run_warnings(std::string_view name, const Metrics& metrics) {
  std::vector<std::string> out;
  // Six significant digits, as simulate's summary line gives the time: four decimals would round a step of 1e-5 s.
  if (!metrics.valid) {
    out.push_back(fmt::format("run '{}' leaves the model's validity envelope at t = {:g} s: {}", name,
                              metrics.invalid_at, metrics.invalid_reason));
  }
  if (metrics.diverged) {
    out.push_back(fmt::format("run '{}' diverged at t = {:g} s: {}", name, metrics.diverged_at, metrics.stop_reason));
  }
  return out;
}

std::string trajectory_csv_header() {
  std::string out;
  for (std::size_t c = 0; c < trajectory_columns.size(); ++c) {
    out += c ? "," : "";
    out += trajectory_columns[c];
  }
  out += '\n';
  return out;
}

void append_trajectory_csv_rows(std::string& out, const Trajectory& trajectory, std::size_t first, std::size_t end) {
  constexpr std::size_t mode_column = 11;
  static_assert(trajectory_columns[mode_column] == "mode");
  // Room for every cell at its longest with its separator; the numbers are
  // written in place and the text cut to what they took.
  const std::size_t start = out.size();
  out.resize(start + (end - first) * trajectory_columns.size() * (max_number_chars + 1));
  char* cursor = out.data() + start;
  for (std::size_t r = first; r < end; ++r) {
    for (std::size_t c = 0; c < trajectory_columns.size(); ++c) {
      const double v = trajectory.columns[c][r];
      if (c) *cursor++ = ',';
      cursor = c == mode_column ? write_integer(cursor, static_cast<long long>(v)) : write_number(cursor, v);
    }
    *cursor++ = '\n';
  }
  out.resize(static_cast<std::size_t>(cursor - out.data()));
}

std::string trajectory_csv(const Trajectory& trajectory) {
  std::string out = trajectory_csv_header();
  append_trajectory_csv_rows(out, trajectory, 0, trajectory.rows());
  return out;
}

std::string planing_episodes_csv(std::span<const PlaningEpisode> episodes) {
  std::string out = "start,end,mode\n";
  out.reserve(out.size() + episodes.size() * (2 * max_number_chars + 4));
  for (const PlaningEpisode& episode : episodes) {
    append_number(out, episode.start);
    out += ',';
    append_number(out, episode.end);
    out += ',';
    append_integer(out, static_cast<long long>(episode.mode));
    out += '\n';
  }
  return out;
}

void write_run(const fs::path& dir, const Scenario& scenario, const SimulationResult& result, ExportFormat format,
               bool replace) {
  StagedFolder folder(dir, run_folder_kind(), replace);
  if (format == ExportFormat::csv) {
    // In blocks of one buffer, small enough to stay in the cache and in the
    // allocator's heap: a fresh megabyte costs more in page faults than its
    // numbers take to spell.
    constexpr std::size_t rows_per_block = 256;
    DiskFile& csv = folder.create("trajectory.csv");
    std::string block = trajectory_csv_header();
    const std::size_t rows = result.trajectory.rows();
    for (std::size_t first = 0; first < rows; first += rows_per_block) {
      append_trajectory_csv_rows(block, result.trajectory, first, std::min(rows, first + rows_per_block));
      csv.append(block);
      block.clear();
    }
    csv.append(block);  // the header alone when there are no rows
  }
  for (const auto& [name, contents] : run_files(scenario, result, format)) folder.create(name).append(contents);
  folder.commit();
}

}  // namespace supercav

#include "supercav/sweep.hpp"

#include "supercav/io.hpp"
#include "supercav/number_text.hpp"
#include "sweep_internal.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <cassert>
#include <charconv>
#include <chrono>
#include <map>
#include <optional>
#include <span>

// The results store: results.csv grown chunk by chunk in a locked sweep folder,
// and resumed from the rows it holds.

namespace supercav {

namespace fs = std::filesystem;
using namespace sweep_detail;

std::string sweep_detail::csv_cell(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

std::string sweep_detail::csv_value(const FieldValue& value) {
  if (const auto* name = std::get_if<std::string>(&value)) return csv_cell(*name);
  return value_text(value);
}

std::vector<std::string_view> sweep_detail::split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  bool quoted = false;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i < line.size() && line[i] == '"') quoted = !quoted;
    if (i == line.size() || (line[i] == ',' && !quoted)) {
      fields.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  return fields;
}

std::string sweep_detail::header_line(const SweepPlan& plan) {
  const std::vector<std::string> columns = result_columns(plan);
  return fmt::format("{}\n", fmt::join(columns, ","));
}

namespace {

std::optional<std::uint64_t> parse_unsigned(std::string_view text) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

// Whether `cells` are metric cells as csv_line writes them: true or false for a
// flag, a number (inf where a diverging run's last step overflowed; nothing for
// a time the run never reached), a count.
bool are_metric_cells(std::span<const std::string_view> cells) {
  std::size_t i = 0;
  bool ok = true;
  for_each_metric(Metrics{}, [&](std::string_view name, const auto& value) {
    const std::string_view cell = cells[i++];
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, bool>) {
      ok = ok && (cell == "true" || cell == "false");
    } else if constexpr (std::is_same_v<T, double>) {
      ok = ok && (parse_number(cell) || (cell.empty() && is_event_time(name)));
    } else if constexpr (std::is_same_v<T, int>) {
      int count = 0;
      const auto [end, failure] = std::from_chars(cell.data(), cell.data() + cell.size(), count);
      ok = ok && !cell.empty() && failure == std::errc() && end == cell.data() + cell.size();
    }
  });
  return ok;
}

// The first fields of run `index`'s line, "run,seed,parameters...," as csv_line writes them.
std::string expected_prefix(const SweepPlan& plan, std::size_t index) {
  const SweepRun run = sweep_run(plan, index);
  std::string prefix = fmt::format("{},{},", run.index, run.seed);
  for (const FieldValue& value : run.parameters) prefix += csv_value(value) + ",";
  return prefix;
}

// Complete rows of an existing results.csv, checked against the plan.
struct ExistingRows {
  std::map<std::size_t, std::string> lines;  // run -> line with newline
  std::size_t valid_bytes = 0;               // header and complete lines
  std::size_t file_bytes = 0;                // with a partial last line
};

ExistingRows read_existing_rows(const SweepPlan& plan, const std::string& text, const std::string& file) {
  ExistingRows rows;
  rows.file_bytes = text.size();
  const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  const std::string header = header_line(plan);
  if (complete == 0) return rows;  // not even the header finished: start over
  if (!text.starts_with(header)) fail(file, "line 1", "the columns differ from this sweep's; cannot resume");
  rows.valid_bytes = complete;
  const std::size_t total = run_count(plan);
  const std::size_t columns = result_columns(plan).size();
  std::size_t position = header.size();
  for (std::size_t line_number = 2; position < complete; ++line_number) {
    const std::size_t end = text.find('\n', position) + 1;
    const std::string_view line(text.data() + position, end - position);
    const std::vector<std::string_view> fields = split_fields(line.substr(0, line.size() - 1));
    const auto run = parse_unsigned(fields[0]);
    const auto where = fmt::format("line {}", line_number);
    if (fields.size() != columns || !run || *run >= total || !line.starts_with(expected_prefix(plan, *run)) ||
        !are_metric_cells(std::span(fields).subspan(2 + plan.parameter_keys.size()))) {
      fail(file, where, "is not a row of this sweep; cannot resume");
    }
    if (!rows.lines.emplace(*run, std::string(line)).second) {
      fail(file, where, fmt::format("run {} appears twice; cannot resume", *run));
    }
    position = end;
  }
  return rows;
}

// Ranges [first, first + count) of consecutive missing runs, at most `chunk` long.
std::vector<std::pair<std::size_t, std::size_t>> missing_chunks(const ExistingRows& rows, std::size_t total,
                                                                std::size_t chunk) {
  std::vector<std::pair<std::size_t, std::size_t>> chunks;
  for (std::size_t run = 0; run < total; ++run) {
    if (rows.lines.contains(run)) continue;
    if (!chunks.empty() && chunks.back().first + chunks.back().second == run && chunks.back().second < chunk) {
      ++chunks.back().second;
    } else {
      chunks.emplace_back(run, 1);
    }
  }
  return chunks;
}

}  // namespace

std::vector<std::string> result_columns(const SweepPlan& plan) {
  std::vector<std::string> columns{"run", "seed"};
  columns.insert(columns.end(), plan.parameter_keys.begin(), plan.parameter_keys.end());
  for_each_metric(Metrics{}, [&](std::string_view name, auto) { columns.emplace_back(name); });
  return columns;
}

std::string csv_line(const SweepRow& row) {
  std::string line;
  append_integer(line, row.run);
  line += ',';
  append_integer(line, row.seed);
  for (const FieldValue& value : row.parameters) line += ',' + csv_value(value);
  for_each_metric(row.metrics, [&](std::string_view name, auto value) {
    line += ',';
    if (is_unset_event_time(row.metrics, name)) return;
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, bool>) line += value ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) line += csv_cell(value);
    else if constexpr (std::is_same_v<T, double>) append_number(line, value);
    else append_integer(line, value);
  });
  line += '\n';
  return line;
}

SweepOutcome run_sweep(const SweepPlan& plan, const fs::path& out, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir = output_path(out);
  const fs::path results_path = dir / "results.csv";
  const fs::path plan_path = dir / "sweep.toml";
  const fs::path summary_path = dir / "summary.json";
  const std::string resolved = resolved_sweep_toml(plan);
  const std::size_t total = run_count(plan);

  // Nothing that is not a sweep folder is written into; a new folder gets the marker.
  if (check_output_folder(dir, sweep_folder_kind()) != OutputState::ours) {
    std::error_code error;
    fs::create_directories(dir, error);
    if (error) throw InputError("--out", dir.string(), fmt::format("cannot be created: {}", error.message()));
    replace_file(dir / output_marker, sweep_folder_kind().marker_text);
  }
  const FolderLock lock(dir);

  // Every refusal comes before the first write of a sweep's files.
  const bool has_plan = fs::exists(plan_path);
  const bool same_plan = has_plan && same_sweep_runs(read_file(plan_path), resolved);
  ExistingRows existing;
  if (fs::exists(results_path)) {
    if (!options.resume) {
      // Only this sweep's own rows are counted, and a damaged file is --resume's to describe.
      std::optional<std::size_t> done;
      if (same_plan) {
        try {
          done = read_existing_rows(plan, read_file(results_path), results_path.string()).lines.size();
        } catch (const InputError&) {
        }
      }
      const std::string_view start_again = "remove the folder to start again, or choose another --out";
      fail("--out", results_path.string(),
           !has_plan         ? fmt::format("holds a sweep without its sweep.toml; {}", start_again)
           : !same_plan      ? fmt::format("holds another sweep (its sweep.toml differs); {}", start_again)
           : done == total   ? fmt::format("holds this sweep, finished ({} runs); remove the folder to run it "
                                           "again, or choose another --out",
                                           total)
           : done.has_value() ? fmt::format("holds this sweep, {} of {} runs done; pass --resume to finish it, or "
                                            "choose another --out",
                                            *done, total)
                              : std::string("holds this sweep, unfinished; pass --resume to finish it, or choose "
                                            "another --out"));
    }
    if (!has_plan) {
      fail("--resume", plan_path.string(), "is missing, so results.csv cannot be checked against this sweep; cannot "
                                           "resume");
    }
    if (!same_plan) {
      fail("--resume", plan_path.string(),
           "differs from this sweep (another name, base, [set], grid or --set); cannot resume: remove the folder "
           "to start again, or choose another --out");
    }
    existing = read_existing_rows(plan, read_file(results_path), results_path.string());
  }

  // A sweep resumed under another spelling of its file keeps the sweep.toml it has.
  if (!same_plan) replace_file(plan_path, resolved);
  const unsigned threads = thread_count(options.threads);
  const std::size_t chunk = options.chunk_runs ? options.chunk_runs : 64 * static_cast<std::size_t>(threads);
  SweepOutcome outcome;
  outcome.total = total;
  outcome.resumed = existing.lines.size();
  outcome.threads = threads;
  const auto chunks = missing_chunks(existing, total, chunk);
  // A finished sweep is only read, so that it resumes on read-only media too.
  if (!chunks.empty() || existing.valid_bytes == 0 || existing.valid_bytes != existing.file_bytes) {
    DiskFile results(results_path, existing.valid_bytes);
    if (existing.valid_bytes == 0) results.commit(header_line(plan));
    std::size_t done = existing.lines.size();
    for (const auto& [first, count] : chunks) {
      std::string text;
      for (const SweepRow& row : run_batch(plan, first, count, threads)) text += csv_line(row);
      results.commit(text);
      done += count;
      if (options.on_progress) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        options.on_progress({done, total, done - outcome.resumed, elapsed});
      }
    }
  }

  // Chunks are appended in run order, so the file is normally sorted already;
  // rows of an interrupted sweep with holes are put back in order here.
  std::string text = read_file(results_path);
  const ExistingRows all = read_existing_rows(plan, text, results_path.string());
  assert(all.lines.size() == total);
  std::string sorted = header_line(plan);
  for (const auto& [run, line] : all.lines) sorted += line;
  if (sorted != text) {
    replace_file(results_path, sorted);
    text = std::move(sorted);
  }
  const std::string summary = summary_json(plan, text);
  if (!fs::exists(summary_path) || read_file(summary_path) != summary) replace_file(summary_path, summary);
  if (options.hdf5) replace_file(dir / "results.h5", hdf5_file(sweep_tree(plan, text, options.trajectories)));
  outcome.diverged = nlohmann::json::parse(summary)["diverged"].get<std::size_t>();
  outcome.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace supercav

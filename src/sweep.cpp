#include "supercav/sweep.hpp"

#include "supercav/batch_simulator.hpp"
#include "supercav/closed_loop.hpp"

#include "supercav/input_checks.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <fcntl.h>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace supercav {

namespace fs = std::filesystem;

namespace {

// Ten million runs take about half a day on two cores; more is a typo, and would
// only exhaust memory while the plan is checked.
constexpr std::int64_t max_runs = 10'000'000;

// splitmix64 (Steele, Lea, Flood 2014): a 64-bit counter through a strong
// finaliser. Chosen because output k is computable directly, so a run's seed
// needs no state shared between threads.
constexpr std::uint64_t splitmix_gamma = 0x9e3779b97f4a7c15ULL;

std::uint64_t splitmix_finalise(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return splitmix_finalise(state_ += splitmix_gamma); }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

// What a scenario key holds, as far as sweep values are concerned.
enum class KeyKind { real, integer, boolean, text };

KeyKind key_kind(const Scenario& base, std::string_view key) {
  const std::optional<FieldValue> value = get_field(base, key);
  if (!value) return KeyKind::real;  // only optional doubles can be unset
  if (std::holds_alternative<bool>(*value)) return KeyKind::boolean;
  if (std::holds_alternative<std::int64_t>(*value)) return KeyKind::integer;
  if (std::holds_alternative<std::string>(*value)) return KeyKind::text;
  return KeyKind::real;
}

// A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a line break.
std::string csv_cell(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

// The value as a results.csv cell.
std::string value_text(const FieldValue& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>) return csv_cell(v);
        else return fmt::format("{}", v);
      },
      value);
}

// The value as a TOML literal: reals always read back as TOML floats, names quoted.
std::string toml_value_text(const FieldValue& value) {
  if (const auto* name = std::get_if<std::string>(&value)) return fmt::format("{:?}", *name);
  std::string text = value_text(value);
  if (std::holds_alternative<double>(value) && text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

nlohmann::ordered_json value_json(const FieldValue& value) {
  return std::visit([](const auto& v) { return nlohmann::ordered_json(v); }, value);
}

[[noreturn]] void fail(std::string_view source, std::string_view key, std::string reason) {
  throw InputError(std::string(source), std::string(key), std::move(reason));
}

std::optional<FieldValue> scalar_of(const toml::node& node) {
  if (const auto* b = node.as_boolean()) return FieldValue(b->get());
  if (const auto* i = node.as_integer()) return FieldValue(i->get());
  if (const auto* d = node.as_floating_point()) return FieldValue(d->get());
  if (const auto* text = node.as_string()) return FieldValue(text->get());
  return std::nullopt;
}

FieldValue require_scalar(const toml::node& node, std::string_view source, std::string_view key) {
  if (auto value = scalar_of(node)) return *value;
  fail(source, key, "expected a number, boolean or name");
}

double require_number(const toml::node& node, std::string_view source, std::string_view key) {
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  if (const auto* d = node.as_floating_point()) {
    if (!std::isfinite(d->get())) fail(source, key, fmt::format("must be finite, got {}", d->get()));
    return d->get();
  }
  fail(source, key, "expected a number");
}

// The value converted to the key's type, so that rows, summary and the
// resolved file spell it the same way whichever literal the file used.
FieldValue normalise(const FieldValue& value, KeyKind kind, std::string_view source, std::string_view key) {
  const std::string text = value_text(value);
  if (kind == KeyKind::boolean) {
    if (!std::holds_alternative<bool>(value)) fail(source, key, fmt::format("expected true or false, got {}", text));
    return value;
  }
  if (kind == KeyKind::text) {
    if (!std::holds_alternative<std::string>(value)) fail(source, key, fmt::format("expected a name, got {}", text));
    return value;
  }
  if (kind == KeyKind::integer) {
    if (std::holds_alternative<std::int64_t>(value)) return value;
    const auto* d = std::get_if<double>(&value);
    if (!d || std::nearbyint(*d) != *d || std::abs(*d) >= 0x1.0p62) {
      fail(source, key, fmt::format("expected an integer, got {}", text));
    }
    return static_cast<std::int64_t>(*d);
  }
  if (const auto* i = std::get_if<std::int64_t>(&value)) return static_cast<double>(*i);
  const auto* d = std::get_if<double>(&value);
  if (!d) fail(source, key, fmt::format("expected a number, got {}", text));
  if (!std::isfinite(*d)) fail(source, key, fmt::format("must be finite, got {}", text));
  return value;
}

// Entries of a sweep table as dotted scenario keys, in document order (toml++
// iterates tables alphabetically). Nested tables spell dotted keys unless they
// contain one of `spec_words`, in which case the table is the entry's value.
struct Entry {
  std::string key;
  const toml::node* node;
  toml::source_position position;
};

void collect_entries(const toml::table& table, const std::string& prefix,
                     std::initializer_list<std::string_view> spec_words, std::vector<Entry>& entries) {
  for (const auto& [name, node] : table) {
    std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    const auto* sub = node.as_table();
    const bool is_spec = sub && std::any_of(spec_words.begin(), spec_words.end(),
                                            [&](std::string_view w) { return sub->contains(w); });
    if (sub && !is_spec) collect_entries(*sub, key, spec_words, entries);
    else entries.push_back({std::move(key), &node, name.source().begin});
  }
}

std::vector<Entry> entries_of(const toml::table& table, std::initializer_list<std::string_view> spec_words) {
  std::vector<Entry> entries;
  collect_entries(table, "", spec_words, entries);
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::pair(a.position.line, a.position.column) < std::pair(b.position.line, b.position.column);
  });
  return entries;
}

// What a value in each section may be, for a table that is none of them.
std::string_view expected_value(std::string_view section) {
  if (section == "grid") return "a list of values or { from, to, count }";
  if (section == "monte_carlo") return "\"per-run\", { uniform = [low, high] } or { normal = [mean, standard_deviation] }";
  return "a number or boolean";
}

void require_scenario_key(std::string_view source, std::string_view section, const std::string& key) {
  const std::vector<std::string> keys = scenario_keys();
  if (std::find(keys.begin(), keys.end(), key) != keys.end()) return;
  // A table under a scenario key whose words the section does not know, e.g.
  // { gaussian = [0.1, 0.02] }, arrives as the dotted key "...amplitude.gaussian".
  for (auto dot = key.rfind('.'); dot != std::string::npos; dot = key.rfind('.', dot - 1)) {
    const std::string parent = key.substr(0, dot);
    if (std::find(keys.begin(), keys.end(), parent) != keys.end()) {
      fail(source, parent, fmt::format("unknown '{}' in [{}]: expected {}", key.substr(dot + 1), section,
                                       expected_value(section)));
    }
    if (dot == 0) break;
  }
  fail(source, key, fmt::format("unknown key in [{}]: not a scenario key; {}", section, key_suggestion(key)));
}

const toml::table& require_table(const toml::node& node, std::string_view source, std::string_view key) {
  if (const auto* table = node.as_table()) return *table;
  fail(source, key, "expected a table");
}

// The shortest decimal within `tolerance` of v, so that a range written in
// decimals gives the decimals one would type (-0.2, not -0.19999999999999996).
double shortest_decimal_near(double v, double tolerance) {
  if (std::abs(v) <= tolerance) return 0.0;
  for (int digits = 1; digits < 17; ++digits) {
    const double candidate = std::stod(fmt::format("{:.{}g}", v, digits));
    if (std::abs(candidate - v) <= tolerance) return candidate;
  }
  return v;
}

std::vector<FieldValue> parse_range(const toml::table& range, std::string_view source, const std::string& key) {
  for (const auto& [field, node] : range) {
    const std::string_view f = field.str();
    if (f != "from" && f != "to" && f != "count") {
      fail(source, key, fmt::format("unknown range field '{}' (expected from, to, count)", f));
    }
  }
  if (!range.contains("from") || !range.contains("to") || !range.contains("count")) {
    fail(source, key, "a range needs from, to and count");
  }
  const double from = require_number(*range.get("from"), source, key + ".from");
  const double to = require_number(*range.get("to"), source, key + ".to");
  const auto* count_node = range.get("count")->as_integer();
  if (!count_node) fail(source, key, "count must be an integer");
  const std::int64_t count = count_node->get();
  if (count < 1) fail(source, key, fmt::format("count must be >= 1, got {}", count));
  if (count > max_runs) fail(source, key, fmt::format("count must be <= {}, got {}", max_runs, count));
  // A few ulps of the range's scale: far below the spacing of any sensible
  // count, far above the rounding error of the weighted sum.
  const double tolerance = 8.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(from), std::abs(to));
  std::vector<FieldValue> values;
  values.reserve(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    // Weighted form rather than from + i*step, so both ends are exact.
    const double value = count == 1 ? from
                                     : (from * static_cast<double>(count - 1 - i) + to * static_cast<double>(i)) /
                                           static_cast<double>(count - 1);
    values.emplace_back(shortest_decimal_near(value, tolerance));
  }
  return values;
}

GridAxis parse_axis(const Entry& entry, const Scenario& base, std::string_view source) {
  require_scenario_key(source, "grid", entry.key);
  std::vector<FieldValue> values;
  if (const auto* array = entry.node->as_array()) {
    if (array->empty()) fail(source, entry.key, "empty axis in [grid]");
    for (const auto& element : *array) values.push_back(require_scalar(element, source, entry.key));
  } else if (const auto* range = entry.node->as_table()) {
    values = parse_range(*range, source, entry.key);
  } else {
    fail(source, entry.key, "a [grid] axis is a list of values or { from, to, count }");
  }
  const KeyKind kind = key_kind(base, entry.key);
  for (auto& value : values) value = normalise(value, kind, source, entry.key);
  return {entry.key, std::move(values)};
}

std::pair<double, double> parse_pair(const toml::node& node, std::string_view source, const std::string& key,
                                     std::string_view what) {
  const auto* array = node.as_array();
  if (!array || array->size() != 2) fail(source, key, fmt::format("{} needs a list of two numbers", what));
  return {require_number(*array->get(0), source, key), require_number(*array->get(1), source, key)};
}

SampledKey parse_sampled(const Entry& entry, const Scenario& base, std::string_view source) {
  require_scenario_key(source, "monte_carlo", entry.key);
  const KeyKind kind = key_kind(base, entry.key);
  if (const auto* text = entry.node->as_string()) {
    if (text->get() != "per-run") fail(source, entry.key, fmt::format("unknown value '{}' (expected \"per-run\")", text->get()));
    if (kind != KeyKind::integer || !entry.key.ends_with(".seed")) {
      fail(source, entry.key, "\"per-run\" applies to seed keys only");
    }
    return {entry.key, {Distribution::Kind::per_run_seed, 0.0, 0.0}};
  }
  const auto* spec = entry.node->as_table();
  if (!spec) fail(source, entry.key, "expected \"per-run\", { uniform = [low, high] } or { normal = [mean, sd] }");
  if (spec->size() != 1) fail(source, entry.key, "a distribution has exactly one of uniform, normal");
  if (kind != KeyKind::real) fail(source, entry.key, "only real-valued keys can be drawn from a distribution");
  if (const auto* uniform = spec->get("uniform")) {
    const auto [low, high] = parse_pair(*uniform, source, entry.key, "uniform");
    if (!(low <= high)) fail(source, entry.key, fmt::format("uniform needs low <= high, got [{}, {}]", low, high));
    return {entry.key, {Distribution::Kind::uniform, low, high}};
  }
  if (const auto* normal = spec->get("normal")) {
    const auto [mean, sd] = parse_pair(*normal, source, entry.key, "normal");
    if (sd < 0.0) fail(source, entry.key, fmt::format("normal needs a standard deviation >= 0, got {}", sd));
    return {entry.key, {Distribution::Kind::normal, mean, sd}};
  }
  fail(source, entry.key, fmt::format("unknown distribution '{}' (expected uniform, normal)",
                                      spec->cbegin()->first.str()));
}

void parse_monte_carlo(const toml::table& table, SweepPlan& plan) {
  bool has_runs = false;
  for (const Entry& entry : entries_of(table, {"uniform", "normal"})) {
    if (entry.key == "runs" || entry.key == "seed") {
      const auto* integer = entry.node->as_integer();
      if (!integer) fail(plan.source, "monte_carlo." + entry.key, "expected an integer");
      const std::int64_t v = integer->get();
      if (entry.key == "runs") {
        if (v < 1) fail(plan.source, "monte_carlo.runs", fmt::format("must be >= 1, got {}", v));
        if (v > max_runs) fail(plan.source, "monte_carlo.runs", fmt::format("must be <= {}, got {}", max_runs, v));
        plan.repetitions = static_cast<std::size_t>(v);
        has_runs = true;
      } else {
        if (v < 0) fail(plan.source, "monte_carlo.seed", fmt::format("must be >= 0, got {}", v));
        plan.seed = static_cast<std::uint64_t>(v);
      }
      continue;
    }
    plan.sampled.push_back(parse_sampled(entry, plan.base, plan.source));
  }
  if (!has_runs) fail(plan.source, "monte_carlo.runs", "missing (how many runs per grid point)");
}

toml::table parse_toml(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    fail(source, fmt::format("line {}", e.source().begin.line), std::string(e.description()));
  }
}

// Rejects a sweep whose runs would not all be valid scenarios, before anything runs.
void validate_runs(const SweepPlan& plan) {
  const std::size_t total = run_count(plan);
  for (std::size_t i = 0; i < total; ++i) {
    const SweepRun run = sweep_run(plan, i);
    if (auto problem = find_problem(run.scenario)) {
      std::string values;
      for (std::size_t k = 0; k < plan.parameter_keys.size(); ++k) {
        values += fmt::format("{}{} = {}", k ? ", " : "", plan.parameter_keys[k], value_text(run.parameters[k]));
      }
      fail(plan.source, problem->key, fmt::format("{} (run {}: {})", problem->reason, i, values));
    }
  }
}

// ---- results.csv ---------------------------------------------------------------

// The cells of a line as written (a quoted cell keeps its quotes).
std::vector<std::string_view> split_fields(std::string_view line) {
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

std::optional<std::uint64_t> parse_unsigned(std::string_view text) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

std::string header_line(const SweepPlan& plan) {
  const std::vector<std::string> columns = result_columns(plan);
  return fmt::format("{}\n", fmt::join(columns, ","));
}

// The first fields of run `index`'s line, "run,seed,parameters...," as csv_line writes them.
std::string expected_prefix(const SweepPlan& plan, std::size_t index) {
  const SweepRun run = sweep_run(plan, index);
  std::string prefix = fmt::format("{},{},", run.index, run.seed);
  for (const FieldValue& value : run.parameters) prefix += value_text(value) + ",";
  return prefix;
}

// Complete rows of an existing results.csv, checked against the plan.
struct ExistingRows {
  std::map<std::size_t, std::string> lines;  // run -> line with newline
  std::size_t valid_bytes = 0;               // header and complete lines
};

ExistingRows read_existing_rows(const SweepPlan& plan, const std::string& text, const std::string& file) {
  ExistingRows rows;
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
    if (fields.size() != columns || !run || *run >= total || !line.starts_with(expected_prefix(plan, *run))) {
      fail(file, where, "is not a row of this sweep; cannot resume");
    }
    if (!rows.lines.emplace(*run, std::string(line)).second) {
      fail(file, where, fmt::format("run {} appears twice; cannot resume", *run));
    }
    position = end;
  }
  return rows;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be opened for reading", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A file opened for appending whose writes are forced to disk on commit, so that
// a killed (or powered-off) sweep keeps every chunk it reported.
class CommittedFile {
 public:
  CommittedFile(const fs::path& path, std::size_t keep_bytes) : path_(path.string()) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT, 0644);
    if (fd_ < 0 || ::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0 ||
        ::lseek(fd_, 0, SEEK_END) < 0) {
      fail_io("cannot be opened for writing");
    }
  }
  CommittedFile(const CommittedFile&) = delete;
  CommittedFile& operator=(const CommittedFile&) = delete;
  ~CommittedFile() {
    if (fd_ >= 0) ::close(fd_);
  }

  /// Appends `text` and waits until it is on disk.
  void commit(std::string_view text) {
    while (!text.empty()) {
      const ssize_t written = ::write(fd_, text.data(), text.size());
      if (written < 0) fail_io("write failed");
      text.remove_prefix(static_cast<std::size_t>(written));
    }
    if (::fsync(fd_) != 0) fail_io("fsync failed");
  }

 private:
  [[noreturn]] void fail_io(std::string_view what) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(fmt::format("{}: {}", path_, what));
  }
  std::string path_;
  int fd_ = -1;
};

// Replaces `path` by `text` in one rename, so a reader never sees half a file.
void replace_file(const fs::path& path, std::string_view text) {
  const fs::path staging = fs::path(path).concat(fmt::format(".tmp-{}", ::getpid()));
  {
    CommittedFile out(staging, 0);
    out.commit(text);
  }
  fs::rename(staging, path);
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

unsigned thread_count(unsigned requested) {
  return requested ? requested : std::max(1u, std::thread::hardware_concurrency());
}

// ---- summary ----------------------------------------------------------------------

// Running count, mean, min and max of one column.
struct ColumnStats {
  std::size_t count = 0;
  double sum = 0.0;
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    ++count;
    sum += v;
    min = std::min(min, v);
    max = std::max(max, v);
  }
  nlohmann::ordered_json json() const {
    if (count == 0) return nullptr;
    return {{"mean", sum / static_cast<double>(count)}, {"min", min}, {"max", max}};
  }
};

// Statistics of a group of rows: one ColumnStats per metric column.
struct GroupStats {
  std::size_t count = 0;
  std::size_t diverged = 0;
  std::vector<ColumnStats> metrics;
};

std::optional<double> cell_number(std::string_view cell) {
  if (cell.empty()) return std::nullopt;
  if (cell == "true") return 1.0;
  if (cell == "false") return 0.0;
  return std::stod(std::string(cell));
}

}  // namespace

SweepPlan parse_sweep(std::string_view toml_text, std::string_view source, const fs::path& base_dir,
                      std::span<const Override> overrides) {
  const toml::table table = parse_toml(toml_text, source);
  SweepPlan plan;
  plan.source = std::string(source);
  if (const std::string stem = fs::path(source).stem().string(); !stem.empty()) plan.name = stem;

  for (const auto& [name, node] : table) {
    const std::string_view key = name.str();
    if (key != "base" && key != "set" && key != "grid" && key != "monte_carlo") {
      fail(source, key, "unknown key (expected base, set, grid, monte_carlo)");
    }
  }

  // Base scenario, then [set], then --set; a failing range check names the layer
  // that last set the key.
  KeyOrigins origin;
  if (const auto* base = table.get("base")) {
    const auto* path = base->as_string();
    if (!path) fail(source, "base", "expected \"paper\", \"defaults\" or a scenario file name");
    plan.base = base_scenario(path->get(), base_dir, source);
  } else {
    plan.base = paper_scenario();
  }
  if (const auto* set = table.get("set")) {
    for (const Entry& entry : entries_of(require_table(*set, source, "set"), {})) {
      require_scenario_key(source, "set", entry.key);
      set_field(plan.base, entry.key, require_scalar(*entry.node, source, entry.key), source);
      origin[entry.key] = plan.source;
    }
  }

  if (const auto* grid = table.get("grid")) {
    for (const Entry& entry : entries_of(require_table(*grid, source, "grid"), {"from", "to", "count"})) {
      plan.grid.push_back(parse_axis(entry, plan.base, source));
    }
  }
  if (const auto* monte_carlo = table.get("monte_carlo")) {
    parse_monte_carlo(require_table(*monte_carlo, source, "monte_carlo"), plan);
  }
  for (const GridAxis& axis : plan.grid) plan.parameter_keys.push_back(axis.key);
  for (const SampledKey& sampled : plan.sampled) {
    if (std::find(plan.parameter_keys.begin(), plan.parameter_keys.end(), sampled.key) != plan.parameter_keys.end()) {
      fail(source, sampled.key, "is both in [grid] and in [monte_carlo]");
    }
    plan.parameter_keys.push_back(sampled.key);
  }

  for (const Override& o : overrides) {
    if (std::find(plan.parameter_keys.begin(), plan.parameter_keys.end(), o.key) != plan.parameter_keys.end()) {
      fail("--set", o.key, fmt::format("is swept by {}; it cannot also be set", source));
    }
    set_field(plan.base, o.key, parse_value(o.value, "--set", o.key), "--set");
    origin[o.key] = "--set";
  }
  validate(plan.base, origin, plan.source);
  // Multiplied in doubles so that a product beyond 64 bits cannot wrap around.
  double runs = static_cast<double>(plan.repetitions);
  for (const GridAxis& axis : plan.grid) runs *= static_cast<double>(axis.values.size());
  if (runs > static_cast<double>(max_runs)) {
    fail(plan.source, "grid", fmt::format("the sweep has {:.3g} runs; at most {} are allowed", runs, max_runs));
  }
  validate_runs(plan);
  return plan;
}

SweepPlan load_sweep(const fs::path& file, std::span<const Override> overrides) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file.string(), "file", "cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_sweep(text.str(), file.string(), file.parent_path(), overrides);
}

std::size_t run_count(const SweepPlan& plan) {
  std::size_t points = 1;
  for (const GridAxis& axis : plan.grid) points *= axis.values.size();
  return points * plan.repetitions;
}

std::uint64_t run_seed(std::uint64_t sweep_seed, std::size_t index) {
  return splitmix_finalise(sweep_seed + (static_cast<std::uint64_t>(index) + 1) * splitmix_gamma) >> 1;
}

SweepRun sweep_run(const SweepPlan& plan, std::size_t index) {
  assert(index < run_count(plan));
  SweepRun run{index, run_seed(plan.seed, index), {}, plan.base};
  run.parameters.reserve(plan.parameter_keys.size());

  // Grid point in mixed radix, last axis fastest.
  std::size_t point = index / plan.repetitions;
  std::vector<FieldValue> grid_values(plan.grid.size());
  for (std::size_t a = plan.grid.size(); a-- > 0;) {
    const std::vector<FieldValue>& values = plan.grid[a].values;
    grid_values[a] = values[point % values.size()];
    point /= values.size();
  }
  for (std::size_t a = 0; a < plan.grid.size(); ++a) run.parameters.push_back(grid_values[a]);

  SplitMix64 draws(run.seed);
  for (const SampledKey& sampled : plan.sampled) {
    const Distribution& d = sampled.distribution;
    switch (d.kind) {
      case Distribution::Kind::per_run_seed:
        run.parameters.emplace_back(static_cast<std::int64_t>(run.seed));
        break;
      case Distribution::Kind::uniform:
        run.parameters.emplace_back(d.first + (d.second - d.first) * draws.uniform());
        break;
      case Distribution::Kind::normal: {
        // Box-Muller, cosine branch; 1 - u keeps the logarithm's argument in (0, 1].
        const double radius = std::sqrt(-2.0 * std::log(1.0 - draws.uniform()));
        const double angle = 2.0 * std::numbers::pi * draws.uniform();
        run.parameters.emplace_back(d.first + d.second * radius * std::cos(angle));
        break;
      }
    }
  }
  for (std::size_t k = 0; k < plan.parameter_keys.size(); ++k) {
    set_field(run.scenario, plan.parameter_keys[k], run.parameters[k], plan.source);
  }
  return run;
}

std::vector<SweepRow> run_batch(const SweepPlan& plan, std::size_t first, std::size_t count, unsigned threads) {
  std::vector<SweepRow> rows(count);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  // Workers pull Batch::size consecutive runs at a time, so uneven runs (early
  // divergence) do not leave a thread idle; runs of one batch shape among them
  // advance together in the lanes of the batch engine, the others one by one
  // (simulate_batch equals simulate bit for bit). Each row lands in its own slot.
  const std::size_t lanes = Batch::size;
  const auto simulate_group = [&](std::size_t begin, std::size_t end) {
    std::vector<SweepRun> runs;
    std::vector<Scenario> scenarios;
    for (std::size_t i = begin; i < end; ++i) {
      runs.push_back(sweep_run(plan, first + i));
      // Rows keep metrics only, which the simulator accumulates on every step
      // whatever the decimation; a sparse record saves allocating and faulting
      // in half a megabyte per run (a fifth of a run's time on a busy machine).
      runs.back().scenario.simulation.decimate = std::numeric_limits<int>::max();
      scenarios.push_back(runs.back().scenario);
    }
    const bool together = scenarios.size() > 1 && std::all_of(scenarios.begin(), scenarios.end(), [&](const Scenario& s) {
      return batchable(s) && batch_shape(s) == batch_shape(scenarios[0]);
    });
    std::vector<SimulationResult> results;
    if (together) {
      results = simulate_batch(scenarios);
    } else {
      for (const Scenario& s : scenarios) results.push_back(simulate(s));
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      rows[begin + k] = {runs[k].index, runs[k].seed, std::move(runs[k].parameters), results[k].metrics};
    }
  };
  const auto work = [&] {
    for (std::size_t i = next.fetch_add(lanes); i < count; i = next.fetch_add(lanes)) {
      try {
        simulate_group(i, std::min(count, i + lanes));
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = count;
      }
    }
  };
  const unsigned workers = static_cast<unsigned>(std::min<std::size_t>(thread_count(threads), (count + lanes - 1) / lanes));
  if (workers <= 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(workers);
    for (unsigned t = 0; t < workers; ++t) pool.emplace_back(work);
  }
  if (error) std::rethrow_exception(error);
  return rows;
}

std::vector<std::string> result_columns(const SweepPlan& plan) {
  std::vector<std::string> columns{"run", "seed"};
  columns.insert(columns.end(), plan.parameter_keys.begin(), plan.parameter_keys.end());
  for_each_metric(Metrics{}, [&](std::string_view name, auto) { columns.emplace_back(name); });
  return columns;
}

std::string csv_line(const SweepRow& row) {
  std::string line;
  auto out = std::back_inserter(line);
  fmt::format_to(out, "{},{}", row.run, row.seed);
  for (const FieldValue& value : row.parameters) fmt::format_to(out, ",{}", value_text(value));
  for_each_metric(row.metrics, [&](std::string_view name, auto value) {
    line += ',';
    if (name == "diverged_at" && !row.metrics.diverged) return;
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, bool>) line += value ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) line += csv_cell(value);
    else fmt::format_to(out, "{}", value);
  });
  line += '\n';
  return line;
}

std::string resolved_sweep_toml(const SweepPlan& plan) {
  std::string out = fmt::format(
      "# supercav sweep '{}' ({}), fully resolved: every scenario key of the base is\n"
      "# listed in [set]; sweeping this file gives the same runs and rows.\n\n[set]\n",
      plan.name, plan.source);
  for (const std::string& key : scenario_keys()) {
    if (const std::optional<FieldValue> value = get_field(plan.base, key)) {
      out += fmt::format("\"{}\" = {}\n", key, toml_value_text(*value));
    } else {
      out += fmt::format("# \"{}\" unset (derived)\n", key);
    }
  }
  if (!plan.grid.empty()) {
    out += "\n[grid]\n";
    for (const GridAxis& axis : plan.grid) {
      std::vector<std::string> values;
      for (const FieldValue& v : axis.values) values.push_back(toml_value_text(v));
      out += fmt::format("\"{}\" = [{}]\n", axis.key, fmt::join(values, ", "));
    }
  }
  if (plan.repetitions > 1 || !plan.sampled.empty() || plan.seed != 0) {
    out += fmt::format("\n[monte_carlo]\nruns = {}\nseed = {}\n", plan.repetitions, plan.seed);
    for (const SampledKey& s : plan.sampled) {
      const Distribution& d = s.distribution;
      const std::string a = toml_value_text(d.first), b = toml_value_text(d.second);
      switch (d.kind) {
        case Distribution::Kind::per_run_seed: out += fmt::format("\"{}\" = \"per-run\"\n", s.key); break;
        case Distribution::Kind::uniform: out += fmt::format("\"{}\" = {{ uniform = [{}, {}] }}\n", s.key, a, b); break;
        case Distribution::Kind::normal: out += fmt::format("\"{}\" = {{ normal = [{}, {}] }}\n", s.key, a, b); break;
      }
    }
  }
  return out;
}

std::string summary_json(const SweepPlan& plan, std::string_view results_csv) {
  const std::vector<std::string> columns = result_columns(plan);
  const std::size_t first_metric = 2 + plan.parameter_keys.size();
  const std::size_t metric_count = columns.size() - first_metric;
  const auto diverged_column = static_cast<std::size_t>(
      std::find(columns.begin(), columns.end(), "diverged") - columns.begin());
  // Text metrics (the stop reason) have no statistics.
  std::vector<bool> is_text;
  for_each_metric(Metrics{}, [&](std::string_view, const auto& value) {
    is_text.push_back(std::is_same_v<std::decay_t<decltype(value)>, std::string>);
  });
  const auto summarised = [&](std::size_t m) { return first_metric + m != diverged_column && !is_text[m]; };

  // Group 0 is every run; then one group per value of every grid axis, found by
  // the value's CSV spelling (exactly what csv_line wrote).
  std::vector<GroupStats> groups(1);
  std::vector<std::map<std::string, std::size_t, std::less<>>> group_of_value(plan.grid.size());
  for (std::size_t a = 0; a < plan.grid.size(); ++a) {
    for (const FieldValue& v : plan.grid[a].values) {
      group_of_value[a].emplace(value_text(v), groups.size());
      groups.emplace_back();
    }
  }
  for (GroupStats& g : groups) g.metrics.resize(metric_count);

  const auto malformed = [](std::size_t line) {
    return std::invalid_argument(fmt::format("results.csv: line {}: not a row of this sweep", line));
  };
  std::size_t position = results_csv.find('\n') + 1;  // skip the header
  for (std::size_t line = 2; position < results_csv.size(); ++line) {
    const std::size_t end = results_csv.find('\n', position);
    const std::vector<std::string_view> fields = split_fields(results_csv.substr(position, end - position));
    position = end + 1;
    if (fields.size() != columns.size()) throw malformed(line);
    std::vector<std::size_t> member_of{0};
    for (std::size_t a = 0; a < plan.grid.size(); ++a) {
      const auto group = group_of_value[a].find(fields[2 + a]);
      if (group == group_of_value[a].end()) throw malformed(line);
      member_of.push_back(group->second);
    }
    const bool diverged = fields[diverged_column] == "true";
    for (const std::size_t g : member_of) {
      GroupStats& group = groups[g];
      ++group.count;
      group.diverged += diverged;
      for (std::size_t m = 0; m < metric_count; ++m) {
        if (!summarised(m)) continue;
        if (auto v = cell_number(fields[first_metric + m])) group.metrics[m].add(*v);
      }
    }
  }

  const auto group_json = [&](const GroupStats& g) {
    nlohmann::ordered_json j{{"count", g.count}, {"diverged", g.diverged}};
    nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
    for (std::size_t m = 0; m < metric_count; ++m) {
      if (summarised(m)) metrics[columns[first_metric + m]] = g.metrics[m].json();
    }
    j["metrics"] = std::move(metrics);
    return j;
  };
  nlohmann::ordered_json summary{{"sweep", plan.name}, {"runs", groups[0].count}, {"diverged", groups[0].diverged}};
  summary["all"] = group_json(groups[0]);
  nlohmann::ordered_json by_value = nlohmann::ordered_json::object();
  for (std::size_t a = 0; a < plan.grid.size(); ++a) {
    nlohmann::ordered_json values = nlohmann::ordered_json::array();
    for (const FieldValue& v : plan.grid[a].values) {
      nlohmann::ordered_json entry{{"value", value_json(v)}};
      entry.update(group_json(groups[group_of_value[a].find(value_text(v))->second]));
      values.push_back(std::move(entry));
    }
    by_value[plan.grid[a].key] = std::move(values);
  }
  summary["by_value"] = std::move(by_value);
  return summary.dump(2) + "\n";
}

SweepOutcome run_sweep(const SweepPlan& plan, const fs::path& dir, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path results_path = dir / "results.csv";
  const fs::path plan_path = dir / "sweep.toml";
  const std::string resolved = resolved_sweep_toml(plan);
  const std::size_t total = run_count(plan);

  // Every refusal comes before the first write.
  ExistingRows existing;
  if (fs::exists(results_path)) {
    if (!options.resume) {
      fail(results_path.string(), "results.csv",
           "holds an earlier sweep; pass --resume to finish it, or choose another --out");
    }
    if (!fs::exists(plan_path) || read_file(plan_path) != resolved) {
      fail(plan_path.string(), "sweep.toml", "differs from this sweep (another file, base or --set); cannot resume");
    }
    existing = read_existing_rows(plan, read_file(results_path), results_path.string());
  }

  fs::create_directories(dir);
  if (!fs::exists(plan_path) || read_file(plan_path) != resolved) replace_file(plan_path, resolved);
  const unsigned threads = thread_count(options.threads);
  const std::size_t chunk = options.chunk_runs ? options.chunk_runs : 64 * static_cast<std::size_t>(threads);
  SweepOutcome outcome;
  outcome.total = total;
  outcome.resumed = existing.lines.size();
  outcome.threads = threads;
  {
    CommittedFile results(results_path, existing.valid_bytes);
    if (existing.valid_bytes == 0) results.commit(header_line(plan));
    std::size_t done = existing.lines.size();
    for (const auto& [first, count] : missing_chunks(existing, total, chunk)) {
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
  replace_file(dir / "summary.json", summary);
  outcome.diverged = nlohmann::json::parse(summary)["diverged"].get<std::size_t>();
  outcome.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace supercav

#include "supercav/sweep.hpp"

#include "supercav/closed_loop.hpp"
#include "supercav/quantities.hpp"
#include "sweep_internal.hpp"

#include <fmt/format.h>

#include <charconv>
#include <limits>
#include <stdexcept>

// results.h5: the rows of a finished results.csv as typed columns, and with
// trajectories one group per run.

namespace supercav {

using namespace sweep_detail;

namespace {

// An empty column of the type a value of `sample`'s type is stored in.
template <class T>
ExportNode::Value column_for(const T&) {
  if constexpr (std::is_same_v<T, bool>) return std::vector<bool>{};
  else if constexpr (std::is_integral_v<T>) return std::vector<std::int64_t>{};
  else if constexpr (std::is_floating_point_v<T>) return std::vector<double>{};
  else return std::vector<std::string>{};
}

// The text of a results.csv cell: a quoted cell without its quotes, "" as ".
std::string unquoted(std::string_view cell) {
  if (!cell.starts_with('"')) return std::string(cell);
  std::string text;
  for (std::size_t i = 1; i + 1 < cell.size(); ++i) {
    text += cell[i];
    if (cell[i] == '"') ++i;
  }
  return text;
}

// Appends the cell to the column; an empty number cell (diverged_at of a run
// that finished) is NaN.
void append_cell(ExportNode::Value& column, std::string_view cell, std::string_view where) {
  const auto bad = [&] { return std::runtime_error(fmt::format("{}: unreadable cell '{}'", where, cell)); };
  std::visit(
      [&](auto& values) {
        using T = std::decay_t<decltype(values)>;
        if constexpr (std::is_same_v<T, std::vector<double>>) {
          const std::optional<double> v =
              cell.empty() ? std::numeric_limits<double>::quiet_NaN() : parse_number(cell);
          if (!v) throw bad();
          values.push_back(*v);
        } else if constexpr (std::is_same_v<T, std::vector<std::int64_t>>) {
          std::int64_t v = 0;
          const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
          if (error != std::errc{} || end != cell.data() + cell.size()) throw bad();
          values.push_back(v);
        } else if constexpr (std::is_same_v<T, std::vector<bool>>) {
          if (cell != "true" && cell != "false") throw bad();
          values.push_back(cell == "true");
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          values.push_back(unquoted(cell));
        } else {
          throw std::logic_error("sweep_tree: not a column");
        }
      },
      column);
}

}  // namespace

ExportNode sweep_tree(const SweepPlan& plan, std::string_view results_csv, bool trajectories) {
  const std::vector<std::string> names = result_columns(plan);
  // Each column's type: run and seed integers, a parameter its key's type, a metric its own.
  std::vector<ExportNode::Value> columns = {std::vector<std::int64_t>{}, std::vector<std::int64_t>{}};
  const Scenario first_run = sweep_run(plan, 0).scenario;
  for (const std::string& key : plan.parameter_keys) {
    columns.push_back(std::visit([](const auto& v) { return column_for(v); }, *get_field(first_run, key)));
  }
  for_each_metric(Metrics{}, [&](std::string_view, const auto& value) { columns.push_back(column_for(value)); });

  std::size_t line_number = 1;
  for (std::size_t start = results_csv.find('\n') + 1; start < results_csv.size(); ++line_number) {
    const std::size_t end = results_csv.find('\n', start);
    const std::vector<std::string_view> cells = split_fields(results_csv.substr(start, end - start));
    const std::string where = fmt::format("results.csv: line {}", line_number + 1);
    if (cells.size() != columns.size()) throw std::runtime_error(where + ": wrong number of cells");
    for (std::size_t c = 0; c < cells.size(); ++c) append_cell(columns[c], cells[c], where);
    start = end == std::string_view::npos ? results_csv.size() : end + 1;
  }

  // Filled apart and then moved in: a reference from child() dies when its parent grows.
  ExportNode results, units;
  for (std::size_t c = 0; c < names.size(); ++c) {
    results.child(names[c]) = ExportNode{std::move(columns[c]), {}};
    const Quantity* q = find_quantity(scenario_key_quantities, names[c]);
    if (!q) q = find_quantity(metric_quantities, names[c]);
    units.child(names[c]) = ExportNode{std::string(q ? q->unit : "-"), {}};
  }
  ExportNode root;
  root.child("name") = ExportNode{plan.name, {}};
  root.child("results") = std::move(results);
  root.child("units") = std::move(units);
  root.child("sweep_toml") = ExportNode{resolved_sweep_toml(plan), {}};
  if (trajectories) {
    ExportNode& runs = root.child("runs");
    const std::size_t total = run_count(plan);
    const int width = static_cast<int>(fmt::format("{}", total - 1).size());
    for (std::size_t i = 0; i < total; ++i) {
      const SweepRun run = sweep_run(plan, i);
      runs.child(fmt::format("run_{:0{}}", i, width)) = run_tree(run.scenario, simulate(run.scenario));
    }
  }
  return root;
}

}  // namespace supercav

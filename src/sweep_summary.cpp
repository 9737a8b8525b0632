#include "supercav/sweep.hpp"

#include "supercav/number_text.hpp"
#include "sweep_internal.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <limits>
#include <map>
#include <stdexcept>

// The summary: summary.json from the rows of a finished results.csv.

namespace supercav {

using namespace sweep_detail;

std::optional<double> sweep_detail::parse_number(std::string_view text) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

namespace {

nlohmann::ordered_json value_json(const FieldValue& value) {
  return std::visit([](const auto& v) { return nlohmann::ordered_json(v); }, value);
}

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

}  // namespace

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
      group_of_value[a].emplace(csv_value(v), groups.size());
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
        const std::string_view cell = fields[first_metric + m];
        if (cell.empty()) continue;  // diverged_at or invalid_at of a run without that event
        const std::optional<double> v = cell == "true" ? 1.0 : cell == "false" ? 0.0 : parse_number(cell);
        if (!v) throw malformed(line);
        group.metrics[m].add(*v);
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
      entry.update(group_json(groups[group_of_value[a].find(csv_value(v))->second]));
      values.push_back(std::move(entry));
    }
    by_value[plan.grid[a].key] = std::move(values);
  }
  summary["by_value"] = std::move(by_value);
  return json_text(summary) + "\n";
}

}  // namespace supercav

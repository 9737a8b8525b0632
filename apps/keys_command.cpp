#include "commands.hpp"

#include "supercav/number_text.hpp"
#include "supercav/quantities.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <memory>
#include <type_traits>

namespace supercav::cli {

namespace {

template <class Field>
std::string_view type_name() {
  if constexpr (std::is_same_v<Field, double>) return "real";
  else if constexpr (std::is_same_v<Field, std::optional<double>>) return "real or unset";
  else if constexpr (std::is_same_v<Field, bool>) return "boolean";
  else if constexpr (std::is_integral_v<Field>) return "integer";
  else return "string";
}

std::string value_text(const std::optional<FieldValue>& value) {
  if (!value) return "unset";
  return std::visit(
      [](const auto& v) -> std::string {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, bool>) return v ? "true" : "false";
        else return fmt::format("{}", v);
      },
      *value);
}

nlohmann::ordered_json value_json(const std::optional<FieldValue>& value) {
  if (!value) return nullptr;
  return std::visit([](const auto& v) { return nlohmann::ordered_json(v); }, *value);
}

struct KeyRow {
  std::string key, type, unit, meaning;
  std::optional<FieldValue> paper, model;
};

std::vector<KeyRow> key_rows() {
  const Scenario paper = paper_scenario();
  const Scenario model;
  std::vector<KeyRow> rows;
  for_each_field(paper, [&](std::string_view key, const auto& field) {
    const Quantity* q = find_quantity(scenario_key_quantities, key);
    rows.push_back({std::string(key), std::string(type_name<std::decay_t<decltype(field)>>()),
                    q ? std::string(q->unit) : "?", q ? std::string(q->meaning) : "?", get_field(paper, key),
                    get_field(model, key)});
  });
  return rows;
}

}  // namespace

void add_keys_command(CLI::App& app, Action& action) {
  auto json = std::make_shared<bool>(false);
  CLI::App* command = app.add_subcommand(
      "keys", "list every scenario key with its type, unit, default (the paper scenario) and meaning");
  command->add_flag("--json", *json, "print a JSON array instead of the table");
  command->callback([&action, json] {
    action = [json] {
      const std::vector<KeyRow> rows = key_rows();
      if (*json) {
        nlohmann::ordered_json out = nlohmann::ordered_json::array();
        for (const KeyRow& r : rows) {
          out.push_back({{"key", r.key}, {"type", r.type}, {"unit", r.unit}, {"default", value_json(r.paper)},
                         {"model_default", value_json(r.model)}, {"meaning", r.meaning}});
        }
        fmt::print("{}\n", json_text(out));
        return 0;
      }
      std::size_t key_width = 3, type_width = 4, unit_width = 4, value_width = 7;
      for (const KeyRow& r : rows) {
        key_width = std::max(key_width, r.key.size());
        type_width = std::max(type_width, r.type.size());
        unit_width = std::max(unit_width, r.unit.size());
        value_width = std::max(value_width, value_text(r.paper).size());
      }
      const auto line = [&](std::string_view key, std::string_view type, std::string_view unit,
                            std::string_view value, std::string_view meaning) {
        fmt::print("{:<{}}  {:<{}}  {:<{}}  {:<{}}  {}\n", key, key_width, type, type_width, unit, unit_width, value,
                   value_width, meaning);
      };
      line("key", "type", "unit", "default", "meaning");
      std::string differing;
      for (const KeyRow& r : rows) {
        line(r.key, r.type, r.unit, value_text(r.paper), r.meaning);
        if (r.paper != r.model) differing += fmt::format("{}{} = {}", differing.empty() ? "" : ", ", r.key,
                                                         value_text(r.model));
      }
      fmt::print(
          "\nDefaults are the paper scenario's, which a scenario file starts from unless it says otherwise;\n"
          "base = \"defaults\" starts from the model's defaults instead: {}.\n"
          "name = \"...\" at the top of a file names the run (and its folder out/<name>/).\n"
          "Angles are in radians and frequencies in rad/s throughout.\n",
          differing);
      return 0;
    };
  });
}

}  // namespace supercav::cli

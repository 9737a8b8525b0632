#include "commands.hpp"

#include "supercav/input_checks.hpp"

#include <fmt/core.h>

namespace supercav::cli {

void add_scenario_options(CLI::App* command, ScenarioArgs& args) {
  command->add_option("FILE", args.file, "scenario TOML file (default: the embedded paper scenario)");
  command->add_option("--set", args.sets, "override a scenario key, e.g. --set controller.delay_error=0.2")
      ->type_name("KEY=VALUE");
}

Scenario load_scenario(const ScenarioArgs& args) {
  std::vector<Override> overrides;
  overrides.reserve(args.sets.size());
  for (const auto& text : args.sets) overrides.push_back(parse_override(text));
  std::optional<std::filesystem::path> file;
  if (args.file) file = *args.file;
  Scenario scenario = supercav::load_scenario(file, overrides);
  for (const std::string& warning : unit_warnings(scenario)) fmt::print(stderr, "supercav: warning: {}\n", warning);
  return scenario;
}

}  // namespace supercav::cli

#include "commands.hpp"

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
  return supercav::load_scenario(file, overrides);
}

}  // namespace supercav::cli

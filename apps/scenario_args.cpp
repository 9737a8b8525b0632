#include "commands.hpp"

#include "supercav/input_checks.hpp"
#include "supercav/io.hpp"

#include <fmt/format.h>

#include <charconv>

namespace supercav::cli {

void add_scenario_options(CLI::App* command, ScenarioArgs& args) {
  command->add_option("FILE", args.file, "scenario TOML file (default: the embedded paper scenario)");
  add_set_option(command, args.sets, "override a scenario key, e.g. --set controller.delay_error=0.2");
}

CLI::Option* add_set_option(CLI::App* command, std::vector<std::string>& sets, const std::string& help) {
  return command->add_option("--set", sets, help)->type_name("KEY=VALUE")->allow_extra_args(false);
}

std::filesystem::path output_folder(const std::optional<std::string>& out, const std::string& name) {
  if (out) return *out;
  if (name.empty() || name == "." || name == "..") {
    throw InputError("--out", "out/" + name,
                     fmt::format("the name '{}' (from the file's name) is no folder name; pass --out", name));
  }
  if (name.size() > max_output_folder_name) {
    std::size_t shown = 24;  // bytes of the name in the message, not cutting a UTF-8 character
    while ((static_cast<unsigned char>(name[shown]) & 0xC0) == 0x80) --shown;
    throw InputError("--out", "out/",
                     fmt::format("the run's name '{}...' is {} bytes, longer than a folder name may be ({}); "
                                 "pass --out or give the run a shorter name",
                                 name.substr(0, shown), name.size(), max_output_folder_name));
  }
  return std::filesystem::path("out") / name;
}

CLI::Validator count_in_range(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (ec == std::errc() && end == text.data() + text.size() && value >= min && value <= max) return {};
        return fmt::format("must be a whole number from {} to {}, got '{}'", min, max, text);
      },
      fmt::format("{}..{}", min, max));
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& warning : warnings) fmt::print(stderr, "supercav: warning: {}\n", warning);
}

Scenario load_scenario(const ScenarioArgs& args, ScenarioUse use) {
  std::vector<Override> overrides;
  overrides.reserve(args.sets.size());
  for (const auto& text : args.sets) overrides.push_back(parse_override(text));
  std::optional<std::filesystem::path> file;
  if (args.file) file = *args.file;
  Scenario scenario = supercav::load_scenario(file, overrides);
  print_warnings(use == ScenarioUse::flown ? flight_warnings(scenario) : unit_warnings(scenario, true));
  return scenario;
}

}  // namespace supercav::cli

#include "commands.hpp"

#include "supercav/input_checks.hpp"
#include "supercav/io.hpp"
#include "supercav/number_text.hpp"

#include <fmt/format.h>

#include <charconv>

namespace supercav::cli {

void add_scenario_options(CLI::App* command, ScenarioArgs& args) {
  command->add_option("FILE", args.file, "scenario TOML file (default: the embedded paper scenario)");
  add_set_option(command, args.sets, "override a scenario key, e.g. --set controller.delay_error=0.2");
}

CLI::Option* add_set_option(CLI::App* command, std::vector<std::string>& sets, const std::string& help) {
  // The help shows one KEY=VALUE, not CLI11's "KEY=VALUE ...", which reads as a list after one --set.
  return command->add_option("--set", sets, help + " (one key per --set; repeat it for more)")
      ->option_text("KEY=VALUE")
      ->allow_extra_args(false);
}

std::filesystem::path output_folder(const std::optional<std::string>& out, const std::string& name,
                                    std::size_t longest_name) {
  if (out) return *out;
  if (name.empty() || name == "." || name == "..") {
    throw InputError("--out", "out/" + name,
                     fmt::format("the name '{}' (from the file's name) is no folder name; pass --out", name));
  }
  if (name.size() > longest_name) {
    // The name's first bytes, not cutting a UTF-8 character; a file's name need not be UTF-8.
    const std::string shown = utf8_text(name.substr(0, 24 + 3));
    std::size_t end = std::min<std::size_t>(24, shown.size());
    while (end > 0 && (static_cast<unsigned char>(shown[end]) & 0xC0) == 0x80) --end;
    throw InputError("--out", "out/",
                     fmt::format("the name '{}...' is {} bytes, longer than this folder's name may be ({}); "
                                 "pass --out or a shorter name",
                                 shown.substr(0, end), name.size(), longest_name));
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

namespace {

// "key=value" whose key is a scenario key.
bool looks_like_override(std::string_view text) {
  const std::size_t equals = text.find('=');
  return equals != std::string_view::npos && is_scenario_key(text.substr(0, equals));
}

}  // namespace

Scenario load_scenario(const ScenarioArgs& args, ScenarioUse use) {
  std::vector<Override> overrides;
  overrides.reserve(args.sets.size());
  for (const auto& text : args.sets) overrides.push_back(parse_override(text));
  std::optional<std::filesystem::path> file;
  if (args.file) file = *args.file;
  // "--set a=1 b=2" makes b=2 the scenario file.
  if (std::error_code ignored; file && looks_like_override(*args.file) && !std::filesystem::exists(*file, ignored)) {
    throw InputError(*args.file, "file",
                     fmt::format("no such file; an override needs a --set of its own: --set {}", *args.file));
  }
  Scenario scenario = supercav::load_scenario(file, overrides, use);
  if (use == ScenarioUse::flown) {
    print_warnings(flight_warnings(scenario));
  } else {
    std::vector<std::string> set_keys;
    for (const Override& o : overrides) set_keys.push_back(o.key);
    print_warnings(analysis_warnings(scenario, set_keys));
  }
  return scenario;
}

}  // namespace supercav::cli

// libFuzzer target: scenario TOML text. Any input either parses into a valid
// scenario or throws InputError; a parsed scenario survives to_toml -> parse
// with every key and its name equal.

#include "supercav/scenario.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  supercav::Scenario scenario;
  try {
    scenario = supercav::parse_scenario(text, "fuzz.toml");
  } catch (const supercav::InputError&) {
    return 0;
  }
  const supercav::Scenario again = supercav::parse_scenario(supercav::to_toml(scenario), "to_toml");
  for (const std::string& key : supercav::scenario_keys()) {
    if (supercav::get_field(scenario, key) != supercav::get_field(again, key)) {
      std::fprintf(stderr, "round trip changed %s\n", key.c_str());
      std::abort();
    }
  }
  if (again.name != scenario.name) {
    std::fprintf(stderr, "round trip changed the name\n");
    std::abort();
  }
  return 0;
}

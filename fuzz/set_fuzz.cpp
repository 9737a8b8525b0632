// libFuzzer target: one `--set KEY=VALUE` on the paper scenario. Any input
// either gives a valid scenario or throws InputError.

#include "supercav/scenario.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const supercav::Override overrides[] = {supercav::parse_override(text)};
    supercav::load_scenario(std::nullopt, overrides);
  } catch (const supercav::InputError&) {
  }
  return 0;
}

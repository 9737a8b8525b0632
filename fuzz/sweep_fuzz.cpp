// libFuzzer target: sweep TOML text. Any input either gives a plan of valid runs
// or throws InputError. A relative `base` resolves in a folder that does not exist.

#include "supercav/sweep.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const supercav::SweepPlan plan = supercav::parse_sweep(text, "fuzz.toml", "/nonexistent/supercav-fuzz");
    if (supercav::run_count(plan) > 0) supercav::sweep_run(plan, supercav::run_count(plan) - 1);
  } catch (const supercav::InputError&) {
  }
  return 0;
}

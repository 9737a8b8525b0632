# libFuzzer targets (clang only): configure with SUPERCAV_FUZZ=ON, see `make fuzz`
# and docs/robustness.md. The library is built with -fsanitize=fuzzer-no-link by
# the caller's flags; each target adds the fuzzer's main.
foreach(name scenario_fuzz sweep_fuzz set_fuzz)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE supercav_core)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

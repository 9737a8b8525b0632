add_executable(supercav
  main.cpp
  scenario_args.cpp
  simulate_command.cpp
  analyze_command.cpp
  sweep_command.cpp
  boundary_command.cpp
  keys_command.cpp
)
target_link_libraries(supercav PRIVATE supercav_core CLI11::CLI11)
target_compile_options(supercav PRIVATE -Wall -Wextra -Wpedantic)
install(TARGETS supercav RUNTIME DESTINATION bin)

find_package(GTest REQUIRED)
include(GoogleTest)

# One test file per public header.
set(SUPERCAV_TESTS
  vehicle_test
  linear_systems_test
  analysis_test
)
foreach(name IN LISTS SUPERCAV_TESTS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE supercav_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SUPERCAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# supercav analyze end to end: --json keys, undefined steps, exit code 2 for bad input.
add_test(NAME analyze_cli COMMAND ${CMAKE_COMMAND} -DSUPERCAV=$<TARGET_FILE:supercav> -P ${CMAKE_CURRENT_SOURCE_DIR}/analyze_cli_test.cmake)

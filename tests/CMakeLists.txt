find_package(GTest REQUIRED)
include(GoogleTest)

# Test executables link without LTO: supercav_core's objects are fat (they carry
# machine code next to the LTO bytecode), so a test links in seconds instead of
# re-optimising the whole library once per test. The shipped binary, the Python
# extension and the benchmarks keep LTO.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
if(SUPERCAV_FAT_LTO_OBJECTS)
  add_link_options(-fno-lto)
endif()

# One test file per public header.
set(SUPERCAV_TESTS
  vehicle_test
  planing_test
  dynamics_test
  reference_test
  noise_test
  history_test
  feedback_linearizing_controller_test
  controller_factory_test
  plant_test
  integrator_test
  recorder_test
  validity_test
  number_text_test
  simulator_test
  batch_simulator_test
  closed_loop_test
  scenario_test
  output_test
  linear_systems_test
  analysis_test
  loop_analysis_test
  delay_spectrum_test
  sweep_test
  boundary_test
  quantities_test
  input_checks_test
  export_test
  io_test
  qp_test
  receding_horizon_controller_test
)
foreach(name IN LISTS SUPERCAV_TESTS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE supercav_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SUPERCAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The label `threads` selects what `make sanitize` runs under ThreadSanitizer.
  if(name STREQUAL "sweep_test" OR name STREQUAL "boundary_test")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS threads)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The batch engine's wider instruction sets share no code with the baseline.
if(SUPERCAV_WIDE_LANES)
  add_test(NAME wide_lane_objects COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/wide_lane_objects_test.sh
                                          $<TARGET_OBJECTS:supercav_core>)
endif()

# The command line as a user calls it: exit codes, messages, files left behind.
add_test(NAME cli_test
  COMMAND ${CMAKE_COMMAND} -E env SUPERCAV=$<TARGET_FILE:supercav> SOURCE_DIR=${PROJECT_SOURCE_DIR}
          BUILD_DIR=${PROJECT_BINARY_DIR} bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)

# supercav analyze end to end: --json keys, undefined steps, exit code 2 for bad input.
add_test(NAME analyze_cli COMMAND ${CMAKE_COMMAND} -DSUPERCAV=$<TARGET_FILE:supercav> -P ${CMAKE_CURRENT_SOURCE_DIR}/analyze_cli_test.cmake)
add_test(NAME studies_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies_cli_test.sh $<TARGET_FILE:supercav>)
set_tests_properties(studies_cli PROPERTIES LABELS threads)
# Adversarial input through the command line (docs/robustness.md).
add_test(NAME robustness_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robustness_cli_test.sh $<TARGET_FILE:supercav> ${PROJECT_SOURCE_DIR})
add_test(NAME fuzz_regressions_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_regressions_test.sh $<TARGET_FILE:supercav> ${PROJECT_SOURCE_DIR})


# The QP solver against cvxopt's interior-point solver on problems recorded from
# receding-horizon runs (tests/data/qp), with Debian's interpreter (python3-cvxopt).
add_executable(qp_solve qp_solve.cpp)
target_link_libraries(qp_solve PRIVATE supercav_core)
if(NOT Python_EXECUTABLE)
  find_package(Python COMPONENTS Interpreter REQUIRED)
endif()
add_test(NAME qp_cvxopt
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/qp_cvxopt_check.py $<TARGET_FILE:qp_solve>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/qp)
# The installed package as another project uses it: install into a scratch
# prefix, then configure, build and run examples/custom_controller against it.
add_test(NAME installed_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_FLAGS}")

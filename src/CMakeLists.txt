# The embedded paper scenario is scenarios/paper.toml itself, so the two cannot drift.
file(READ ${PROJECT_SOURCE_DIR}/scenarios/paper.toml SUPERCAV_PAPER_TOML)
configure_file(paper_scenario.inc.in ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_scenario.inc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/paper.toml)

add_library(supercav_core STATIC
  field_problem.cpp
  vehicle.cpp
  dynamics.cpp
  plant.cpp
  planing.cpp
  reference.cpp
  noise.cpp
  history.cpp
  controller.cpp
  feedback_linearizing_controller.cpp
  controller_factory.cpp
  receding_horizon_controller.cpp
  validity.cpp
  recorder.cpp
  qp.cpp
  simulator.cpp
  batch_simulator.cpp
  closed_loop.cpp
  scenario.cpp
  output.cpp
  number_text.cpp
  linear_systems.cpp
  analysis.cpp
  analysis_claims.cpp
  analysis_report.cpp
  analysis_text.cpp
  sweep_plan.cpp
  sweep_pool.cpp
  sweep_results.cpp
  sweep_summary.cpp
  sweep_export.cpp
  io.cpp
  toml_input.cpp
  loop_analysis.cpp
  delay_spectrum.cpp
  boundary.cpp
  version.cpp
  input_checks.cpp
  export.cpp
)
target_include_directories(supercav_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(supercav_core
  PUBLIC Eigen3::Eigen fmt::fmt-header-only nlohmann_json::nlohmann_json
  PRIVATE HDF5::HDF5)
if(SUPERCAV_TOML_HEADER_ONLY OR SUPERCAV_LINKS_STATIC_RUNTIME)
  get_target_property(SUPERCAV_TOML_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(supercav_core SYSTEM PRIVATE ${SUPERCAV_TOML_INCLUDE})
  target_compile_definitions(supercav_core PRIVATE TOML_HEADER_ONLY=1)
else()
  target_link_libraries(supercav_core PRIVATE tomlplusplus::tomlplusplus)
endif()
target_compile_options(supercav_core PRIVATE -Wall -Wextra -Wpedantic)
# The batch engine's wider lanes on x86-64 (docs/speed.md): one file per
# instruction set, compiled for it and called only where the processor has it,
# so the library itself still runs on any x86-64. They are built
# - when the baseline itself has no AVX (with -march=native it is already wide;
#   batch_simulator.cpp checks this with the real flags),
# - with the baseline's alignment of Eigen's fixed-size types (16 bytes), so
#   that the structures they share with it have one layout,
# - in optimised builds only: unoptimised or sanitizer builds (-O0, clang -O1)
#   leave Eigen's double accessors out of line in them, which the linker could
#   then hand to the baseline code (tests/wide_lane_objects_test.sh).
include(CheckCXXSourceCompiles)
unset(SUPERCAV_BASELINE_WITHOUT_AVX CACHE)
check_cxx_source_compiles("#ifdef __AVX__\n#error baseline has AVX\n#endif\nint main() { return 0; }"
                          SUPERCAV_BASELINE_WITHOUT_AVX)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND SUPERCAV_BASELINE_WITHOUT_AVX
   AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  message(STATUS "supercav: batch engine with AVX2 and AVX-512 lanes chosen at run time")
  target_sources(supercav_core PRIVATE lane_kernel_avx2.cpp lane_kernel_avx512.cpp)
  set_source_files_properties(lane_kernel_avx2.cpp lane_kernel_avx512.cpp PROPERTIES
    COMPILE_DEFINITIONS "SUPERCAV_LANE_KERNEL_FILE;EIGEN_MAX_ALIGN_BYTES=16")
  set_source_files_properties(lane_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
  # Eigen refuses AVX-512 without FMA; -ffp-contract=off keeps products and sums apart.
  set_source_files_properties(lane_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mfma")
  target_compile_definitions(supercav_core PRIVATE SUPERCAV_WIDE_LANES=1)
  set(SUPERCAV_WIDE_LANES ON PARENT_SCOPE)
endif()
# Fat LTO objects, so that tests can link them without LTO (tests/CMakeLists.txt).
if(CMAKE_INTERPROCEDURAL_OPTIMIZATION AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(SUPERCAV_FAT_LTO_OBJECTS ON PARENT_SCOPE)
  target_compile_options(supercav_core PRIVATE -ffat-lto-objects)
endif()
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS SUPERCAV_VERSION="${PROJECT_VERSION}")
# The noise draw reads neither errno nor floating-point exception flags; without
# them its square roots need no library call for negative arguments and its
# comparisons become selects, so its loops vectorise (docs/speed.md). Neither
# option changes a value.
set_source_files_properties(noise.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# Batched runs equal single runs bit for bit only if every lane rounds as the
# scalar code does: no fused multiply-add contraction (nor -ffast-math) anywhere
# the physics is instantiated, which is every target that links the core.
target_compile_options(supercav_core PUBLIC -ffp-contract=off)
# xsimd is header-only; Debian's package config also names libxtl, which it
# does not need for this use, so only its include folder is taken.
target_include_directories(supercav_core SYSTEM PUBLIC ${xsimd_INCLUDE_DIRS})

# Installed as supercav::supercav with its headers and a CMake package, so that
# another project's find_package(supercav) can build its own controllers.
add_library(supercav::supercav ALIAS supercav_core)
set_target_properties(supercav_core PROPERTIES EXPORT_NAME supercav OUTPUT_NAME supercav)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS supercav_core EXPORT supercavTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/supercav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(SUPERCAV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/supercav)
install(EXPORT supercavTargets NAMESPACE supercav:: DESTINATION ${SUPERCAV_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/supercavConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/supercavConfig.cmake INSTALL_DESTINATION ${SUPERCAV_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/supercavConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/supercavConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/supercavConfigVersion.cmake
  DESTINATION ${SUPERCAV_CMAKE_DIR})

cmake_minimum_required(VERSION 3.25)
project(supercav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The physics is many small functions across files; link-time optimisation
# inlines them into the step loop (measured: see README, Speed).
# Sanitizer and fuzzing builds turn it off (SUPERCAV_LTO=OFF): instrumented LTO
# links are slow and the sanitizers' reports lose their line numbers.
option(SUPERCAV_LTO "Link-time optimisation in Release builds" ON)
include(CheckIPOSupported)
check_ipo_supported(RESULT SUPERCAV_IPO OUTPUT SUPERCAV_IPO_MESSAGE)
if(SUPERCAV_LTO AND SUPERCAV_IPO AND CMAKE_BUILD_TYPE STREQUAL "Release")
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

option(SUPERCAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SUPERCAV_BUILD_BENCH "Build the Google Benchmark executable" ON)
option(SUPERCAV_BUILD_PYTHON "Build the pybind11 extension" ON)
option(SUPERCAV_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
# toml++ compiled into the library with its own assertions live (when NDEBUG is
# not set), so that sanitizer and fuzzing builds check the parser too.
option(SUPERCAV_TOML_HEADER_ONLY "Compile toml++ from its headers instead of linking Debian's library" OFF)
# The supercav command starts faster with the C++ runtime linked in (README,
# Speed). No shared library it loads may then bring a second runtime: fmt comes
# from its headers in every build, toml++ too in the builds that link it in.
option(SUPERCAV_STATIC_RUNTIME "Link the C++ runtime into the supercav command in Release builds (toml++ from its headers)" ON)
set(SUPERCAV_LINKS_STATIC_RUNTIME OFF)
if(SUPERCAV_STATIC_RUNTIME AND CMAKE_BUILD_TYPE STREQUAL "Release")
  set(SUPERCAV_LINKS_STATIC_RUNTIME ON)
  if(NOT SUPERCAV_TOML_HEADER_ONLY)
    message(STATUS "supercav: toml++ from its headers, for SUPERCAV_STATIC_RUNTIME")
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
# FindHDF5 probes its C library with a C compiler.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(xsimd REQUIRED)

add_subdirectory(src)
add_subdirectory(apps)
if(SUPERCAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SUPERCAV_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SUPERCAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SUPERCAV_FUZZ)
  add_subdirectory(fuzz)
endif()

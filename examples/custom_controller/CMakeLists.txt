# A project of its own that builds a controller against an installed supercav:
#   cmake -S examples/custom_controller -B build-example -DCMAKE_PREFIX_PATH=<supercav prefix>
cmake_minimum_required(VERSION 3.25)
project(custom_controller LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(supercav 0.1 REQUIRED)
add_executable(custom_controller main.cpp)
target_link_libraries(custom_controller PRIVATE supercav::supercav)

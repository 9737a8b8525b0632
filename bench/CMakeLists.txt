find_package(benchmark REQUIRED)
add_executable(supercav_bench supercav_bench.cpp sweep_bench.cpp)
target_link_libraries(supercav_bench PRIVATE supercav_core benchmark::benchmark)

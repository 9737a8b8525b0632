#!/usr/bin/env bash
# find_package(supercav) from another project: install, build the example, run it.
set -euo pipefail
# The example is compiled like the library (a sanitizer build's flags included).
build=$1 source=$2 compiler=$3 flags=${4:-}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build" --prefix "$scratch/prefix" > /dev/null
test -f "$scratch/prefix/lib/cmake/supercav/supercavConfig.cmake"
test -f "$scratch/prefix/include/supercav/controller.hpp"
cmake -S "$source/examples/custom_controller" -B "$scratch/example" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_CXX_COMPILER="$compiler" \
  -DCMAKE_CXX_FLAGS="$flags" > /dev/null
cmake --build "$scratch/example" > /dev/null
output=$("$scratch/example/custom_controller")
echo "$output"
grep -q "^respectful (example) .* clamped=0.000$" <<< "$output"

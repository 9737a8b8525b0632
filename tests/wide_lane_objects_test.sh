#!/bin/sh
# The files compiled for wider instruction sets (src/lane_kernel_avx*.cpp) may
# define shared (weak) code only for batch types of their own set: the linker
# keeps one copy of each weak symbol for the whole program, and a copy compiled
# with AVX instructions must never serve the baseline code. Argument: the
# library's object files, separated by ';' (CMake's list).
status=0
checked=0
IFS=';'
for object in $1; do
  case "$object" in *lane_kernel_avx*) ;; *) continue ;; esac
  checked=$((checked + 1))
  shared=$(nm -C --defined-only "$object" | grep -E ' [WVu] ' | grep -v -E 'xsimd::(avx2|avx512f)>')
  if [ -n "$shared" ]; then
    echo "$object defines shared code that is not batch-typed:"
    echo "$shared"
    status=1
  fi
done
if [ "$checked" -ne 2 ]; then
  echo "expected the two lane_kernel_avx* objects among the arguments, found $checked"
  exit 1
fi
exit $status

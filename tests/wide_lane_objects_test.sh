#!/bin/sh
# The files compiled for wider instruction sets (src/lane_kernel_avx*.cpp) may
# define shared (weak) code only for batch types of their own set: the linker
# keeps one copy of each weak symbol for the whole program, and a copy compiled
# with AVX instructions must never serve the baseline code. Both symbol tables
# are read: the machine code's (what a link without LTO uses) and, where there
# is one, the LTO table (what the LTO links of the command, the Python module
# and the benchmarks use). They must also run nothing at start-up, which every
# processor does. Argument: the library's object files, separated by ';'.
status=0
checked=0
fail() {
  echo "$object: $1"
  [ -n "$2" ] && echo "$2"
  status=1
}
IFS=';'
for object in $1; do
  case "$object" in *lane_kernel_avx*) ;; *) continue ;; esac
  checked=$((checked + 1))
  symbols=$(nm -C --defined-only "$object") || { fail "nm cannot read it"; continue; }
  # A file that defines no factory was not read for what it is (an empty or foreign object).
  echo "$symbols" | grep -q -E ' T supercav::detail::make_avx(2|512)_kernel' || fail "defines no kernel factory"
  # DW.ref.__gxx_personality_v0 is data (a pointer to the unwinder), not code.
  shared=$(echo "$symbols" | grep -E ' [WVu] ' | grep -v -E 'xsimd::(avx2|avx512f)>|DW\.ref\.__gxx_personality_v0')
  [ -z "$shared" ] || fail "its machine code defines shared code that is not batch-typed:" "$shared"
  if readelf -S -W "$object" | grep -q '\.gnu\.lto_\.symtab'; then
    shared=$(readelf -W --lto-syms "$object" | grep ' WEAKDEF ' | awk '{print $NF}' | c++filt -_ |
             grep -v -E 'xsimd::(avx2|avx512f)>')
    [ -z "$shared" ] || fail "its LTO code defines shared code that is not batch-typed:" "$shared"
  fi
  if readelf -S -W "$object" | grep -q -E '\.(init_array|ctors)'; then fail "runs code at start-up"; fi
done
if [ "$checked" -ne 2 ]; then
  echo "expected the two lane_kernel_avx* objects among the arguments, found $checked"
  exit 1
fi
exit $status

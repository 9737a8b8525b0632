#!/usr/bin/env bash
# Every kept fuzz regression input (fuzz/regressions/) through the command line
# of the ordinary build: scenario and sweep inputs as files, --set inputs as one
# --set value. Each is a result (exit 0) or bad input (exit 2), never a crash.
# Usage: fuzz_regressions_test.sh path/to/supercav source/dir
set -u
supercav=$1
regressions=$2/fuzz/regressions
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
runs=0

# check NAME COMMAND...: exit 0 or 2.
check() {
  local name=$1
  shift
  "$@" >/dev/null 2>"$work/err"
  local rc=$?
  runs=$((runs + 1))
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 2 ]; then
    echo "FAIL: $name: exit $rc: $(head -c 300 "$work/err")" >&2
    failures=$((failures + 1))
  fi
}
short=(--set simulation.duration=0.05)

for file in "$regressions"/scenario/*; do
  check "$file" "$supercav" simulate "$file" "${short[@]}" --out "$work/out$runs"
done
for file in "$regressions"/sweep/*; do
  check "$file" "$supercav" sweep "$file" "${short[@]}" --out "$work/out$runs"
done
for file in "$regressions"/set/*; do
  check "$file" "$supercav" simulate "${short[@]}" --set "$(cat "$file")" --out "$work/out$runs"
done

if [ "$failures" -ne 0 ]; then
  echo "$failures of $runs regression inputs failed" >&2
  exit 1
fi
echo "all $runs fuzz regression inputs gave exit 0 or 2"

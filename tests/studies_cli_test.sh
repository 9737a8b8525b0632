#!/usr/bin/env bash
# End-to-end checks of `supercav sweep` and `supercav boundary`: determinism
# across --jobs, resume after killing a running sweep, and bad input.
# Usage: studies_cli_test.sh path/to/supercav
set -u
supercav=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# Short runs: every property checked here is independent of the run length.
cat >"$work/small.toml" <<'EOF'
[set]
"simulation.duration" = 0.2
[grid]
"actuator.bandwidth" = [80, 200]
"controller.delay_error" = { from = -0.2, to = 0.2, count = 3 }
[monte_carlo]
runs = 4
seed = 3
"cavity.noise.seed" = "per-run"
"cavity.noise.amplitude" = { uniform = [0.05, 0.3] }
EOF

# --- determinism across --jobs --------------------------------------------------
"$supercav" sweep "$work/small.toml" --jobs 1 --out "$work/j1" 2>/dev/null || fail "sweep --jobs 1 failed"
"$supercav" sweep "$work/small.toml" --jobs 2 --out "$work/j2" 2>/dev/null || fail "sweep --jobs 2 failed"
cmp -s "$work/j1/results.csv" "$work/j2/results.csv" || fail "results.csv differs between --jobs 1 and 2"
cmp -s "$work/j1/summary.json" "$work/j2/summary.json" || fail "summary.json differs between --jobs 1 and 2"
# --jobs 0 is all cores, as without --jobs (and jobs=0 in Python).
"$supercav" sweep "$work/small.toml" --jobs 0 --out "$work/j0" 2>"$work/j0.err" || fail "sweep --jobs 0 failed"
cmp -s "$work/j1/results.csv" "$work/j0/results.csv" || fail "results.csv differs between --jobs 1 and 0"
"$supercav" sweep "$work/small.toml" --out "$work/jdefault" 2>"$work/jdefault.err" || fail "sweep without --jobs failed"
threads_of() { grep -o 'on [0-9]* thread' "$1"; }
# All cores are the online processors (std::thread::hardware_concurrency); on
# one core this cannot tell 0 from 1.
cores=$(getconf _NPROCESSORS_ONLN)
[ "$(threads_of "$work/j0.err")" = "on $cores thread" ] && [ "$(threads_of "$work/jdefault.err")" = "on $cores thread" ] ||
  fail "--jobs 0 and no --jobs should use all $cores cores: $(cat "$work/j0.err" "$work/jdefault.err")"
rows=$(($(wc -l <"$work/j1/results.csv") - 1))
[ "$rows" -eq 24 ] || fail "expected 24 rows, got $rows"

# A file whose name is not UTF-8 (names are bytes): the run's name in the JSON and
# TOML it writes is U+FFFD there, so both read back, and --resume reads the sweep back.
bytes_name="$work/$(printf 'sw\377p').toml"
cp "$work/small.toml" "$bytes_name"
"$supercav" sweep "$bytes_name" --jobs 1 --out "$work/bytes" 2>"$work/bytes.err" || fail "sweep of a non-UTF-8 file name failed: $(cat "$work/bytes.err")"
python3 -c 'import json, sys, tomllib; json.load(open(sys.argv[1])); tomllib.load(open(sys.argv[2], "rb"))' \
  "$work/bytes/summary.json" "$work/bytes/sweep.toml" || fail "summary.json or sweep.toml of a non-UTF-8 file name do not read back"
cmp -s "$work/j1/results.csv" "$work/bytes/results.csv" || fail "a non-UTF-8 file name changed the rows"
"$supercav" sweep "$bytes_name" --jobs 1 --out "$work/bytes" --resume 2>/dev/null || fail "--resume of a non-UTF-8 file name failed"
# A sweep folder is written in place, not staged beside it: its name may have the file system's 255 bytes.
long_out="$work/$(printf 'c%.0s' $(seq 1 250))"
"$supercav" sweep "$work/small.toml" --jobs 1 --out "$long_out" 2>/dev/null || fail "a 250-byte sweep folder was refused"
"$supercav" sweep "$work/small.toml" --jobs 1 --out "$long_out" --resume 2>/dev/null || fail "--resume of a 250-byte sweep folder failed"
# Nor a control character in it (a newline would end sweep.toml's comment line).
newline_name="$work/$(printf 'a\nb').toml"
cp "$work/small.toml" "$newline_name"
"$supercav" sweep "$newline_name" --jobs 1 --out "$work/newline" 2>/dev/null || fail "sweep of a file name with a newline failed"
python3 -c 'import sys, tomllib; tomllib.load(open(sys.argv[1], "rb"))' "$work/newline/sweep.toml" ||
  fail "sweep.toml of a file name with a newline does not read back"

# Not a terminal: one summary line on stderr.
lines=$("$supercav" sweep "$work/small.toml" --out "$work/summary_line" 2>&1 >/dev/null | wc -l)
[ "$lines" -eq 1 ] || fail "expected a one-line summary on stderr, got $lines lines"

# A finished sweep is not overwritten without --resume, and --resume leaves it as it is.
before=$(cat "$work/j1/results.csv")
"$supercav" sweep "$work/small.toml" --out "$work/j1" 2>/dev/null
[ $? -eq 2 ] || fail "rerunning into a finished sweep without --resume should exit 2"
"$supercav" sweep "$work/small.toml" --out "$work/j1" --resume 2>/dev/null || fail "--resume of a finished sweep failed"
[ "$(cat "$work/j1/results.csv")" = "$before" ] || fail "--resume changed a finished sweep"
# The same sweep under another spelling of its file, or from the folder's own
# sweep.toml, is this sweep: finished, and --resume finds nothing to do.
(cd "$work" && "$supercav" sweep ./small.toml --out j1 2>"$work/spelt.err")
grep -qF "holds this sweep, finished (24 runs)" "$work/spelt.err" || fail "./small.toml is another sweep: $(cat "$work/spelt.err")"
kept_plan=$(cat "$work/j1/sweep.toml") kept_summary=$(cat "$work/j1/summary.json")
"$supercav" sweep "$work/j1/sweep.toml" --out "$work/j1" --resume 2>"$work/own.err" ||
  fail "--resume from the folder's own sweep.toml failed: $(cat "$work/own.err")"
[ "$(cat "$work/j1/results.csv")" = "$before" ] && [ "$(cat "$work/j1/sweep.toml")" = "$kept_plan" ] &&
  [ "$(cat "$work/j1/summary.json")" = "$kept_summary" ] || fail "--resume from the folder's sweep.toml changed the sweep"
# So does a finished sweep with its HDF5 export, whose results.h5 is the sweep's own.
"$supercav" sweep "$work/small.toml" --out "$work/h1" --format hdf5 2>/dev/null || fail "the hdf5 sweep failed"
"$supercav" sweep "$work/small.toml" --out "$work/h1" --format hdf5 --resume 2>"$work/h1.err" ||
  fail "--resume of a finished hdf5 sweep failed: $(cat "$work/h1.err")"
[ -s "$work/h1/results.h5" ] || fail "--resume lost results.h5"

# --- resume after killing a running sweep ----------------------------------------
# Under a sanitizer (make sanitize) every run is many times slower: fewer runs
# still leave several chunks on disk before the kill.
runs=20000
[ -n "${SUPERCAV_SANITIZER:-}" ] && runs=4000
cat >"$work/long.toml" <<EOF
[set]
"simulation.duration" = 0.05
[monte_carlo]
runs = $runs
seed = 11
"cavity.noise.seed" = "per-run"
"controller.delay_error" = { normal = [0.0, 0.1] }
EOF
total=$((runs + 1))  # header and rows
"$supercav" sweep "$work/long.toml" --out "$work/reference" 2>/dev/null || fail "uninterrupted long sweep failed"

for signal in KILL INT; do
  out="$work/killed_$signal"
  # Job control, because a non-interactive shell starts background jobs with
  # SIGINT ignored; a Ctrl-C in a terminal reaches the process.
  set -m
  "$supercav" sweep "$work/long.toml" --jobs 2 --out "$out" 2>/dev/null &
  pid=$!
  set +m
  # Wait until a few chunks are on disk, then kill the process mid-sweep.
  for _ in $(seq 1 1000); do
    [ -f "$out/results.csv" ] && [ "$(wc -l <"$out/results.csv")" -gt 300 ] && break
    sleep 0.01
  done
  if ! kill -s "$signal" "$pid" 2>/dev/null; then
    fail "the sweep finished before it could be killed with SIG$signal"
    continue
  fi
  wait "$pid" 2>/dev/null
  kept=$(wc -l <"$out/results.csv")
  echo "SIG$signal stopped the sweep with $((kept - 1)) of $((total - 1)) rows on disk"
  [ "$kept" -lt "$total" ] || fail "SIG$signal: the killed sweep had already written every row"
  [ -f "$out/summary.json" ] && fail "SIG$signal: a killed sweep should not have a summary"
  "$supercav" sweep "$work/long.toml" --jobs 2 --out "$out" --resume 2>/dev/null || fail "SIG$signal: --resume failed"
  cmp -s "$work/reference/results.csv" "$out/results.csv" ||
    fail "SIG$signal: resumed results.csv differs from an uninterrupted sweep (kept $kept lines)"
  cmp -s "$work/reference/summary.json" "$out/summary.json" || fail "SIG$signal: resumed summary.json differs"
done

# --- boundary --------------------------------------------------------------------
json=$("$supercav" boundary --set simulation.duration=1 --key actuator.bandwidth --from 40 --to 200 --tol 5 \
  --max-z-error 0.01 --json) || fail "boundary --json failed"
/usr/bin/python3 -c '
import json, sys
d = json.loads(sys.argv[1])
assert d["key"] == "actuator.bandwidth", d["key"]
stable, unstable = d["bracket"]
assert abs(stable - unstable) <= 5 and min(stable, unstable) <= d["boundary"] <= max(stable, unstable)
values = {e["value"]: e["stable"] for e in d["evaluations"]}
assert values[stable] and not values[unstable], values
assert all("max_abs_z_error" in m for e in d["evaluations"] for m in e["metrics"])
' "$json" || fail "boundary --json output is not as documented"

# --- bad input: exit 2, one line, nothing written ----------------------------------
expect_bad_input() {
  local name=$1
  shift
  local err="$work/$name.err"
  "$@" >/dev/null 2>"$err"
  local rc=$?
  [ "$rc" -eq 2 ] || fail "$name: expected exit 2, got $rc"
  [ "$(wc -l <"$err")" -eq 1 ] || fail "$name: expected one line on stderr, got: $(cat "$err")"
  grep -q "^supercav: error: " "$err" || fail "$name: message does not start with 'supercav: error: '"
  [ -e "$work/out_$name" ] && fail "$name: an output folder was written"
  return 0
}
bad_sweep() {
  local name=$1 text=$2
  printf '%s\n' "$text" >"$work/$name.toml"
  expect_bad_input "$name" "$supercav" sweep "$work/$name.toml" --out "$work/out_$name"
  grep -q "$name.toml: " "$work/$name.err" || fail "$name: message does not name the file: $(cat "$work/$name.err")"
}
bad_sweep unknown_key $'[grid]\n"actuator.bandwidth" = [100]\n[plot]\nx = 1'
bad_sweep empty_axis $'[grid]\n"actuator.bandwidth" = []'
bad_sweep count_zero $'[grid]\n"actuator.bandwidth" = { from = 100, to = 200, count = 0 }'
bad_sweep no_such_key $'[grid]\n"actuator.bandwith" = [100, 200]'
bad_sweep bad_toml $'[grid\n"actuator.bandwidth" = [100]'
expect_bad_input missing_file "$supercav" sweep "$work/does_not_exist.toml" --out "$work/out_missing_file"
expect_bad_input bad_set "$supercav" sweep "$work/small.toml" --set actuator.bandwidth=300 --out "$work/out_bad_set"
expect_bad_input no_bracket "$supercav" boundary --set simulation.duration=0.5 --key controller.delay_error \
  --from 0 --to 0.5
grep -q "do not bracket a boundary" "$work/no_bracket.err" || fail "no_bracket: $(cat "$work/no_bracket.err")"
expect_bad_input fraction_without_seeds "$supercav" boundary --key actuator.bandwidth --from 40 --to 200 \
  --stable-fraction 0.5
expect_bad_input jobs_without_seeds "$supercav" boundary --key actuator.bandwidth --from 40 --to 200 --jobs 2
grep -qxF "supercav: error: --jobs requires --seeds" "$work/jobs_without_seeds.err" ||
  fail "jobs_without_seeds: $(cat "$work/jobs_without_seeds.err")"
expect_bad_input force_without_bode "$supercav" analyze --force
grep -qxF "supercav: error: --force requires --bode" "$work/force_without_bode.err" ||
  fail "force_without_bode: $(cat "$work/force_without_bode.err")"
expect_bad_input boundary_unknown_key "$supercav" boundary --key actuator.speed --from 1 --to 2
expect_bad_input boundary_misspelt_key "$supercav" boundary --key actuator.bandwith --from 40 --to 200
grep -qxF "supercav: error: --key: actuator.bandwith: not a scenario key; did you mean actuator.bandwidth?" \
  "$work/boundary_misspelt_key.err" || fail "boundary_misspelt_key: $(cat "$work/boundary_misspelt_key.err")"
expect_bad_input boundary_set_searched_key "$supercav" boundary --key actuator.bandwidth --from 40 --to 200 \
  --set actuator.bandwidth=100
grep -qxF "supercav: error: --set: actuator.bandwidth: is searched by --key; it cannot also be set" \
  "$work/boundary_set_searched_key.err" || fail "boundary_set_searched_key: $(cat "$work/boundary_set_searched_key.err")"

if [ "$failures" -ne 0 ]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "all studies CLI checks passed"

#!/usr/bin/env bash
# Adversarial input through the command line, each with the exact command that
# once lost data, crashed or misled (docs/robustness.md): exit 2, one line naming
# the source, key and reason, and nothing written or removed.
# Usage: robustness_cli_test.sh path/to/supercav source/dir
set -u
supercav=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# expect_refusal NAME EXPECTED_STDERR COMMAND...: exit 2 and one line containing EXPECTED.
expect_refusal() {
  local name=$1 expected=$2
  shift 2
  "$@" >/dev/null 2>"$work/err"
  local rc=$?
  [ "$rc" -eq 2 ] || fail "$name: expected exit 2, got $rc: $(head -c 300 "$work/err")"
  [ "$(wc -l <"$work/err")" -eq 1 ] || fail "$name: expected one line on stderr, got: $(head -c 300 "$work/err")"
  grep -qF -- "$expected" "$work/err" || fail "$name: expected '$expected', got: $(head -c 300 "$work/err")"
}
short=(--set simulation.duration=0.05)

# --- 1. no data loss: only supercav's own run folders are replaced -------------------
mkdir d
echo x >d/thesis.tex
expect_refusal "user folder" "--out: d: is not empty and is not a supercav output folder" \
  "$supercav" simulate "${short[@]}" --out d
expect_refusal "user folder with --force" "is not a supercav output folder" \
  "$supercav" simulate "${short[@]}" --out d --force
[ "$(cat d/thesis.tex)" = x ] || fail "thesis.tex was touched"
echo notes >notes.txt
expect_refusal "file at --out" "--out: notes.txt: exists and is not a folder" \
  "$supercav" simulate "${short[@]}" --out notes.txt --force
[ "$(cat notes.txt)" = notes ] || fail "notes.txt was replaced"
ln -s d link
expect_refusal "symlink at --out" "--out: link: is a symbolic link" "$supercav" simulate "${short[@]}" --out link --force
[ -L link ] || fail "the symbolic link was replaced"
expect_refusal "device at --out" "--out: /dev/null: exists and is not a folder" \
  "$supercav" simulate "${short[@]}" --out /dev/null --force
[ -c /dev/null ] || fail "/dev/null is no longer a device"
# A report that cannot reach stdout is an error, though it is short enough to sit in a buffer.
if [ -c /dev/full ]; then
  "$supercav" simulate "${short[@]}" --out full_stdout >/dev/full 2>err.txt
  rc=$?
  [ "$rc" -eq 1 ] && grep -qF "supercav: error: stdout: write failed: No space left on device" err.txt ||
    fail "simulate >/dev/full: expected exit 1 naming stdout, got $rc: $(cat err.txt)"
fi
# A place nothing can be written to is refused as --out (before the run where the system says so).
expect_refusal "unwritable --out" "--out: /proc/supercav_run: cannot be written: /proc: " \
  "$supercav" simulate "${short[@]}" --out /proc/supercav_run
expect_refusal "unwritable sweep --out" "--out: /proc/supercav_sweep: cannot be " \
  "$supercav" sweep "$source_dir/studies/actuator_bandwidth.toml" --out /proc/supercav_sweep
# Before the analysis, which takes a second or two, not after it (access() passes for root).
expect_refusal "unwritable --bode" "--bode: /proc/supercav_bode.csv: cannot be written: " \
  "$supercav" analyze --no-planing-chart --bode /proc/supercav_bode.csv
grep -q 'tmp-' "$work/err" && fail "unwritable --bode: refused only when the staging file was written"
if [ "$(id -u)" -ne 0 ] && mkdir locked_parent && chmod 555 locked_parent; then
  expect_refusal "read-only parent" "--out: locked_parent/x: cannot be written: locked_parent: Permission denied" \
    "$supercav" simulate --set simulation.duration=3000 --out locked_parent/x
  chmod 755 locked_parent
fi
expect_refusal "sweep into a user folder" "--out: d: is not empty and is not a supercav output folder" \
  "$supercav" sweep "$source_dir/studies/actuator_bandwidth.toml" --out d
ls -A d | grep -qvx thesis.tex && fail "the sweep wrote into d"

# An earlier run folder needs --force (and a second plain run is refused, not overwritten).
"$supercav" simulate "${short[@]}" --out run >/dev/null 2>&1 || fail "first run failed"
before=$(cat run/metrics.json)
expect_refusal "earlier run" "--out: run: holds an earlier run; pass --force to replace it" \
  "$supercav" simulate --set simulation.duration=0.06 --out run
[ "$(cat run/metrics.json)" = "$before" ] || fail "the earlier run changed without --force"
"$supercav" simulate --set simulation.duration=0.06 --out run --force >/dev/null 2>&1 || fail "--force failed"
[ "$(cat run/metrics.json)" != "$before" ] || fail "--force did not replace the run"
ls -A | grep -q tmp && fail "a temporary folder was left behind"
# The staging folder a killed simulate left beside its target is removed by the next run of
# that folder, and so is one whose marker is empty (its machine lost power before the marker
# reached the disk); one that holds another file, one without a marker (a run between mkdir and
# lock), or one that a run still holds locked (on another host, say), is kept.
for leftover in .run.tmp-11 .run.tmp-12 .run.tmp-13 .run.tmp-14 .run.tmp-15; do
  mkdir "$leftover"
  printf 'supercav run folder (supercav simulate)\n' >"$leftover/.supercav"
  echo "t,z" >"$leftover/trajectory.csv"
done
: >.run.tmp-14/.supercav
rm .run.tmp-15/.supercav
echo mine >.run.tmp-12/notes.txt
flock .run.tmp-13 sleep 3 &
holder=$!
for _ in $(seq 1 150); do flock -n .run.tmp-13 true || break; sleep 0.02; done
"$supercav" simulate "${short[@]}" --out run --force >/dev/null 2>&1 || fail "the run after a killed one failed"
[ -e .run.tmp-11 ] && fail "the killed run's staging folder was left"
[ -f .run.tmp-12/notes.txt ] || fail "a staging folder with a file supercav did not write was removed"
[ -f .run.tmp-13/trajectory.csv ] || fail "a staging folder that a run holds was removed"
[ -e .run.tmp-14 ] && fail "the staging folder with an empty marker was left"
[ -f .run.tmp-15/trajectory.csv ] || fail "a staging folder without a marker was removed"
wait "$holder"
rm -r .run.tmp-12 .run.tmp-13 .run.tmp-15
# A run folder the user has added files to is not replaced, even with --force.
echo mine >run/notes.md
expect_refusal "run folder with a user's file" "holds files that do not belong in it (notes.md)" \
  "$supercav" simulate "${short[@]}" --out run --force
[ -f run/notes.md ] || fail "the user's file in a run folder was removed"

# --- 2. deep nesting: refused before the parser, for files, sweeps and --set ---------------
python3 -c "print('a'+'.a'*50000+' = 1')" >deep.toml
expect_refusal "deep scenario" "deep.toml: line 1: nested more than 32 levels deep" "$supercav" simulate deep.toml
expect_refusal "deep sweep" "deep.toml: line 1: nested more than 32 levels deep" "$supercav" sweep deep.toml --out deep_out
python3 -c "print('[grid]\n' + 'b = ' + '['*50000 + ']'*50000)" >deep_arrays.toml
expect_refusal "deep arrays" "deep_arrays.toml: line 2: nested more than 32 levels deep" \
  "$supercav" sweep deep_arrays.toml --out deep_out
expect_refusal "deep --set" "--set: vehicle.m: '{" \
  "$supercav" simulate --set "vehicle.m={$(python3 -c "print('a'+'.a'*50000)")=1}"
[ -e deep_out ] && fail "a refused sweep left a folder"

# --- 3. regular files only --------------------------------------------------------------
expect_refusal "folder as scenario" "/tmp: file: is a folder, not a TOML file" "$supercav" simulate /tmp
expect_refusal "device as scenario" "/dev/zero: file: is not a regular file" timeout 10 "$supercav" simulate /dev/zero
expect_refusal "device as sweep" "/dev/zero: file: is not a regular file" timeout 10 "$supercav" sweep /dev/zero
head -c 2000000 /dev/zero | tr '\0' '#' >huge.toml
expect_refusal "huge scenario" "huge.toml: file: is larger than 1048576 bytes" "$supercav" simulate huge.toml

# --- 4. exit 2 with a clear message ------------------------------------------------------
expect_refusal "--seeds -1" "--seeds: must be a whole number from 1 to 1000000, got '-1'" \
  "$supercav" boundary --key actuator.bandwidth --from 40 --to 200 --seeds -1
expect_refusal "--seeds huge" "--seeds: must be a whole number from 1 to 1000000, got '99999999999'" \
  "$supercav" boundary --key actuator.bandwidth --from 40 --to 200 --seeds 99999999999
expect_refusal "--jobs -1" "--jobs: must be a whole number from 0 to 1024, got '-1'" \
  "$supercav" sweep "$source_dir/studies/actuator_bandwidth.toml" --jobs -1
expect_refusal "sweep --out ''" "--out: : must name a folder to create or replace" \
  "$supercav" sweep "$source_dir/studies/actuator_bandwidth.toml" --out ""
expect_refusal "sweep --out ." "--out: .: must name a folder to create or replace" \
  "$supercav" sweep "$source_dir/studies/actuator_bandwidth.toml" --out .
# Subnormal metrics read back exactly: the sweep finishes with a summary, and so does --resume.
cat >subnormal.toml <<'EOF'
[set]
"simulation.duration" = 0.05
"maneuver.amplitude" = 0.0
"cavity.noise.amplitude" = 0.0
[grid]
"vehicle.g" = [1e-300]
EOF
"$supercav" sweep subnormal.toml --out subnormal 2>err.txt || fail "subnormal sweep: $(cat err.txt)"
[ -s subnormal/summary.json ] || fail "subnormal sweep wrote no summary"
"$supercav" sweep subnormal.toml --out subnormal --resume 2>err.txt || fail "subnormal --resume: $(cat err.txt)"

# --- 5. messages that blame the right thing -------------------------------------------------
expect_refusal "inline table" "--set: vehicle.m: expected a number, boolean or name, got a table" \
  "$supercav" simulate --set 'vehicle.m={ value = 2 }'
printf '[vehicle]\nm = [2]\n' >array.toml
expect_refusal "array" "array.toml: vehicle.m: expected a number, boolean or name, got an array" "$supercav" simulate array.toml
# Values far out of range: the key that causes the problem is named, not a bystander.
expect_refusal "huge mass" "--set: vehicle.m: 1e+308 makes the vehicle's linear model not finite" \
  "$supercav" simulate --set vehicle.m=1e308
expect_refusal "huge mass, analysed" "--set: vehicle.m: 1e+308 makes the vehicle's linear model not finite" \
  "$supercav" analyze --set vehicle.m=1e308
expect_refusal "fins without effect" "--set: vehicle.n: 1e-12 makes the decoupling matrix M^-1 B_wq singular" \
  "$supercav" simulate --set vehicle.n=1e-12
expect_refusal "a bracket end with a unit" \
  "--from: actuator.bandwidth: '40Hz' is not a number, boolean or name: give the number alone, in rad/s (40Hz would be 251.3)" \
  "$supercav" boundary --key actuator.bandwidth --from 40Hz --to 400
expect_refusal "a bracket end that is a word" '--to: actuator.bandwidth: expected a number, got "fast"' \
  "$supercav" boundary --key actuator.bandwidth --from 40 --to fast
printf 'name = "fins"\n[vehicle]\nn = 1e-12\n' >fins.toml
expect_refusal "fins without effect, from a named file" "fins.toml: vehicle.n: 1e-12 makes the decoupling matrix" \
  "$supercav" simulate fins.toml --out fins_out
[ ! -e fins_out ] || fail "the refused run left fins_out"
# A sweep is refused before its folder exists, so the corrected file can run in it.
printf '[grid]\n"vehicle.n" = [0.5, 1e-12]\n' >fins_sweep.toml
expect_refusal "fins without effect in a sweep" \
  "fins_sweep.toml: vehicle.n: 1e-12 makes the decoupling matrix M^-1 B_wq singular, so the inversion controller is undefined (run 1: vehicle.n = 1e-12)" \
  "$supercav" sweep fins_sweep.toml --out fins_sweep_out
[ ! -e fins_sweep_out ] || fail "the refused sweep left fins_sweep_out"
printf '[grid]\n"controller.delay_error" = [0.0, 0.1]\n' >delay_sweep.toml
expect_refusal "fins without effect set for a sweep" \
  "--set: vehicle.n: 1e-12 makes the decoupling matrix M^-1 B_wq singular, so the inversion controller is undefined (run 0: controller.delay_error = 0)" \
  "$supercav" sweep delay_sweep.toml --set vehicle.n=1e-12 --out fins_sweep_out
[ ! -e fins_sweep_out ] || fail "the refused sweep left fins_sweep_out"
expect_refusal "tiny speed" "--set: vehicle.V: conflicts with simulation.dt: gives inf steps of the cavity delay" \
  "$supercav" simulate --set vehicle.V=1e-308

# --- 6. nothing accepted silently ---------------------------------------------------------
printf '[grid]\n"actuator.bandwidth" = {}\n' >empty_inline.toml
expect_refusal "empty inline table in a grid" "empty_inline.toml: actuator.bandwidth: a range needs from, to and count" \
  "$supercav" sweep empty_inline.toml --out o6
printf '[grid]\n"actuator.bandwidth" = [100]\nactuator.bandwidth = [200]\n' >quoted_dotted.toml
expect_refusal "quoted and dotted axis" "quoted_dotted.toml: actuator.bandwidth: is given twice" \
  "$supercav" sweep quoted_dotted.toml --out o6
printf '"vehicle.m" = 2.0\n[vehicle]\nm = 3.0\n' >quoted_dotted_scenario.toml
expect_refusal "quoted and dotted scenario key" "quoted_dotted_scenario.toml: vehicle.m: is given twice" \
  "$supercav" simulate quoted_dotted_scenario.toml
printf '[grid]\n"actuator.bandwidth" = [10, 10, 10.0]\n' >repeated.toml
expect_refusal "repeated grid value" "repeated.toml: actuator.bandwidth: the value 10 appears twice in [grid]" \
  "$supercav" sweep repeated.toml --out o6
expect_refusal "newline inside --set" "--set: vehicle.m: the value must be one line (it holds a line break)" \
  "$supercav" simulate --set $'vehicle.m=2\nvehicle.V=3'
[ -e o6 ] && fail "a refused sweep left a folder"
# One value per --set: the file after it is the scenario, not a second value.
"$supercav" simulate --set simulation.duration=0.05 "$source_dir/scenarios/amplitude_15.toml" --out x6 >out.txt 2>&1 ||
  fail "--set before FILE: $(cat out.txt)"
grep -q "^amplitude_15: " out.txt || fail "--set before FILE did not read the file: $(cat out.txt)"

# --- 7. one sweep per folder at a time -----------------------------------------------------
cat >long.toml <<'EOF'
[set]
"simulation.duration" = 0.05
[monte_carlo]
runs = 200000
"cavity.noise.seed" = "per-run"
EOF
set -m
"$supercav" sweep long.toml --jobs 1 --out locked 2>/dev/null &
holder=$!
set +m
for _ in $(seq 1 500); do [ -s locked/results.csv ] && break; sleep 0.02; done
expect_refusal "second sweep" "--out: locked: is in use by process $holder" "$supercav" sweep long.toml --out locked --resume
kill -INT "$holder" 2>/dev/null
wait "$holder" 2>/dev/null
# Ctrl-C says how to continue, with the export the interrupted sweep would have written.
# interrupt_sweep OUT [OPTIONS]: Ctrl-C once OUT has rows; its stderr in interrupt.err.
interrupt_sweep() {
  local out=$1
  shift
  set -m
  "$supercav" sweep long.toml --jobs 1 --out "$out" "$@" 2>interrupt.err &
  local pid=$!
  set +m
  for _ in $(seq 1 500); do [ -s "$out/results.csv" ] && break; sleep 0.02; done
  kill -INT "$pid"
  wait "$pid"
}
interrupt_sweep interrupted
grep -qxF "  supercav sweep long.toml --out interrupted --resume" interrupt.err ||
  fail "Ctrl-C did not print the --resume command: $(cat interrupt.err)"
interrupt_sweep interrupted_h5 --format hdf5 --trajectories
grep -qxF "  supercav sweep long.toml --out interrupted_h5 --format hdf5 --trajectories --resume" interrupt.err ||
  fail "Ctrl-C did not print the --resume command with the export: $(cat interrupt.err)"

# --- 8. a reachable assertion -----------------------------------------------------------------
expect_refusal "analyze a huge cavity" "analysis: cavity.Rc: the cavity gap of 1e+300 m is too wide to sample states" \
  "$supercav" analyze --set cavity.Rc=1e300

# tau / dt is checked before the delay history is sized (once a float-to-integer overflow).
expect_refusal "tiny dt" "--set: simulation.dt: gives 4e+300 steps over simulation.duration = 4 s" \
  "$supercav" simulate --set simulation.dt=1e-300
expect_refusal "tiny dt and duration" \
  "--set: simulation.dt: gives 2.4e+298 steps of the cavity delay tau = L/V = 0.024 s to remember; at most 1e+08" \
  "$supercav" simulate --set simulation.dt=1e-300 --set simulation.duration=1e-299
"$supercav" simulate "${short[@]}" --set controller.delay_error=-0.9999999999999999 --out near_zero_delay \
  >/dev/null 2>err.txt || fail "an assumed delay near zero: $(cat err.txt)"

# --- 9. input that toml++ 3.3 mishandles in builds with its assertions ---------------------
printf '[#\n' >hash_header.toml
expect_refusal "comment in a header" "hash_header.toml: line 1: a comment inside a table header" "$supercav" simulate hash_header.toml
printf '[vehicle]\nm = 2.0\n[\n[output]\n' >keyless_header.toml
expect_refusal "header without a key" "keyless_header.toml: line 3: a table header that does not start with a key" \
  "$supercav" simulate keyless_header.toml
for character in '¡' 'Ҙ' 'ж'; do
  printf '%s = 1\n' "$character" >unicode.toml
  expect_refusal "non-ASCII key $character" "unicode.toml: line 1: a non-ASCII character outside a string or comment" \
    "$supercav" simulate unicode.toml
done
printf '# Größe in a comment\n[vehicle]\nm = 2.0\n' >unicode_comment.toml
"$supercav" simulate unicode_comment.toml "${short[@]}" --out unicode_run >/dev/null 2>&1 || fail "non-ASCII in a comment is valid"

# --- 10. the memory a run reserves ------------------------------------------------------------
expect_refusal "huge record" "--set: simulation.duration: the run would reserve 6400033024 bytes (6400000256 for the \
trajectory record, 32768 for the delay histories), more than the limit of 2147483648 bytes (2 GiB)" \
  "$supercav" simulate --set simulation.duration=5000 --set output.decimate=1 --out big
expect_refusal "huge delay history" "--set: vehicle.V: conflicts with simulation.dt: the run would reserve 8590446848 bytes" \
  "$supercav" simulate --set vehicle.V=3.6e-4 --out big
expect_refusal "too many steps" "--set: simulation.duration: conflicts with simulation.dt: gives 1e+10 steps" \
  "$supercav" simulate --set simulation.duration=1e6 --out big
[ -e big ] && fail "a refused run left a folder"

if [ "$failures" -ne 0 ]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "all robustness CLI checks passed"

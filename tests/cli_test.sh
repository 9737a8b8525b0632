#!/usr/bin/env bash
# The supercav command line as a user meets it: outputs, exit codes, one-line
# errors that name file, key and reason, and nothing half-written on disk.
set -uo pipefail
: "${SUPERCAV:?path to the supercav binary}" "${SOURCE_DIR:?source tree}" "${BUILD_DIR:?build tree}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0
passes=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
no_temporaries() { ! ls -A "$work" | grep -q 'tmp'; }
# expect_bad_input NAME EXPECTED_STDERR ARGS...: exit 2, exactly that one line, no output folder.
expect_bad_input() {
  local name=$1 expected=$2; shift 2
  "$SUPERCAV" simulate "$@" --out "$work/bad" >/dev/null 2>"$work/err"
  local code=$?
  check "$name: exit 2 (got $code)" test "$code" -eq 2
  check "$name: one line on stderr" test "$(wc -l <"$work/err")" -eq 1
  check "$name: message '$(cat "$work/err")'" grep -qF -- "$expected" "$work/err"
  check "$name: nothing written" test ! -e "$work/bad"
  check "$name: no temporary left" no_temporaries
}

"$SUPERCAV" simulate --set simulation.duration=0.5 --out run >out.txt 2>err.txt
check "simulate exits 0" test $? -eq 0
for f in trajectory.csv metrics.json scenario.toml; do check "writes $f" test -s "run/$f"; done
check "no warning for a tracking run" test ! -s err.txt
check "a valid run says so" grep -q '"valid": true' run/metrics.json

# A run that "tracks" with the transom far outside the cavity is a result, with one warning.
"$SUPERCAV" simulate --set actuator.bandwidth=141 --out run141 >out141.txt 2>err141.txt
check "an invalid run exits 0" test $? -eq 0
check "an invalid run warns once" test "$(wc -l < err141.txt)" -eq 1
check "the warning names the check" grep -qE "leaves the model's validity envelope at t = [0-9.]+ s: .* exceeds " err141.txt
check "metrics.json says invalid" grep -q '"valid": false' run141/metrics.json
head -1 run/trajectory.csv | grep -qx 't,z,theta,w,q,delta_f,delta_c,delta_f_cmd,delta_c_cmd,z_ref,theta_ref,mode,immersion,offset,gap,planing_force'
check "trajectory header" test $? -eq 0

# The resolved scenario repeats the run exactly.
"$SUPERCAV" simulate run/scenario.toml --out again >/dev/null 2>&1
check "resolved scenario reruns" cmp -s run/trajectory.csv again/trajectory.csv
check "resolved scenario gives the same metrics" cmp -s run/metrics.json again/metrics.json
rm -rf again

# Default output folder is out/<scenario name>.
"$SUPERCAV" simulate "$SOURCE_DIR/scenarios/amplitude_15.toml" --set simulation.duration=0.1 >/dev/null 2>&1
check "default folder out/amplitude_15" test -s out/amplitude_15/metrics.json
rm -rf out

# A diverged run is a result: exit 0, a warning, and metrics that say so.
"$SUPERCAV" simulate --set actuator.bandwidth=20 --out diverged >out.txt 2>err.txt
check "diverged run exits 0" test $? -eq 0
check "diverged run's summary line says so first" grep -qE "^paper: diverged at t = [0-9.]+ s, max \|z - z_ref\|" out.txt
check "diverged run warns with the reason" grep -qE "warning: run 'paper' diverged at t = [0-9.]+ s: \|theta\| = [0-9.]+ rad exceeds 1 rad$" err.txt
check "diverged metrics" grep -q '"diverged": true' diverged/metrics.json
rm -rf diverged
# At a step of 1e-5 s the time of the stop needs five decimals in both lines.
"$SUPERCAV" simulate --set actuator.bandwidth=20 --set simulation.dt=1e-5 --out diverged >out.txt 2>err.txt
summary_time=$(sed -nE 's/^paper: diverged at t = ([0-9.e-]+) s,.*/\1/p' out.txt)
warning_time=$(sed -nE "s/.*run 'paper' diverged at t = ([0-9.e-]+) s:.*/\1/p" err.txt)
check "summary line and warning give the same time" test -n "$summary_time" -a "$summary_time" = "$warning_time"
rm -rf diverged

expect_bad_input "missing file" "no/such.toml: file: cannot be opened for reading" no/such.toml
expect_bad_input "two overrides after one --set" \
  "supercav: error: controller.delay_error=0.1: file: no such file; an override needs a --set of its own: --set controller.delay_error=0.1" \
  --set simulation.duration=0.1 controller.delay_error=0.1
expect_bad_input "a missing file with = in its name" "a=b/c.toml: file: cannot be opened for reading" a=b/c.toml

# A file called "..toml" names no folder under out/: --out is asked for, and nothing is written.
mkdir -p dots && printf '[maneuver]\namplitude = 12.0\n' > dots/..toml
(cd dots && "$SUPERCAV" simulate ..toml >/dev/null 2>../err.txt)
check "..toml: exit 2" test $? -eq 2
check "..toml: asks for --out" grep -qxF "supercav: error: --out: out/.: the name '.' (from the file's name) is no folder name; pass --out" err.txt
check "..toml: nothing written" test ! -e dots/out

# A name longer than a folder name may be is refused as such, not as an unexaminable --out.
long_name=a$(printf 'é%.0s' $(seq 1 150))  # byte 24 is inside an é, which is left out whole
printf 'name = "%s"\n' "$long_name" > dots/long.toml
(cd dots && "$SUPERCAV" simulate long.toml >/dev/null 2>../err.txt)
check "long name: exit 2" test $? -eq 2
check "long name: says why" grep -qxF "supercav: error: --out: out/: the name 'aééééééééééé...' is 301 bytes, longer than this folder's name may be (239); pass --out or a shorter name" err.txt
check "long name: nothing written" test ! -e dots/out
# The longest name that fits beside its staging folder is written; one byte more is refused.
printf 'name = "%s"\n' "$(printf 'a%.0s' $(seq 1 239))" > dots/longest.toml
(cd dots && "$SUPERCAV" simulate longest.toml --set simulation.duration=0.01 >/dev/null 2>../err.txt)
check "239-byte name: written" test -f "dots/out/$(printf 'a%.0s' $(seq 1 239))/metrics.json"
rm -rf dots/out
"$SUPERCAV" simulate --set simulation.duration=0.01 --out "dots/$(printf 'b%.0s' $(seq 1 240))" >/dev/null 2>err.txt
check "240-byte --out: exit 2" test $? -eq 2
check "240-byte --out: says why" grep -qF "its name is 240 bytes; a run folder's may have at most 239" err.txt
# A file's name of bytes that are no UTF-8 characters: its first bytes shown as U+FFFD, nothing read out of bounds.
bytes_name="$(printf '\200%.0s' $(seq 1 240)).toml"
printf '[maneuver]\namplitude = 12.0\n' > "dots/$bytes_name"
(cd dots && "$SUPERCAV" simulate "$bytes_name" >/dev/null 2>../err.txt)
check "non-UTF-8 long name: exit 2" test $? -eq 2
check "non-UTF-8 long name: shown as U+FFFD" grep -qF "the name '$(printf '\357\277\275%.0s' $(seq 1 8))...' is 240 bytes" err.txt

# A misspelt or missing command is named, with the commands there are.
"$SUPERCAV" simlate >/dev/null 2>err.txt
check "misspelt command: exit 2" test $? -eq 2
check "misspelt command: suggestion" grep -qxF "supercav: error: simlate: unknown command; did you mean simulate? (commands: simulate, analyze, sweep, boundary, keys; supercav --help)" err.txt
"$SUPERCAV" >/dev/null 2>err.txt
check "no command: exit 2" test $? -eq 2
check "no command: the commands" grep -qF "supercav: error: a command is required (commands: simulate," err.txt
printf '[vehicle]\nV = = 3\n' > bad.toml
expect_bad_input "malformed TOML" "bad.toml: line 2:" bad.toml
printf '[vehicle]\nspeed = 3\n' > bad.toml
expect_bad_input "unknown key in file" "bad.toml: vehicle.speed: unknown key" bad.toml
expect_bad_input "unknown key in --set" "--set: maneuver.height: unknown key" --set maneuver.height=3
expect_bad_input "--set without =" "--set: vehicle.V: expected key.path=value" --set vehicle.V
expect_bad_input "wrong type" "--set: vehicle.V: expected a number, got true" --set vehicle.V=true
expect_bad_input "nan" "--set: vehicle.L: must be finite, got nan" --set vehicle.L=nan
expect_bad_input "negative speed" "--set: vehicle.V: must be > 0, got -75" --set vehicle.V=-75
expect_bad_input "cavity too narrow" "--set: cavity.Rc: Rc = 0.05 m must exceed the body radius R = 0.0508 m" --set cavity.Rc=0.05
expect_bad_input "dt beyond tau" "--set: simulation.dt: must not exceed the cavity delay" --set simulation.dt=0.05
expect_bad_input "bandwidth" "--set: actuator.bandwidth: must be > 0, got 0" --set actuator.bandwidth=0
expect_bad_input "combined check names the key set" "--set: vehicle.V: conflicts with simulation.dt: must not exceed the cavity delay" --set vehicle.V=1e8
expect_bad_input "profile out of range" "--set: vehicle.sigma: conflicts with cavity.Rc: the cavity profile does not reach the transom" --set vehicle.sigma=0.3
expect_bad_input "too many steps" "--set: simulation.dt: gives 4e+09 steps" --set simulation.dt=1e-9
expect_bad_input "sample time" "--set: controller.sample_time: must be a positive multiple of simulation.dt" --set controller.sample_time=1.5e-4
expect_bad_input "receding horizon shorter than a step" "--set: controller.receding_horizon.horizon: must be at least one prediction step (0.003 s), got 0.001" --set controller.type=receding_horizon --set controller.receding_horizon.horizon=0.001
expect_bad_input "receding horizon immersion limit" "--set: controller.receding_horizon.immersion_limit: must be > 0, got 0" --set controller.type=receding_horizon --set controller.receding_horizon.immersion_limit=0

# What a new user meets (the commands of the newcomer issue, exactly).
printf '[cavity.noise]\namplitude = 0.2\n' > s.toml
"$SUPERCAV" simulate s.toml --out own >out.txt 2>&1
check "a one-key file starts from the paper scenario" grep -qF "planing 28.6 % of the time" out.txt
check "a run that tracks does not say diverged" bash -c '! grep -q diverged out.txt'
check "a one-key file changes one key" test "$(grep -c . own/scenario.toml)" -gt 30
printf 'base = "defaults"\n[cavity.noise]\namplitude = 0.2\n' > d.toml
"$SUPERCAV" simulate d.toml --out defaults >out.txt 2>&1
check "base = defaults starts from the model defaults" grep -qF "planing 0.0 % of the time" out.txt
printf 'base = "s.toml"\n[maneuver]\namplitude = 10.0\n' > chained.toml
"$SUPERCAV" simulate chained.toml --out chained >/dev/null 2>&1
check "base = a file, relative to the file" grep -qx 'amplitude = 0.2 *# wall-noise amplitude' chained/scenario.toml
printf 'base = "loop.toml"\n' > loop.toml
expect_bad_input "a base naming itself" "loop.toml: base: more than 16 bases in a chain" loop.toml
printf 'base = 3\n' > bad.toml
expect_bad_input "base of the wrong type" 'bad.toml: base: expected "paper", "defaults" or a scenario file name' bad.toml
rm -rf own defaults chained
check "units are comments in scenario.toml" grep -qx 'bandwidth = 200.0 *# rad/s, actuator bandwidth' run/scenario.toml
expect_bad_input "degrees for radians" \
  "--set: actuator.max_deflection: 20 rad is 1146 degrees; angles are in radians and at most pi/2 = 1.571 here. If you meant 20 degrees, write 0.3491" \
  --set actuator.max_deflection=20
"$SUPERCAV" simulate --set actuator.bandwidth=30 --set simulation.duration=0.1 --out hz >/dev/null 2>err.txt
check "hertz for rad/s warns" grep -qF "supercav: warning: actuator.bandwidth: 30 rad/s (4.77 Hz) is far slower than the tracking poles (slowest 200 rad/s) and will likely lose the vehicle; the unit is rad/s, not Hz: 30 Hz would be 188.5" err.txt
rm -rf hz
"$SUPERCAV" simulate --set controller.receding_horizon.horizon=0.2 --set simulation.duration=0.1 --out unread >/dev/null 2>err.txt
check "a setting of another controller type warns" grep -qxF 'supercav: warning: controller.receding_horizon.horizon: has no effect: only controller.type = "receding_horizon" reads it' err.txt
printf '[set]\n"simulation.duration" = 0.02\n[grid]\n"controller.gains.k110" = [40000.0, 50000.0]\n"controller.type" = ["receding_horizon"]\n' > unread.toml
"$SUPERCAV" sweep unread.toml --out unread_sweep >/dev/null 2>err.txt
check "a swept key no run reads warns" grep -qxF 'supercav: warning: controller.gains.k110: has no effect: only controller.type = "feedback_linearizing" reads it' err.txt
"$SUPERCAV" boundary --key controller.receding_horizon.horizon --from 0.1 --to 0.2 --set simulation.duration=0.02 >/dev/null 2>err.txt || true
check "a searched key the controller does not read warns" grep -qxF 'supercav: warning: controller.receding_horizon.horizon: has no effect: only controller.type = "receding_horizon" reads it' err.txt
"$SUPERCAV" boundary --key discrete.T --from 0.001 --to 0.1 --set simulation.duration=0.02 >/dev/null 2>err.txt || true
check "a searched key only analyze reads warns" grep -qxF 'supercav: warning: discrete.T: has no effect on a run: only supercav analyze reads it' err.txt
"$SUPERCAV" boundary --key actuator.bandwidth --from 40 --to 400 --set actuator.fin.bandwidth=300 --set actuator.cavitator.bandwidth=300 --set simulation.duration=0.02 >/dev/null 2>err.txt || true
check "a shared actuator key both channels set for themselves warns" grep -qxF 'supercav: warning: actuator.bandwidth: has no effect: actuator.fin.bandwidth and actuator.cavitator.bandwidth are both set' err.txt
"$SUPERCAV" boundary --key actuator.bandwidth --from 40 --to 400 --set actuator.fin.bandwidth=300 --set simulation.duration=0.02 >/dev/null 2>err.txt || true
check "a shared actuator key one channel reads does not warn" test "$(grep -c 'has no effect' err.txt)" -eq 0
check "the search over the shared key ran" grep -qF "both stable" err.txt
"$SUPERCAV" simulate --set analysis.bandwidth_from=10 --set simulation.duration=0.02 --out unread >/dev/null 2>err.txt
check "a set key only analyze reads warns" grep -qxF 'supercav: warning: analysis.bandwidth_from: has no effect on a run: only supercav analyze reads it' err.txt
rm -rf unread
"$SUPERCAV" boundary --key actuator.bandwidth --from 40 --to 400 --seeds 2 --set cavity.noise.amplitude=0 --set simulation.duration=0.02 >/dev/null 2>err.txt || true
check "seeds without noise warn" grep -qxF "supercav: warning: cavity.noise.amplitude = 0, so noise seeds change nothing: --seeds 2 repeats each value's run 2 times" err.txt
"$SUPERCAV" boundary "$SOURCE_DIR/scenarios/no_noise.toml" --key cavity.noise.amplitude --from 0 --to 0.2 --seeds 2 --set simulation.duration=0.02 >/dev/null 2>err.txt || true
check "seeds over a searched noise amplitude do not warn" test "$(grep -c 'noise seeds change nothing' err.txt)" -eq 0
check "the search over the noise amplitude ran" grep -qF "both stable" err.txt
"$SUPERCAV" analyze --set controller.type=receding_horizon --set controller.gains.k110=1e5 >/dev/null 2>err.txt
check "analyze reads the gains under any type: no warning" test ! -s err.txt
"$SUPERCAV" analyze --no-planing-chart --set maneuver.amplitude=30 --set controller.gains.k110=50000 >/dev/null 2>err.txt
check "an override analyze does not read warns" grep -qxF 'supercav: warning: maneuver.amplitude: has no effect on the analysis: only a run reads it' err.txt
check "an override analyze reads does not warn" test "$(grep -c 'has no effect' err.txt)" -eq 1
"$SUPERCAV" analyze --no-planing-chart --set controller.sample_time=2e-4 --set simulation.dt=1e-4 >/dev/null 2>err.txt
check "the step under a sample time warns in analyze" grep -qxF 'supercav: warning: simulation.dt: has no effect on the analysis: the controller samples at controller.sample_time, and only a run reads the step' err.txt
"$SUPERCAV" analyze --no-planing-chart --set simulation.dt=2e-4 "$SOURCE_DIR/scenarios/paper.toml" >/dev/null 2>err.txt
check "the step as the sample time and a file's run settings do not warn in analyze" test ! -s err.txt
printf '[set]\n"simulation.duration" = 0.002\n[grid]\n"output.decimate" = [1, 10]\n' > decimate.toml
"$SUPERCAV" sweep decimate.toml --out decimate_sweep >/dev/null 2>err.txt
check "a swept decimation without trajectories warns" grep -qF 'supercav: warning: output.decimate: swept, but it thins only trajectories' err.txt
"$SUPERCAV" sweep decimate.toml --out decimate_h5 --format hdf5 --trajectories >/dev/null 2>err.txt
check "a swept decimation with trajectories does not warn" test "$(grep -c 'output.decimate' err.txt)" -eq 0
check "the sweep with trajectories ran" test -s decimate_h5/results.h5
rm -rf unread unread_sweep unread.toml decimate.toml decimate_sweep decimate_h5
expect_bad_input "did you mean, spelling" "--set: actuator.bandwith: unknown key; did you mean actuator.bandwidth?" --set actuator.bandwith=100
expect_bad_input "did you mean, section" "--set: noise.amplitude: unknown key; did you mean cavity.noise.amplitude?" --set noise.amplitude=0.2
expect_bad_input "sweep file given to simulate" \
  "actuator_bandwidth.toml: grid: [grid] belongs to a sweep file, not a scenario: run this file with \`supercav sweep\`" \
  "$SOURCE_DIR/studies/actuator_bandwidth.toml"
printf '[monte_carlo]\nruns = 2\n"cavity.noise.amplitude" = { gaussian = [0.1, 0.02] }\n' > gauss.toml
"$SUPERCAV" sweep gauss.toml --out gauss >/dev/null 2>err.txt
check "gaussian in a sweep: exit 2" test $? -eq 2
check "gaussian in a sweep: message" grep -qxF "supercav: error: gauss.toml: cavity.noise.amplitude: unknown 'gaussian' in [monte_carlo]: expected \"per-run\", { uniform = [low, high] } or { normal = [mean, standard_deviation] }" err.txt
check "supercav --version" test "$("$SUPERCAV" --version)" = "$(sed -n 's/^project(supercav VERSION \([0-9.]*\).*/\1/p' "$SOURCE_DIR/CMakeLists.txt")"
"$SUPERCAV" keys >keys.txt
check "keys lists every key with unit and default" grep -qE '^actuator\.bandwidth +real +rad/s +200 +bandwidth of the first-order' keys.txt
check "keys --json" test "$("$SUPERCAV" keys --json | /usr/bin/python3 -c 'import json,sys; k=json.load(sys.stdin); print(k[0]["key"], k[0]["unit"], k[0]["default"], k[0]["model_default"])')" = "vehicle.g m/s^2 9.81 9.81"

# A trailing slash names the same folder; the current folder is not an output folder.
"$SUPERCAV" simulate --set simulation.duration=0.01 --out "$work/slash/" >/dev/null 2>&1
check "--out with a trailing slash" test -s "$work/slash/metrics.json"
rm -rf "$work/slash"
(cd "$work" && mkdir here && cd here && "$SUPERCAV" simulate --set simulation.duration=0.01 --out . >/dev/null 2>"$work/err")
check "--out . exits 2" test $? -eq 2
check "--out . message" grep -qF -- "--out: .: must name a folder to create or replace" "$work/err"
rm -rf "$work/here"

# Bad input leaves an existing output folder as it was.
before=$(cat run/metrics.json)
"$SUPERCAV" simulate --set vehicle.V=0 --out run >/dev/null 2>&1
check "bad input keeps the old folder" test "$(cat run/metrics.json)" = "$before"

"$SUPERCAV" simulate --no-such-option >/dev/null 2>err.txt
check "unknown option exits 2" test $? -eq 2

# cmake --install puts the binary at PREFIX/bin/supercav.
cmake --install "$BUILD_DIR" --prefix "$work/install" >/dev/null
check "installed binary runs" "$work/install/bin/supercav" simulate --set simulation.duration=0.01 --out "$work/installed"
rm -rf "$work/installed"
if [ -d "$work/install/lib/python3/dist-packages/supercav" ]; then
  (cd / && PYTHONPATH="$work/install/lib/python3/dist-packages" /usr/bin/python3 -c 'import supercav; supercav.simulate(**{"simulation.duration": 0.01})')
  check "installed Python package imports and runs" test $? -eq 0
fi

echo "$passes passed, $failures failed"
test "$failures" -eq 0

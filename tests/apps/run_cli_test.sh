#!/usr/bin/env bash
# End-to-end checks of `vbic run`: a short mission succeeds with its outputs; a failing phase
# exits 1 with its status; bad scenario files exit 2 with a message naming the key and line; a
# run that fails never replaces an earlier run's outputs.
set -u
vbic="$1"; src="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }

quick="$src/tests/scenario/data/quick_half_cylinder.yaml"
"$vbic" run "$quick" --out "$work/run" --quiet --no-figures > "$work/out" 2>"$work/err"; rc=$?
check "a good mission exits 0" "[ $rc -eq 0 ]"
check "status ok in metrics.json" "grep -q '\"status\": \"ok\"' $work/run/metrics.json"
version=$("$vbic" --version | cut -d" " -f2)
check "metrics.json names the vbic that wrote it ($version)" "grep -qF '\"vbic_version\": \"$version\"' $work/run/metrics.json"
check "summary on stdout" "grep -q '^status: ok' $work/out"
for f in log.csv projected.csv map.ply trajectory_true.txt trajectory_estimated.txt figures/third_person.png; do
  check "writes $f" "[ -s $work/run/$f ]"
done
check "the map is readable by vbic project" \
  "\"$vbic\" project --cloud $work/run/map.ply --origin 0.8,0,1.5 --direction 1,0,0 --curve line:length=0.05 --samples 5 >/dev/null 2>&1"

# --record: the same run, and beside it every stream the robot read, in the ASL / EuRoC layout.
"$vbic" run "$quick" --out "$work/rec_run" --record "$work/rec" --quiet --no-figures > /dev/null 2>&1; rc=$?
check "a recorded mission exits 0" "[ $rc -eq 0 ]"
check "recording changes nothing in the run" "cmp -s $work/run/log.csv $work/rec_run/log.csv && cmp -s $work/run/map.ply $work/rec_run/map.ply"
for f in mav0/cam0/data.csv mav0/cam1/data.csv mav0/cam0/sensor.yaml mav0/cam1/sensor.yaml mav0/imu0/sensor.yaml \
         mav0/mocap0/data.csv mav0/wrench0/data.csv mav0/rotors0/data.csv mav0/state_groundtruth_estimate0/data.csv mav0/plant.yaml; do
  check "records $f" "[ -s $work/rec/$f ]"
done
frames=$(grep -o '"camera_frames": [0-9]*' "$work/run/metrics.json" | grep -o '[0-9]*$')
check "one image pair per camera frame ($frames)" "[ \$((\$(wc -l < $work/rec/mav0/cam0/data.csv) - 1)) -eq $frames ] && [ \$(ls $work/rec/mav0/cam1/data | wc -l) -eq $frames ]"
check "a rotor command and a truth row per control tick" \
  "[ \$(wc -l < $work/rec/mav0/rotors0/data.csv) -eq \$(wc -l < $work/run/log.csv) ] && [ \$(wc -l < $work/rec/mav0/state_groundtruth_estimate0/data.csv) -eq \$(wc -l < $work/run/log.csv) ]"
"$vbic" map --dataset "$work/rec" --format euroc --out "$work/rec_map" --quiet > /dev/null 2>"$work/err"; rc=$?
check "vbic map reads the recording with its own sensor.yaml calibration" "[ $rc -eq 0 ] && [ -s $work/rec_map/trajectory.txt ]"
"$vbic" run "$quick" --out "$work/rec_run2" --record "$work/rec" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--record over an existing recording: refused, exit 2" "[ $rc -eq 2 ] && grep -q 'never written over' $work/err"
check "--record over an existing recording: left alone, nothing run" "[ -s $work/rec/mav0/plant.yaml ] && [ ! -e $work/rec_run2 ]"

# A feature-poor target: the scan cannot map it, the run stops with its status and exit 1.
sed -e "s|../../../data/targets/half_cylinder/half_cylinder.obj|$src/data/targets/board_featureless/board_featureless.obj|" \
    -e 's|rpy_deg: \[90, 0, -90\]|rpy_deg: [0, -90, 0]|' "$quick" > "$work/featureless.yaml"
"$vbic" run "$work/featureless.yaml" --out "$work/f" --quiet --no-figures > "$work/out" 2>&1; rc=$?
check "a failed phase exits 1" "[ $rc -eq 1 ]"
check "the status says why" "grep -q 'tracking_lost' $work/f/metrics.json"

# A failed run over an earlier one: the earlier run stays byte for byte, the failed one is kept
# beside it in <out>.failed, and nothing half-written is left behind.
cp "$work/run/metrics.json" "$work/metrics.before"; cp "$work/run/log.csv" "$work/log.before"
"$vbic" run "$work/featureless.yaml" --out "$work/run" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "a failed run over an earlier one exits 1" "[ $rc -eq 1 ]"
check "the earlier metrics.json is untouched" "cmp -s $work/metrics.before $work/run/metrics.json"
check "the earlier log.csv is untouched" "cmp -s $work/log.before $work/run/log.csv"
check "the failed run is kept in run.failed" "grep -q tracking_lost $work/run.failed/metrics.json"
check "stderr says where the failed run went" "grep -q 'run.failed' $work/err && grep -q 'left as it was' $work/err"
check "no partial folder left" "! ls -d $work/run.partial-* $work/run.replaced-* 2>/dev/null"
# Bad input over an earlier run writes nothing at all.
"$vbic" run "$quick" --set scan.bogus=1 --out "$work/run" --quiet --no-figures > /dev/null 2>&1
check "bad input leaves the earlier run untouched" "cmp -s $work/metrics.before $work/run/metrics.json"
# A folder that is not a run's is never replaced or written into.
mkdir "$work/mine"; echo notes > "$work/mine/notes.txt"
"$vbic" run "$work/featureless.yaml" --out "$work/mine" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--out of a folder with other files: exit 2" "[ $rc -eq 2 ] && grep -q \"holds 'notes.txt'\" $work/err"
check "--out of a folder with other files: left alone" "[ \"\$(ls $work/mine)\" = notes.txt ]"
# A folder the system will not make (under /proc, even for root): exit 3, an I/O error, not bad input.
"$vbic" run "$quick" --out /proc/vbic-no-such-folder/run --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--out where no folder can be made: exit 3" "[ $rc -eq 3 ] && grep -q 'I/O error' $work/err"
touch "$work/afile"
"$vbic" run "$quick" --out "$work/afile/run" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--out under a file: exit 2" "[ $rc -eq 2 ] && grep -q 'is a file' $work/err"
"$vbic" run "$quick" --out "$work/afile" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--out of a file: exit 2" "[ $rc -eq 2 ] && grep -q 'is a file' $work/err"

expect_error() {  # name, message fragment, scenario text
  printf '%s\n' "$3" > "$work/bad.yaml"
  "$vbic" run "$work/bad.yaml" --out "$work/bad" --quiet --no-figures > /dev/null 2>"$work/err"; local code=$?
  check "$1: exit 2" "[ $code -eq 2 ]"
  check "$1: message names it" "grep -q -- \"$2\" $work/err"
  check "$1: nothing written" "[ ! -e $work/bad ]"
}
mesh="$src/data/targets/board/board.obj"
box="bounding_box: {centre: [1.5, 0, 1.5], size: [0.2, 1, 1]}"
expect_error "unknown key" "line 3: unknown key 'standof_m'" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
scan: {standof_m: 1}"
expect_error "wrong type" "'passes': expected a number" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
scan: {passes: many}"
expect_error "missing required key" "missing 'bounding_box'" "target: {mesh: $mesh}
curve: {origin: [0.8, 0, 1.5]}"
expect_error "missing mesh file" "not found" "target: {mesh: nope.obj, $box}
curve: {origin: [0.8, 0, 1.5]}"
expect_error "yaml syntax" "YAML syntax error" "target: {mesh: [unclosed"
# Values that made runs hang, or fail after the flight: refused at once, naming key and line.
expect_error "camera rate" "line 3: 'rate_hz': expected a number in \[0.1, 100\] Hz, got 1e9" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
camera: {rate_hz: 1e9}"
expect_error "scan speed" "line 3: 'speed_mps': expected a number in \[0.01, 2\] m/s, got 1e-9" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
scan: {speed_mps: 1e-9}"
expect_error "start far away" "line 3: 'start_position': expected coordinates within ±1000 m" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
robot: {start_position: [1e300, 0, 0.3]}"
expect_error "control rate" "line 3: 'control_rate_hz': expected a number in \[10, 2000\] Hz" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
gains: {control_rate_hz: 5}"
expect_error "duplicate key" "line 4: duplicate key 'seed' (first given on line 3)" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
seed: 1
seed: abc"
expect_error "second document" "line 4: a second YAML document" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5]}
---
seed: 2"
expect_error "bad curve spec" "line 2: 'spec' 'circle:r=bogus'" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5], spec: 'circle:r=bogus'}"
expect_error "up parallel to the direction" "line 2: 'up' \[2, 0, 0\] and 'direction' \[1, 0, 0\] make no curve plane" "target: {mesh: $mesh, $box}
curve: {origin: [0.8, 0, 1.5], up: [2, 0, 0]}"
"$vbic" run "$quick" --seed -1 --out "$work/seed" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--seed -1: exit 2" "[ $rc -eq 2 ]"
check "--seed -1: a short message" "grep -q \"expected a number >= 0, got '-1'\" $work/err && ! grep -q 308 $work/err"
"$vbic" run "$quick" --set scan.bogus=1 --out "$work/set" --quiet --no-figures > /dev/null 2>"$work/err"; rc=$?
check "--set with an unknown key: exit 2" "[ $rc -eq 2 ]"
check "--set with an unknown key: message names it" "grep -q \"unknown key 'bogus' in scan\" $work/err"
"$vbic" run "$quick" --set "curve.origin=[0.8, 1.5, 1.5]" --out "$work/set2" --quiet --no-figures > /dev/null 2>&1; rc=$?
check "--set moves the curve off the target: the plan stops the run" "[ $rc -eq 1 ] && grep -q footpoint_not_ok $work/set2/metrics.json"
# A run that succeeds replaces the earlier one whole (another seed: another metrics.json).
"$vbic" run "$quick" --seed 2 --out "$work/run" --quiet --no-figures > /dev/null 2>&1; rc=$?
check "a good run over an earlier one exits 0" "[ $rc -eq 0 ] && grep -q '\"status\": \"ok\"' $work/run/metrics.json"
check "a good run replaces the earlier outputs" "! cmp -s $work/log.before $work/run/log.csv"
check "no backup folder left" "! ls -d $work/run.partial-* $work/run.replaced-* 2>/dev/null"
# The figure script is started without a shell: an --out with a quote and a space gets its figures.
odd="$work/it's a \"run\" \$HOME"
"$vbic" run "$quick" --out "$odd" --quiet > /dev/null 2>"$work/err"; rc=$?
check "--out with a quote and a space: exit 0" "[ $rc -eq 0 ]"
for f in force.png tank.png camera.png; do
  check "--out with a quote and a space: figures/$f" '[ -s "$odd/figures/'$f'" ]'
done
check "--out with a quote and a space: no note about figures" "! grep -q 'figures not written' $work/err"
"$vbic" run "$work/does-not-exist.yaml" > /dev/null 2>&1; rc=$?
check "a missing scenario file exits 2" "[ $rc -eq 2 ]"
exit $fail

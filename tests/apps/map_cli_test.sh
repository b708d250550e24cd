#!/usr/bin/env bash
# End-to-end checks of `vbic map`: a short stereo scan rendered by `vbic render` (one call per
# pose, merged into one vbic frame folder), mapped; then bad inputs, each exiting 2 with a
# message that says what is wrong.
# Usage: map_cli_test.sh VBIC SOURCE_DIR
set -u
vbic="$1"; root="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }

# 10 stereo views of the half-cylinder's crest (1.5, 0, 1.5) from 1 m, on a 20 deg arc about
# the vertical with a small rise: the motion of the perception tests, a few cm per frame.
scene="$root/data/scenes/half_cylinder.yaml"
seq="$work/seq"
mkdir -p "$seq/colour" "$seq/right" "$seq/depth"
echo "# timestamp tx ty tz qx qy qz qw" > "$seq/poses.txt"
frames=10
for i in $(seq 0 $((frames - 1))); do
  pos=$(awk -v i="$i" -v n="$frames" 'BEGIN { a = (i / (n - 1) - 0.5) * 20 * atan2(0, -1) / 180;
        printf "%.6f,%.6f,%.6f", 1.5 - cos(a), sin(a), 1.5 + 0.02 * i / (n - 1) }')
  "$vbic" render --scene "$scene" --camera-pose "$pos" --look-at 1.5,0,1.5 --stereo --anisotropy 1 \
      --out "$work/view" 2>/dev/null || { echo "FAIL: vbic render of view $i"; exit 1; }
  name=$(printf '%06d.png' "$i")
  for sub in colour right depth; do mv "$work/view/$sub/000000.png" "$seq/$sub/$name"; done
  # render stamps every view t = 0; the sequence runs at 10 Hz.
  grep -v '^#' "$work/view/poses.txt" | awk -v t="$(awk -v i="$i" 'BEGIN { print i / 10 }')" '{ $1 = t; print }' >> "$seq/poses.txt"
done
cp "$work/view/camera.yaml" "$seq/camera.yaml"

# Mapping: one trajectory line per tracked frame, keyframes, points in map.ply.
start=$(date +%s.%N)
"$vbic" map --dataset "$seq" --format vbic --calib "$seq/camera.yaml" --out "$work/map" --dense 2>"$work/err"
code=$?
elapsed=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
cat "$work/err"
check "map: exit 0 (${elapsed} s)" "[ $code -eq 0 ]"
check "map: progress line" "grep -q 'vbic map: frame 10/10 ok' $work/err"
check "trajectory: one TUM line per frame" "[ \$(grep -Evc '^#' $work/map/trajectory.txt) -eq $frames ]"
check "trajectory: 8 columns, first camera at the origin" \
  "grep -v '^#' $work/map/trajectory.txt | awk 'NR == 1 { ok = NF == 8 && \$2 == 0 && \$3 == 0 && \$4 == 0 } END { exit !ok }'"
check "keyframes.txt written" "[ -s $work/map/keyframes.txt ]"
points=$(sed -n 's/^element vertex //p' "$work/map/map.ply")
check "map.ply has points (${points:-none})" "[ \"\${points:-0}\" -gt 100 ]"
check "map.ply has observations and view directions" "grep -q 'property int observations' $work/map/map.ply && grep -q 'property float view_x' $work/map/map.ply"
check "dense.ply written" "[ -s $work/map/dense.ply ]"
# The first camera is the map frame: the crest is about 1 m ahead of it, along +z.
check "map points about 1 m ahead of the first camera" \
  "awk '/end_header/ { h = 1; next } h { n++; z += \$3 } END { exit !(n > 0 && z / n > 0.8 && z / n < 1.2) }' $work/map/map.ply"
"$vbic" map --dataset "$seq" --format vbic --calib "$seq/camera.yaml" --out "$work/map5" --max-frames 5 --quiet 2>"$work/err5"
# Five frames make two keyframes (the view changes by a keyframe's worth in about four), so no
# point is seen by three: the empty-map warning is all --quiet lets through.
check "--max-frames 5 --quiet: 5 poses, silent but for the empty-map warning" \
  "[ \$(grep -Evc '^#' $work/map5/trajectory.txt) -eq 5 ] && [ -z \"\$(grep -v 'warning: map.ply is empty' $work/err5)\" ]"

# The same rectified pinhole pair as a Kalibr camchain (T_cn_cnm1: cam0's points in cam1, so
# -baseline along x): read by content, nothing to remap, the same trajectory to the bit.
field() { sed -n "s/^$1: *\([^ #]*\).*/\1/p" "$seq/camera.yaml"; }
cat > "$work/camchain.yaml" <<CHAIN
cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  distortion_model: radtan
  intrinsics: [$(field fx), $(field fy), $(field cx), $(field cy)]
  resolution: [$(field width), $(field height)]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [1.0, 0.0, 0.0, -$(field baseline)]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  distortion_model: radtan
  intrinsics: [$(field fx), $(field fy), $(field cx), $(field cy)]
  resolution: [$(field width), $(field height)]
  rostopic: /cam1/image_raw
CHAIN
"$vbic" map --dataset "$seq" --format vbic --calib "$work/camchain.yaml" --out "$work/map_kalibr" 2>"$work/err_kalibr"
check "Kalibr camchain of the same pair: exit 0, detected" "grep -q 'calibration kalibr' $work/err_kalibr || { cat $work/err_kalibr; false; }"
check "Kalibr camchain of the same pair: the same trajectory" "cmp -s $work/map/trajectory.txt $work/map_kalibr/trajectory.txt"

# Bad inputs: exit 2, a message naming the problem, no output folder.
bad() {  # bad NAME PATTERN ARGS...
  local name="$1" pattern="$2"; shift 2
  "$vbic" map "$@" --out "$work/bad" 2>"$work/err"
  local code=$?
  check "$name: exit 2 (got $code)" "[ $code -eq 2 ]"
  check "$name: says '$pattern'" "grep -qi -- \"$pattern\" $work/err || { cat $work/err; false; }"
  check "$name: writes nothing" "[ ! -e $work/bad ]"
}
bad "missing dataset" "not found" --dataset "$work/nope" --format vbic --calib "$seq/camera.yaml"
bad "wrong --format" "kitti" --dataset "$seq" --format kitti --calib "$seq/camera.yaml"
bad "tum layout on a vbic folder" "rgb.txt" --dataset "$seq" --format tum-rgbd --calib "$seq/camera.yaml"
grep -v '^fx:' "$seq/camera.yaml" > "$work/nofx.yaml"
bad "calibration without fx" "missing 'fx'" --dataset "$seq" --format vbic --calib "$work/nofx.yaml"
sed 's/^baseline:.*/baseline: 61/' "$seq/camera.yaml" > "$work/mm.yaml"
bad "baseline in millimetres" "millimetre" --dataset "$seq" --format vbic --calib "$work/mm.yaml"
sed 's/^width:.*/width: 320/' "$seq/camera.yaml" > "$work/size.yaml"
bad "calibration size differs from the images" "640x480" --dataset "$seq" --format vbic --calib "$work/size.yaml"
mkdir -p "$work/empty/colour" "$work/empty/right"; echo "# no frames" > "$work/empty/poses.txt"
bad "empty sequence" "empty sequence" --dataset "$work/empty" --format vbic --calib "$seq/camera.yaml"
bad "three calibration files" "one or two" --dataset "$seq" --format vbic --calib "$seq/camera.yaml" --calib "$seq/camera.yaml" --calib "$seq/camera.yaml"
sed 's/camera_model: pinhole/camera_model: omni/' "$work/camchain.yaml" > "$work/omni.yaml"
bad "Kalibr omni camera" "'cam0.camera_model': only 'pinhole'" --dataset "$seq" --format vbic --calib "$work/omni.yaml"
rm "$seq/right/000004.png"
bad "missing image" "000004.png' not found" --dataset "$seq" --format vbic --calib "$seq/camera.yaml"

# An --out that is a file is refused before the mapping, and left as it was.
echo precious > "$work/file"
"$vbic" map --dataset "$seq" --format vbic --calib "$seq/camera.yaml" --out "$work/file" 2>"$work/err"; code=$?
check "--out is a file: exit 2 (got $code)" "[ $code -eq 2 ]"
check "--out is a file: says so" "grep -q \"exists and is not a folder\" $work/err || { cat $work/err; false; }"
check "--out is a file: before mapping" "! grep -q 'vbic map: frame' $work/err"
check "--out is a file: untouched" "[ \"\$(cat $work/file)\" = precious ]"
sed 's/^cx:.*/cx: 1e308/' "$seq/camera.yaml" > "$work/cx.yaml"
bad "principal point outside the image" "'cx': expected a principal point inside the image" --dataset "$seq" --format vbic --calib "$work/cx.yaml"

# A featureless target is a mapping failure, not bad input: exit 1, nothing written.
"$vbic" render --scene "$root/data/scenes/board_featureless.yaml" --camera-pose 0.651472,0,1.202081 \
    --look-at 1.5,0,0.353553 --stereo --anisotropy 1 --out "$work/blank" 2>/dev/null
"$vbic" map --dataset "$work/blank" --format vbic --calib "$work/blank/camera.yaml" --out "$work/blank_map" 2>"$work/err"
code=$?
check "featureless target: exit 1 (got $code)" "[ $code -eq 1 ]"
check "featureless target: says it never initialised" "grep -q 'mapping failed.*never initialised' $work/err"
check "featureless target: writes nothing" "[ ! -e $work/blank_map ]"

exit $fail

#!/usr/bin/env bash
# COLMAP side by side with `vbic map` on the same rendered images (docs/benchmarks.md "Feature
# mapping"). Not part of CI: it needs Debian's colmap (apt-get install -y colmap; 3.8, CPU only)
# and takes minutes.
#
#   tools/colmap_compare.sh [BUILD_DIR] [WORK_DIR] [FRAMES] [SWEEP_DEG] [SCENE CENTRE TOWARDS]
#   tools/colmap_compare.sh build /tmp/colmap_hc 40 50 half_cylinder 1.5,0,1.5 -1,0,0
#
# 1. Renders FRAMES stereo frames on an arc of SWEEP_DEG around the target with
#    BUILD_DIR/tools/render_scan (reused when WORK_DIR/seq/camera.yaml exists).
# 2. COLMAP on the left images only: feature_extractor (PINHOLE, one camera, the known
#    intrinsics; COLMAP puts pixel centres at +0.5, vbic at integers, so cx, cy + 0.5), exhaustive
#    matcher, mapper with the intrinsics held fixed, model_converter to text. Monocular: its scale
#    and frame are arbitrary, so its camera centres are aligned to the truth by Sim(3) (and the
#    scale it found is printed); vbic is shown with no alignment (its map frame is the first camera),
#    SE(3) and Sim(3).
# 3. `vbic map` on the same folder (left + right images).
# Prints a markdown table (ATE RMSE of camera centres, registered frames, wall time).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
work=${2:-/tmp/vbic_colmap_compare}
frames=${3:-40}
sweep=${4:-50}
scene=${5:-half_cylinder}
centre=${6:-1.5,0,1.5}
towards=${7:--1,0,0}
command -v colmap >/dev/null || { echo "colmap not found: apt-get install -y colmap" >&2; exit 2; }
[ -x "$build/apps/vbic/vbic" ] && [ -x "$build/tools/render_scan" ] ||
  { echo "build vbic and render_scan in $build first" >&2; exit 2; }
export QT_QPA_PLATFORM=offscreen
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

seq="$work/seq"
mkdir -p "$work"
if [ ! -f "$seq/camera.yaml" ]; then
  "$build/tools/render_scan" --scene "$root/data/scenes/$scene.yaml" --centre "$centre" --towards "$towards" \
      --sweep-deg "$sweep" --frames "$frames" --stereo --out "$seq"
fi
frames=$(ls "$seq/colour" | wc -l)
val() { sed -n "s/^$1: *\([-0-9.eE+]*\).*/\1/p" "$seq/camera.yaml"; }
fx=$(val fx); fy=$(val fy); cx=$(val cx); cy=$(val cy)
params=$(awk -v fx="$fx" -v fy="$fy" -v cx="$cx" -v cy="$cy" 'BEGIN { printf "%.9g,%.9g,%.9g,%.9g", fx, fy, cx + 0.5, cy + 0.5 }')

# --- COLMAP -----------------------------------------------------------------------------------
col="$work/colmap"
rm -rf "$col"; mkdir -p "$col/sparse"
t0=$(now)
colmap feature_extractor --database_path "$col/db.db" --image_path "$seq/colour" \
    --ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 --ImageReader.camera_params "$params" \
    --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads 2 > "$col/extract.log" 2>&1
t_extract=$(elapsed "$t0"); t1=$(now)
colmap exhaustive_matcher --database_path "$col/db.db" --SiftMatching.use_gpu 0 --SiftMatching.num_threads 2 \
    > "$col/match.log" 2>&1
t_match=$(elapsed "$t1"); t2=$(now)
colmap mapper --database_path "$col/db.db" --image_path "$seq/colour" --output_path "$col/sparse" \
    --Mapper.ba_refine_focal_length 0 --Mapper.ba_refine_principal_point 0 --Mapper.ba_refine_extra_params 0 \
    --Mapper.num_threads 2 > "$col/mapper.log" 2>&1
t_mapper=$(elapsed "$t2")
t_colmap=$(elapsed "$t0")
# The largest model (COLMAP may split a sequence into several).
best=""; best_n=0
for m in "$col"/sparse/*/; do
  mkdir -p "$m/txt"
  colmap model_converter --input_path "$m" --output_path "$m/txt" --output_type TXT > /dev/null 2>&1
  n=$(grep -v '^#' "$m/txt/images.txt" | awk 'NR % 2 == 1' | wc -l)
  if [ "$n" -gt "$best_n" ]; then best="$m"; best_n=$n; fi
done
[ -n "$best" ] || { echo "COLMAP made no model (see $col/mapper.log)" >&2; exit 1; }
# images.txt: IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME (X_CW), then a line of points.
# Camera centre c = -R^T t, written as a TUM line with t = 0.1 * frame number (as render_scan).
grep -v '^#' "$best/txt/images.txt" | awk 'NR % 2 == 1' | awk '
  { qw = $2; qx = $3; qy = $4; qz = $5; tx = $6; ty = $7; tz = $8; name = $10
    r00 = 1 - 2 * (qy * qy + qz * qz); r01 = 2 * (qx * qy - qz * qw); r02 = 2 * (qx * qz + qy * qw)
    r10 = 2 * (qx * qy + qz * qw); r11 = 1 - 2 * (qx * qx + qz * qz); r12 = 2 * (qy * qz - qx * qw)
    r20 = 2 * (qx * qz - qy * qw); r21 = 2 * (qy * qz + qx * qw); r22 = 1 - 2 * (qx * qx + qy * qy)
    cx = -(r00 * tx + r10 * ty + r20 * tz); cy = -(r01 * tx + r11 * ty + r21 * tz); cz = -(r02 * tx + r12 * ty + r22 * tz)
    sub(/\.png$/, "", name); k = name + 0
    printf "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", 0.1 * k, cx, cy, cz, -qx, -qy, -qz, qw }' |
  sort -g > "$col/trajectory.txt"
colmap_sim3=$(python3 "$root/tools/ate.py" "$col/trajectory.txt" "$seq/poses.txt" --align sim3)

# --- vbic map ---------------------------------------------------------------------------------
t3=$(now)
/usr/bin/time -v "$build/apps/vbic/vbic" map --dataset "$seq" --format vbic --calib "$seq/camera.yaml" \
    --out "$work/vbic" > "$work/vbic.log" 2>&1
t_vbic=$(elapsed "$t3")
rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/vbic.log")
vbic_frames=$(grep -vc '^#' "$work/vbic/trajectory.txt")
vbic_ate=$(python3 "$root/tools/ate.py" "$work/vbic/trajectory.txt" "$seq/poses.txt")
get() { echo "$1" | awk -v k="$2" '$1 == k { print $2 }'; }
scale=$(echo "$colmap_sim3" | awk '{ print $6 }')

echo
echo "$frames frames of $scene (640x480, $sweep deg arc), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| method | frames registered | ATE RMSE, no alignment | SE(3)-aligned | Sim(3)-aligned | wall time | peak memory |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
echo "| COLMAP 3.8 (CPU, left images, intrinsics fixed) | $best_n/$frames | — (arbitrary frame) | — (arbitrary scale) | $(get "$colmap_sim3" ate_sim3_mm) mm (scale $scale) | ${t_colmap} s (extract $t_extract, match $t_match, mapper $t_mapper) | — |"
echo "| vbic map (stereo) | $vbic_frames/$frames | $(get "$vbic_ate" ate_none_mm) mm | $(get "$vbic_ate" ate_se3_mm) mm | $(get "$vbic_ate" ate_sim3_mm) mm | ${t_vbic} s | $((rss / 1024)) MB |"

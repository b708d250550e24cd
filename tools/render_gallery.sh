#!/usr/bin/env bash
# Renders the README's gallery of the bundled targets with `vbic render`: for each scene of
# data/scenes/, a 640 × 480 view from in front and a 320 × 240 oblique one, plus a colour-mapped
# depth image of the half-cylinder (tools/depth_preview.py), into docs/images/targets/.
#   bash tools/render_gallery.sh [path/to/vbic] [out_dir]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vbic=${1:-$root/build/apps/vbic/vbic}
out=${2:-$root/docs/images/targets}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
mkdir -p "$out"

# name | front camera position | oblique camera position | point both look at (world, metres)
views=(
  "board|0.651472,0,1.202081|0.6,0.8,1.0|1.5,0,0.353553"
  "board_featureless|0.651472,0,1.202081|0.6,0.8,1.0|1.5,0,0.353553"
  "half_cylinder|0.6,0,1.5|0.8,0.7,1.9|1.6,0,1.5"
  "pipe|0.6,0,1.5|0.9,0.9,1.9|1.65,0,1.5"
  "dome|0.6,0,1.5|0.9,0.7,1.9|1.7,0,1.5"
  "blade|0.15,0,1.5|0.6,0.9,1.2|1.55,0,1.5"
  "freeform|0.45,0,1.5|0.8,0.8,2.0|1.6,0,1.5"
)
for row in "${views[@]}"; do
  IFS='|' read -r name front oblique target <<<"$row"
  scene="$root/data/scenes/$name.yaml"
  # Anisotropy 8: these pictures are for people, so grazing texture is as sharp as a camera sees it.
  "$vbic" render --scene "$scene" --camera-pose "$front" --look-at "$target" --anisotropy 8 --out "$work/$name/front"
  "$vbic" render --scene "$scene" --camera-pose "$oblique" --look-at "$target" --width 320 --height 240 \
    --anisotropy 8 --out "$work/$name/oblique"
  cp "$work/$name/front/colour/000000.png" "$out/${name}_front.png"
  cp "$work/$name/oblique/colour/000000.png" "$out/${name}_oblique.png"
done
python3 "$root/tools/depth_preview.py" "$work/half_cylinder/front/depth/000000.png" "$out/half_cylinder_depth.png"
du -ch "$out"/*.png | tail -1

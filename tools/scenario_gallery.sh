#!/usr/bin/env bash
# Runs bundled scenarios with `vbic run` and writes, for each, one picture of its figures side by
# side (the robot in contact, the projected curve on the map, force against desired force) into
# docs/images/scenarios/<name>.png, and the README's table row from its metrics.json.
#   bash tools/scenario_gallery.sh [path/to/vbic] [scenario names...]   (default: all bundled)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vbic=${1:-$root/build/apps/vbic/vbic}
shift || true
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in "$root"/data/scenarios/*.yaml; do names+=("$(basename "$f" .yaml)"); done
fi
out="$root/docs/images/scenarios"
work=${VBIC_GALLERY_WORK:-$root/runs/gallery}
mkdir -p "$out" "$work"
for name in "${names[@]}"; do
  run="$work/$name"
  rm -rf "$run"
  /usr/bin/time -f "%e s wall, %M KB peak" -o "$run.time" "$vbic" run "$root/data/scenarios/$name.yaml" --quiet --out "$run" \
    > "$run.stdout" || true  # a scenario that stops (the feature-poor one) still gets its row
  /usr/bin/python3 "$root/tools/scenario_figures.py" "$run" "$out/$name.png" "$name" "$(cat "$run.time")"
done

#!/usr/bin/env bash
# The main job, for now: project a circle onto the bundled half-cylinder scan and write the
# footpoints and normals to runs/projected.csv.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/setup.sh
mkdir -p runs
./build/apps/vbic/vbic project --cloud data/clouds/half_cylinder.ply \
  --origin 0,0,0.6 --direction 0,0,-1 --curve circle:r=0.15 --samples 200 --out runs/projected.csv
echo "footpoints and normals written to runs/projected.csv" >&2

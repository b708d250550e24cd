#!/usr/bin/env bash
# The main job: the whole mission of the paper's half-cylinder experiment in the simulator
# (scan, map, plan, approach, slide with 5 N), its outputs in a new folder under runs/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/setup.sh
./build/apps/vbic/vbic run data/scenarios/half_cylinder.yaml "$@"

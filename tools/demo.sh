#!/usr/bin/env bash
# The main job: the whole mission of the paper's half-cylinder experiment in the simulator
# (scan, map, plan, approach, slide with 5 N), its outputs in a new folder under runs/.
# Arguments go to `vbic run` (e.g. --no-figures). Builds only the vbic program, so the first
# result does not wait for the tests and benchmarks; tools/test.sh builds those.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/setup.sh vbic
./build/apps/vbic/vbic run data/scenarios/half_cylinder.yaml "$@"

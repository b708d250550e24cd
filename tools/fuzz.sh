#!/usr/bin/env bash
# Long parser fuzzing: every family (or those in FAMILIES) for up to SECONDS each, at most CASES
# cases each, from SEED. Builds vbic_fuzz_parsers in BUILD (default build/) first. Failing cases
# are saved under BUILD/fuzz-failures/ (copy them to tests/fuzz/corpus/ with a line in its
# expected.txt once fixed); the exit status is 1 if any case crashed, hung or ran out of memory.
# Usage: tools/fuzz.sh [seconds per family, default 120] [seed, default 1]
#        CASES=5000 FAMILIES="ply pcd" BUILD=build-sanitize tools/fuzz.sh 600 7
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${1:-120}
seed=${2:-1}
build=${BUILD:-build}
cases=${CASES:-1000000}
[ -d "$build" ] || { echo "tools/fuzz.sh: no build folder '$build'; run tools/setup.sh first" >&2; exit 2; }
nice cmake --build "$build" --target vbic_fuzz_parsers -j "${JOBS:-2}" >/dev/null
families=()
for f in ${FAMILIES:-}; do families+=(--family "$f"); done
echo "vbic fuzz: $(date -u '+%Y-%m-%d %H:%M UTC'), seed $seed, up to $seconds s and $cases cases per family, $build" >&2
exec nice "$build/tests/fuzz/vbic_fuzz_parsers" fuzz --source . --seconds "$seconds" --cases "$cases" --seed "$seed" \
  --save "$build/fuzz-failures" "${families[@]}"

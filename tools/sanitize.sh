#!/usr/bin/env bash
# Builds vbic with AddressSanitizer + UndefinedBehaviorSanitizer (plus float-cast-overflow) into
# build-sanitize/ and runs the tests there; any report stops that test and fails it.
# Usage: tools/sanitize.sh [ctest -R regex]   (default: every test but the slow ones below)
# Environment: JOBS (default 2), VBIC_SANITIZE_EXCLUDE (ctest -E regex of tests skipped).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
src=$(pwd)
jobs=${JOBS:-2}
# Skipped by default: each flies or maps a whole scan, minutes under ASan on two cores, and the
# same code runs in the shorter tests kept (cli.run flies the quick scenario; FeatureMapper's
# synthetic and featureless cases track). The install test only rebuilds a consumer.
exclude=${VBIC_SANITIZE_EXCLUDE:-'^(install\.|Mission\.|FeatureMapper\.[A-Za-z]+(Stereo|Rgbd)Scan$)'}

# Reports name the file and line; leaks and UB are failures, not warnings. Suppressions cover
# third-party libraries only (tools/sanitize/*.supp says which and why).
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:strict_init_order=1:detect_stack_use_after_return=0:suppressions=$src/tools/sanitize/asan.supp"
export LSAN_OPTIONS="suppressions=$src/tools/sanitize/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$src/tools/sanitize/ubsan.supp"

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVBIC_WERROR=ON \
  -DVBIC_SANITIZE=address,undefined -DVBIC_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
# The test programs list their tests at build time, so the options above apply there too.
nice cmake --build build-sanitize -j "$jobs"
if (($#)); then
  nice ctest --test-dir build-sanitize --output-on-failure -j "$jobs" --timeout 1800 -R "$1"
else
  nice ctest --test-dir build-sanitize --output-on-failure -j "$jobs" --timeout 1800 -E "$exclude"
fi

#!/usr/bin/env bash
# The whole test suite: install what is missing, build, and run every test under ctest.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 900

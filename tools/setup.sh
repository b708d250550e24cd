#!/usr/bin/env bash
# Shared by the README's commands: install the Debian 12 packages vbic builds with (only the
# missing ones), then configure and build into build/. Run as root on a fresh machine.
# Usage: bash tools/setup.sh [target...]   builds only the named CMake targets (and what they
# need), e.g. `vbic` for the demo (about half of the compilations); no target: all of
# them (tests, benchmarks, tools), as the test command does.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

packages=(build-essential cmake ninja-build ccache pkg-config
          libeigen3-dev libpcl-dev libcli11-dev
          libgtest-dev libgmock-dev libbenchmark-dev
          libassimp-dev libopencv-dev libyaml-cpp-dev libode-dev libosmesa6-dev libegl-dev libegl-mesa0 libceres-dev
          python3-matplotlib python3-dev python3-numpy pybind11-dev python3-pybind11 python3-pytest
          parallel)  # GNU parallel: tools/campaign/run_parallel.sh
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "vbic: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ccache (installed above) makes a rebuild after a checkout or a clean mostly cache hits.
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DVBIC_WERROR=ON "${launcher[@]}" >/dev/null
if (($#)); then
  cmake --build build -j "$(nproc)" --target "$@"
else
  cmake --build build -j "$(nproc)"
fi

#!/usr/bin/env bash
# The public headers' /// comments as browsable reference pages (docs/Doxyfile), offline HTML.
# Usage: bash tools/doxygen.sh [OUTDIR]   (default build/doxygen; open OUTDIR/html/index.html)
# Installs Debian's doxygen when it is missing (as root, like tools/setup.sh). Not run by the build.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/doxygen}"
if ! command -v doxygen > /dev/null; then
  echo "vbic: installing doxygen" >&2
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends doxygen > /dev/null
fi
mkdir -p "$out"
VBIC_DOXYGEN_OUT="$(cd "$out" && pwd)" doxygen docs/Doxyfile
echo "vbic: reference pages in $out/html/index.html ($(grep -c . "$out/warnings.txt" || true) warning lines in $out/warnings.txt)"

#!/usr/bin/env bash
# What a robot runs must not need the simulator: no file of the autonomy module includes a
# sim/, render/ or scenario/ header, and its library links none of ODE, OSMesa, EGL, GL or
# assimp, directly or through the modules it uses.
# Usage: runtime_dependencies_test.sh SOURCE_DIR LIBVBIC_AUTONOMY
set -u
root="$1"; lib="$2"
fail=0
includes=$(grep -nE '#include +"vbic/(sim|render|scenario)/' "$root"/include/vbic/autonomy/*.hpp "$root"/src/autonomy/*.cpp)
if [[ -n $includes ]]; then
  echo "FAIL: the autonomy module includes simulator headers:"; echo "$includes"; fail=1
else
  echo "ok: no sim/, render/ or scenario/ include in include/vbic/autonomy or src/autonomy"
fi
# Each public header's own includes, followed down: any path into sim/ or render/ shows here.
deep=$(cd "$root/include" && for h in vbic/autonomy/*.hpp; do echo "#include \"$h\""; done |
       ${CXX:-c++} -std=c++20 -I"$root/include" -I/usr/include/eigen3 -x c++ -M - 2>/dev/null |
       tr ' \\' '\n\n' | grep -E 'vbic/(sim|render|scenario)/' | sort -u)
if [[ -n $deep ]]; then
  echo "FAIL: the autonomy headers reach simulator headers through their includes:"; echo "$deep"; fail=1
else
  echo "ok: nothing the autonomy headers include, down to the last header, is in sim/, render/ or scenario/"
fi
linked=$(ldd "$lib" | grep -iE 'libode|osmesa|libegl|libgl|libassimp|vbic_sim|vbic_render|vbic_scenario')
if [[ -n $linked ]]; then
  echo "FAIL: $lib links simulator libraries:"; echo "$linked"; fail=1
else
  echo "ok: $(basename "$lib") links no ODE, OSMesa, EGL, GL, assimp or vbic sim/render/scenario"
fi
exit $fail

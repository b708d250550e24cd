#!/usr/bin/env bash
# What a robot runs must not need the simulator: no file of the autonomy module includes a
# sim/, render/ or scenario/ header, and its library links none of ODE, OSMesa, EGL or assimp,
# directly or through the modules it uses, nor GL itself.
# The recording module (what a replay links beside the runtime) is held to the same.
# Usage: runtime_dependencies_test.sh SOURCE_DIR LIBVBIC_AUTONOMY [LIBVBIC_RECORDING]
set -u
root="$1"; lib="$2"; recording_lib="${3:-}"
fail=0
includes=$(grep -nE '#include +"vbic/(sim|render|scenario)/' "$root"/include/vbic/{autonomy,recording}/*.hpp "$root"/src/{autonomy,recording}/*.cpp)
if [[ -n $includes ]]; then
  echo "FAIL: the autonomy module includes simulator headers:"; echo "$includes"; fail=1
else
  echo "ok: no sim/, render/ or scenario/ include in include/vbic/{autonomy,recording} or src/{autonomy,recording}"
fi
# Each public header's own includes, followed down: any path into sim/ or render/ shows here.
deep=$(cd "$root/include" && for h in vbic/autonomy/*.hpp vbic/recording/*.hpp; do echo "#include \"$h\""; done |
       ${CXX:-c++} -std=c++20 -I"$root/include" -I/usr/include/eigen3 -x c++ -M - 2>/dev/null |
       tr ' \\' '\n\n' | grep -E 'vbic/(sim|render|scenario)/' | sort -u)
if [[ -n $deep ]]; then
  echo "FAIL: the autonomy headers reach simulator headers through their includes:"; echo "$deep"; fail=1
else
  echo "ok: nothing the autonomy headers include, down to the last header, is in sim/, render/ or scenario/"
fi
# Transitively (ldd): no physics, no off-screen GL, no mesh importer, no vbic simulator module.
# Debian's OpenCV core itself needs libGLX (its OpenGL interop), which a robot links anyway for
# the ORB features; so GL is checked among each library's own DT_NEEDED entries instead.
for l in "$lib" $recording_lib; do
linked=$(ldd "$l" | grep -iE 'libode|osmesa|libegl|libassimp|vbic_sim|vbic_render|vbic_scenario')
direct=$(readelf -d "$l" | grep NEEDED | grep -iE 'libgl|libopengl|libegl|osmesa')
if [[ -n $linked || -n $direct ]]; then
  echo "FAIL: $l links simulator libraries:"; echo "$linked$direct"; fail=1
else
  echo "ok: $(basename "$l") links no ODE, OSMesa, EGL, assimp or vbic sim/render/scenario, and no GL of its own"
fi
done
exit $fail

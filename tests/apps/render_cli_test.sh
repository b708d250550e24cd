#!/usr/bin/env bash
# End-to-end checks of `vbic render`: the frame folder layout, image sizes, depth against the
# analytic distance to the board, determinism, and clear errors with exit code 2 that leave
# nothing half-written. PNGs are decoded by a few lines of Python's standard library.
set -u
vbic="$1"; root="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
command -v python3 >/dev/null || { echo "python3 is needed to decode the PNGs"; exit 1; }

# png FILE u v -> "width height bit_depth channels value_at(u, v)" (value: first channel).
png() {
  python3 - "$@" <<'EOF'
import struct, sys, zlib
path, u, v = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
data = open(path, 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
pos, idat = 8, b''
while pos < len(data):
    n, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b'IHDR':
        w, h, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB', body)
    elif kind == b'IDAT':
        idat += body
    pos += 12 + n
assert interlace == 0, 'interlaced'
channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
bpp = channels * depth // 8
stride = w * bpp
raw, rows, prev = zlib.decompress(idat), [], bytearray(stride)
for r in range(h):
    f, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        p = a + b - c
        pr = a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c) else b if abs(p - b) <= abs(p - c) else c
        line[i] = (line[i] + [0, a, b, (a + b) // 2, pr][f]) & 255
    rows.append(line)
    prev = line
o = u * bpp
value = rows[v][o] if depth == 8 else (rows[v][o] << 8) | rows[v][o + 1]
print(w, h, depth, channels, value)
EOF
}
field() { sed -n "s/^$2: *\([^ ]*\).*/\1/p" "$1"; }  # a camera.yaml value

# The bundled board: centre c = (1.5, 0, 0.353553), normal n = (-1, 0, 1)/√2. A camera 1.2 m out
# along the normal looking at c sees the board fronto-parallel: Z = 1.2 m on every board pixel.
board="$root/data/scenes/board.yaml"
pose=0.651472,0,1.202081
"$vbic" render --scene "$board" --camera-pose "$pose" --look-at 1.5,0,0.353553 --out "$work/mono" 2>"$work/err"
check "mono: exit 0" "[ $? -eq 0 ]"
for f in colour/000000.png depth/000000.png poses.txt camera.yaml; do
  check "mono: $f exists" "[ -s $work/mono/$f ]"
done
check "mono: no right image" "[ ! -e $work/mono/right ]"
check "mono: summary on stderr" "grep -q 'vbic render: mono 640x480' $work/err"
read -r w h d c _ < <(png "$work/mono/colour/000000.png" 0 0)
check "colour is 640x480 8-bit RGB" "[ '$w $h $d $c' = '640 480 8 3' ]"
read -r w h d c centre < <(png "$work/mono/depth/000000.png" 320 240)
check "depth is 640x480 16-bit grey" "[ '$w $h $d $c' = '640 480 16 1' ]"
check "board centre depth is 1200 mm (got $centre)" "[ $centre -ge 1199 ] && [ $centre -le 1201 ]"
read -r _ _ _ _ off < <(png "$work/mono/depth/000000.png" 400 300)
check "fronto-parallel: 1200 mm off-centre too (got $off)" "[ $off -ge 1199 ] && [ $off -le 1201 ]"
read -r _ _ _ _ corner < <(png "$work/mono/depth/000000.png" 2 2)
check "background reads 0 (got $corner)" "[ $corner -eq 0 ]"
check "camera.yaml keys" "[ \"\$(field $work/mono/camera.yaml width) \$(field $work/mono/camera.yaml height) \$(field $work/mono/camera.yaml cx) \$(field $work/mono/camera.yaml depth_scale)\" = '640 480 319.5 1000' ]"
check "camera.yaml fx of 69.4 deg" "awk '/^fx:/ { exit !(\$2 > 462 && \$2 < 462.3) }' $work/mono/camera.yaml"
check "poses.txt: TUM line with the position" "grep -Eq '^0 0.651472 0 1.202081( -?[0-9.e-]+){4}$' $work/mono/poses.txt"

# The same pose as a quaternion (qw,qx,qy,qz, from poses.txt) renders the same image.
read -r _ x y z qx qy qz qw < <(grep -v '^#' "$work/mono/poses.txt")
"$vbic" render --scene "$board" --camera-pose "$x,$y,$z,$qw,$qx,$qy,$qz" --out "$work/quat" 2>/dev/null
check "quaternion pose gives the look-at image" "cmp -s $work/mono/colour/000000.png $work/quat/colour/000000.png"

# The EGL backend draws the same images as OSMesa.
"$vbic" render --scene "$board" --camera-pose "$pose" --look-at 1.5,0,0.353553 --backend egl --out "$work/egl" 2>/dev/null
check "egl: exit 0" "[ $? -eq 0 ]"
check "egl: same colour as osmesa" "cmp -s $work/mono/colour/000000.png $work/egl/colour/000000.png"
check "egl: same depth as osmesa" "cmp -s $work/mono/depth/000000.png $work/egl/depth/000000.png"

# Stereo: right image, baseline recorded; RGB-D: noisy depth, deterministic for a seed.
"$vbic" render --scene "$board" --camera-pose "$pose" --look-at 1.5,0,0.353553 --stereo --out "$work/stereo" 2>/dev/null
check "stereo: exit 0" "[ $? -eq 0 ]"
check "stereo: right image exists" "[ -s $work/stereo/right/000000.png ]"
check "stereo: baseline 0.061 m" "[ \"\$(field $work/stereo/camera.yaml baseline)\" = 0.061 ]"
check "stereo: left equals the mono image" "cmp -s $work/mono/colour/000000.png $work/stereo/colour/000000.png"
check "stereo: right differs from left" "! cmp -s $work/stereo/colour/000000.png $work/stereo/right/000000.png"
for run in a b; do
  "$vbic" render --scene "$board" --camera-pose "$pose" --look-at 1.5,0,0.353553 --rgbd --seed 5 --out "$work/rgbd_$run" 2>/dev/null
done
check "rgbd: same seed, same depth" "cmp -s $work/rgbd_a/depth/000000.png $work/rgbd_b/depth/000000.png"
check "rgbd: noisy depth differs from exact" "! cmp -s $work/rgbd_a/depth/000000.png $work/mono/depth/000000.png"
read -r _ _ _ _ noisy < <(png "$work/rgbd_a/depth/000000.png" 320 240)
check "rgbd: centre within 4 sigma (2.4 mm) of 1200 mm (got $noisy)" "[ $noisy -ge 1190 ] && [ $noisy -le 1210 ]"

# Explicit intrinsics and depth units.
"$vbic" render --scene "$board" --camera-pose "$pose" --look-at 1.5,0,0.353553 --width 320 --height 240 --fx 300 \
  --depth-units-per-metre 5000 --out "$work/small" 2>/dev/null
read -r w h _ _ centre < <(png "$work/small/depth/000000.png" 160 120)
check "--width/--height: 320x240" "[ '$w $h' = '320 240' ]"
check "--depth-units-per-metre 5000: 6000 at 1.2 m (got $centre)" "[ $centre -ge 5998 ] && [ $centre -le 6002 ]"
check "--fx: fy follows, cx centred" "[ \"\$(field $work/small/camera.yaml fy) \$(field $work/small/camera.yaml cx) \$(field $work/small/camera.yaml depth_scale)\" = '300 159.5 5000' ]"

# Errors: exit 2, the message names the option, and nothing is written.
mkdir -p "$work/keep/colour"; echo precious > "$work/keep/colour/000000.png"
expect_error() {  # name, expected message fragment, args...
  local name="$1" fragment="$2"; shift 2
  "$vbic" render "$@" --out "$work/keep" 2>"$work/err" >/dev/null; local code=$?
  check "$name: exit 2" "[ $code -eq 2 ]"
  check "$name: message names the problem" "grep -qi -- \"$fragment\" $work/err"
  check "$name: output untouched" "[ \"\$(cat $work/keep/colour/000000.png)\" = precious ] && [ \$(find $work/keep -type f | wc -l) -eq 1 ]"
}
q=0,0,0.5,0.5,-0.5,0.5,-0.5
expect_error "unparsable pose" "--camera-pose" --scene "$board" --camera-pose 0,0,x,0.5,-0.5,0.5,-0.5
expect_error "pose of 6 numbers" "--camera-pose" --scene "$board" --camera-pose 0,0,0.5,0.5,-0.5,0.5
expect_error "non-unit quaternion" "unit" --scene "$board" --camera-pose 0,0,0.5,1,0,0.2,0
expect_error "quaternion with --look-at" "--camera-pose" --scene "$board" --camera-pose "$q" --look-at 1.5,0,0
expect_error "look-at the camera itself" "--look-at" --scene "$board" --camera-pose 1,2,3 --look-at 1,2,3
expect_error "missing scene" "no such file" --scene "$work/none.yaml" --camera-pose "$q"
printf 'targets:\n  - mesh: ../nowhere.obj\n' > "$work/bad.yaml"
expect_error "scene with a missing mesh" "nowhere.obj" --scene "$work/bad.yaml" --camera-pose "$q"
expect_error "unknown option" "--bogus" --scene "$board" --camera-pose "$q" --bogus 1
expect_error "stereo and rgbd" "excludes" --scene "$board" --camera-pose "$q" --stereo --rgbd
expect_error "negative baseline" "--baseline" --scene "$board" --camera-pose "$q" --stereo --baseline -1
expect_error "far before near" "--far" --scene "$board" --camera-pose "$q" --near 2 --far 1
expect_error "unknown backend" "--backend" --scene "$board" --camera-pose "$q" --backend vulkan
expect_error "fx and hfov" "excludes" --scene "$board" --camera-pose "$q" --fx 300 --hfov-deg 60
"$vbic" render --scene "$board" --camera-pose "$q" --out "$work/never" --width 0 2>/dev/null
check "bad width: no output folder made" "[ ! -e $work/never ]"
[ $fail -eq 0 ] && echo "cli render: all checks passed"
exit $fail

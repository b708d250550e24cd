#!/usr/bin/env bash
# End-to-end checks of `vbic project`: the output format, and clear errors with exit code 2
# that leave nothing half-written.
set -u
vbic="$1"; maker="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }

# --version: the project's VERSION, the same that every output folder names.
version=$("$vbic" --version); rc=$?
check "--version exits 0" "[ $rc -eq 0 ]"
check "--version prints 'vbic MAJOR.MINOR.PATCH'" "[[ '$version' =~ ^vbic\ [0-9]+\.[0-9]+\.[0-9]+$ ]]"

"$maker" half_cylinder "$work/c.ply" 20000 1 0 3 || { echo "cannot make a cloud"; exit 1; }
"$vbic" project --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve circle:r=0.1 \
  --samples 50 --out "$work/p.csv" 2>"$work/err"; rc=$?
check "a good run exits 0" "[ $rc -eq 0 ]"
check "header is exact" "[ \"\$(head -1 $work/p.csv)\" = 'k,theta,des_x,des_y,des_z,foot_x,foot_y,foot_z,normal_x,normal_y,normal_z,normal_sigma_deg,status' ]"
check "one row per sample" "[ \$(wc -l < $work/p.csv) -eq 51 ]"
check "rows are ok" "[ \$(grep -c ',ok$' $work/p.csv) -ge 49 ]"
check "summary on stderr" "grep -q 'ok=' $work/err"

# A failure the input did not cause exits 3, not 2: stdout on a full device, an --out file
# beyond the file size limit (EFBIG, as a full disk; SIGXFSZ ignored so that write() reports it).
good_run=(project --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve circle:r=0.1)
"$vbic" "${good_run[@]}" --samples 50 > /dev/full 2>"$work/err"; rc=$?
check "stdout on a full device: exit 3" "[ $rc -eq 3 ] && grep -q 'I/O error' $work/err"
(trap '' XFSZ; ulimit -f 1; exec "$vbic" "${good_run[@]}" --samples 2000 --out "$work/big.csv") 2>"$work/err"; rc=$?
check "--out beyond the file size limit: exit 3" "[ $rc -eq 3 ] && grep -q 'failed (disk full?)' $work/err"
check "--out beyond the file size limit: nothing left" "[ ! -e $work/big.csv ] && ! ls -a $work | grep -q '^\\.big'"

# Same output on stdout when --out is omitted, and for any thread count.
"$vbic" project --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve circle:r=0.1 \
  --samples 50 --threads 2 > "$work/p2.csv" 2>/dev/null
check "stdout and threads give the same rows" "cmp -s $work/p.csv $work/p2.csv"

echo "precious" > "$work/keep.csv"
expect_error() {  # name, expected message fragment, args...
  local name="$1" fragment="$2"; shift 2
  "$vbic" project "$@" --out "$work/keep.csv" 2>"$work/err" >/dev/null; local code=$?
  check "$name: exit 2" "[ $code -eq 2 ]"
  check "$name: message names the problem" "grep -qi -- \"$fragment\" $work/err"
  check "$name: output untouched" "[ \"\$(cat $work/keep.csv)\" = precious ]"
}
good=(--origin 0,0,0.6 --direction 0,0,-1 --curve circle:r=0.1)
expect_error "missing cloud" "no such file" --cloud "$work/none.ply" "${good[@]}"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n' > "$work/bad.ply"
expect_error "malformed ply" "bad.ply" --cloud "$work/bad.ply" "${good[@]}"
printf '1 2 3\n4 5\n' > "$work/bad.xyz"
expect_error "malformed xyz" "line 2" --cloud "$work/bad.xyz" "${good[@]}"
expect_error "unknown curve" "spiral" --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve spiral:r=1
expect_error "bad curve key" "radius" --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve circle:radius=1
expect_error "bad vector" "--origin" --cloud "$work/c.ply" --origin 0,0 --direction 0,0,-1 --curve circle:r=0.1
expect_error "nan vector" "finite" --cloud "$work/c.ply" --origin 0,nan,0 --direction 0,0,-1 --curve circle:r=0.1
expect_error "zero direction" "direction" --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,0 --curve circle:r=0.1
expect_error "missing polyline" "nope.csv" --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve polyline:$work/nope.csv
# An origin or curve far beyond any scene is refused by the library's coordinate bound (1e6 m).
expect_error "overflowing curve" "finite origin within" --cloud "$work/c.ply" --origin 1.7976931348623157e308,0,0 --direction 0,0,-1 --curve circle:r=1
expect_error "huge curve" "at most 1e6" --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve circle:r=1e300
expect_error "unknown method" "method" --cloud "$work/c.ply" "${good[@]}" --method magic
# Clouds that once crashed the projector (SIGSEGV) or were misread as one vertex.
printf '0 0 0\n' > "$work/one.xyz"
expect_error "one point" "1 point(s), fewer than min_points = 10" --cloud "$work/one.xyz" "${good[@]}"
printf '0 0 0\n0.01 0 0\n' > "$work/two.xyz"
expect_error "two points" "2 point(s), fewer than min_points = 10" --cloud "$work/two.xyz" "${good[@]}"
printf '0 0 0\n1e308 0 0\n' > "$work/huge.xyz"
expect_error "a 1e308 coordinate" "point 1 (1e+308, 0, 0) is beyond the coordinate bound" --cloud "$work/huge.xyz" "${good[@]}"
for count in 1e3 1,2 1e-320; do
  printf 'ply\nformat ascii 1.0\nelement vertex %s\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n' \
    "$count" > "$work/count.ply"
  expect_error "element vertex $count" "the count '$count' is not a whole number (header line 3" --cloud "$work/count.ply" "${good[@]}"
done
printf 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1e308\nDATA ascii\n0 0 0\n' > "$work/points.pcd"
expect_error "POINTS 1e308" "POINTS value '1e308' is not a whole number (header line 4)" --cloud "$work/points.pcd" "${good[@]}"
printf 'FIELDS x y z\nSIZE 4 abc 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n0 0 0\n' > "$work/size.pcd"
expect_error "SIZE abc" "SIZE value 'abc' is not a whole number (header line 2)" --cloud "$work/size.pcd" "${good[@]}"

printf 'x,y\n0,0\n0.1,0\n0.1,0.1\n' > "$work/path.csv"
"$vbic" project --cloud "$work/c.ply" --origin 0,0,0.6 --direction 0,0,-1 --curve "polyline:$work/path.csv" \
  --spacing 0.01 --method dp --out "$work/poly.csv" 2>/dev/null
check "polyline with the paper's DP" "[ \$(grep -c ',ok$' $work/poly.csv) -ge 19 ]"
[ $fail -eq 0 ] && echo "cli: all checks passed"
exit $fail

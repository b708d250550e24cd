#!/usr/bin/env bash
# tools/paper_figures.sh --quick: the five figures are written, are PNGs of the size they are
# drawn at, and the errors they print are those of the runs' metrics.json and of the programs'
# own tables (paper_projection's fig4_summary.csv and fig5 traces, run_footpoint_errors).
# Usage: paper_figures_test.sh SOURCE_DIR VBIC PAPER_PROJECTION RUN_FOOTPOINT_ERRORS
set -u
src=$1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
VBIC=$2 PAPER_PROJECTION=$3 RUN_FOOTPOINT_ERRORS=$4 bash "$src/tools/paper_figures.sh" "$work/out" --quick \
  > "$work/stdout" 2> "$work/stderr"
rc=$?
if [ $rc -ne 0 ]; then
  echo "FAIL: paper_figures.sh --quick exited $rc"; cat "$work/stderr"; exit 1
fi
/usr/bin/python3 - "$work/out" <<'EOF'
import csv, json, math, os, struct, sys
out = sys.argv[1]
failed = []
def check(name, ok, detail=""):
    print(("ok: " if ok else "FAIL: ") + name + ("" if ok else f" ({detail})"))
    if not ok:
        failed.append(name)

# Sizes at 80 dpi (tools/paper_figures.py): figsize × 80, in the quick layout (6 Fig. 4 cases,
# two Fig. 5 traces, one run for Figs. 6-8).
expected = {"fig4": (1280, 912), "fig5": (1440, 864), "fig6": (1120, 480), "fig7": (600, 800), "fig8": (600, 760)}
for name, (w, h) in expected.items():
    path = os.path.join(out, name + ".png")
    if not os.path.exists(path):
        check(f"{name}.png written", False, "missing")
        continue
    head = open(path, "rb").read(24)
    check(f"{name}.png is a PNG", head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", head[:16])
    size = struct.unpack(">II", head[16:24])
    check(f"{name}.png is {w}x{h}", size == (w, h), size)
    check(f"{name}.png under 300 kB", os.path.getsize(path) < 300_000, os.path.getsize(path))

summary = json.load(open(os.path.join(out, "summary.json")))
figs = {f["figure"]: f for f in summary["figures"]}
check("summary.json holds every figure", sorted(figs) == sorted(expected), sorted(figs))

def close(a, b, tol):
    return a is not None and b is not None and math.isfinite(a) and math.isfinite(b) and abs(a - b) <= tol

# Fig. 4: what the panels print against paper_projection's own summary (computed in C++).
table = {(r["case"], r["method"]): r for r in csv.DictReader(open(os.path.join(out, "data", "fig4_summary.csv")))}
panels = figs["fig4"]["panels"]
check("fig4: a panel per case and method", len(panels) == len(table) == 12, len(panels))
for p in panels:
    r = table[(p["case"], p["method"])]
    key = f"fig4 {p['case']} {p['method']}"
    check(f"{key}: ok count", p["ok"] == int(r["ok"]) and p["samples"] == int(r["samples"]), (p["ok"], r["ok"]))
    for mine, theirs in (("rms_along_ray_mm", "rms_along_ray_mm"), ("max_along_ray_mm", "max_along_ray_mm"),
                         ("normal_mean_deg", "normal_mean_deg"), ("normal_max_deg", "normal_max_deg")):
        check(f"{key}: {mine}", close(p[mine], float(r[theirs]), 2e-5), (p[mine], r[theirs]))

# Fig. 5: the traces' points add up, no back-side point survives, and the printed errors are
# the footpoints' (fig5*_summary.csv).
for t in figs["fig5"]["traces"]:
    tag = "" if t["tag"] == "default" else "_" + t["tag"].lstrip("_")
    s = next(csv.DictReader(open(os.path.join(out, "data", f"fig5{tag}_summary.csv"))))
    key = f"fig5 {t['tag']}"
    check(f"{key}: the cuts account for every cylinder point", sum(t["cuts"].values()) == t["cylinder_points"], t["cuts"])
    check(f"{key}: C_k at j = 1 is the cylinder", t["working_points"][0] == t["cylinder_points"], t["working_points"])
    check(f"{key}: the cylinder holds back-side points, none kept", t["back_side_points"] > 0 and t["back_side_kept"] == 0,
          (t["back_side_points"], t["back_side_kept"]))
    check(f"{key}: dp ok", t["dp_status"] == "ok" == s["dp_status"], t["dp_status"])
    check(f"{key}: dp error", close(t["dp_error_mm"], (float(s["dp_t"]) - float(s["true_t"])) * 1e3, 1e-5),
          (t["dp_error_mm"], s["dp_t"], s["true_t"]))

# Figs. 6-8: the footpoint, normal and camera errors they print against metrics.json. The plan's
# footpoints come from footpoints.ply (floats), so the RMS agrees to a fraction of a micrometre.
run = os.path.join(out, "runs", "quick_half_cylinder")
m = json.load(open(os.path.join(run, "metrics.json")))
for fig in ("fig6", "fig7"):
    r = figs[fig]["runs"][0]
    check(f"{fig}: footpoint RMS = metrics.json", close(r["footpoint_rms_mm"], m["planning"]["footpoint_rmse_m"] * 1e3, 1e-3),
          (r["footpoint_rms_mm"], m["planning"]["footpoint_rmse_m"]))
    check(f"{fig}: normal error = metrics.json", close(r["normal_mean_deg"], m["planning"]["normal_mean_err_deg"], 1e-3),
          (r["normal_mean_deg"], m["planning"]["normal_mean_err_deg"]))
r = figs["fig8"]["runs"][0]
check("fig8: ATE = metrics.json", close(r["ate_mm"], m["mapping"]["ate_rmse_m"] * 1e3, 1e-3), (r["ate_mm"], m["mapping"]["ate_rmse_m"]))
check("fig8: one estimate per tracked frame", r["frames"] == m["state"]["camera_frames"] - m["mapping"]["frames_lost"],
      (r["frames"], m["state"]["camera_frames"]))
sys.exit(1 if failed else 0)
EOF

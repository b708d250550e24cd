#!/usr/bin/python3
"""The seed paper's Figs. 4-8 drawn from vbic's outputs, with the ground truth the paper lacked
(tools/paper_figures.sh runs the programs and calls this; docs/paper.md shows the result).

    paper_figures.py fig4 DATA_DIR OUT.png        curves on analytic surfaces, fit vs dp
    paper_figures.py fig5 DATA_DIR OUT.png        one dp footpoint, its cylinder and iterations
    paper_figures.py fig6 RUN_DIR ERRORS.csv OUT.png               scene and projection
    paper_figures.py fig7 OUT.png NAME RUN_DIR ERRORS.csv [...]    projections with errors
    paper_figures.py fig8 OUT.png NAME RUN_DIR [...]               camera position vs truth

Each command prints one JSON line of the numbers its figure shows (the script collects them in
summary.json; tests/tools/paper_figures_test.sh checks them against metrics.json and the
programs' own tables). Figures are written to a temporary name and renamed.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import colors  # noqa: E402

DPI = 80
ERR_MAX_MM = 3.0  # colour scale of footpoint errors; larger ones saturate (marked in the colour bar)


def read_ply_xyz(path):
    """x, y, z of a binary little-endian PLY as vbic writes it (float or double coordinates,
    possibly with more properties after them)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    if "format ascii 1.0" in header:
        count = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
        rows = data[end:].decode("ascii").split("\n")[:count]
        return np.array([r.split()[:3] for r in rows], dtype=float).reshape(-1, 3)
    count = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
    sizes = {"float": 4, "double": 8, "int": 4, "uchar": 1, "uint": 4, "float32": 4, "float64": 8, "uint8": 1}
    kinds = {"float": "<f4", "double": "<f8", "int": "<i4", "uchar": "u1", "uint": "<u4", "float32": "<f4",
             "float64": "<f8", "uint8": "u1"}
    fields = []
    in_vertex = False
    for line in header:
        if line.startswith("element"):
            in_vertex = line.startswith("element vertex")
        elif line.startswith("property") and in_vertex:
            _, kind, name = line.split()
            fields.append((name, kinds[kind]))
    dtype = np.dtype(fields)
    rec = np.frombuffer(data[end:end + dtype.itemsize * count], dtype=dtype)
    return np.stack([rec["x"], rec["y"], rec["z"]], axis=1).astype(float)


def subsample(points, n, seed=0):
    if len(points) <= n:
        return points
    return points[np.random.default_rng(seed).choice(len(points), n, replace=False)]


def rows_of(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def vec(rows, prefix):
    return np.array([[float(r[prefix + a]) for a in "xyz"] for r in rows]).reshape(-1, 3)


def save(fig, path):
    fig.tight_layout()
    tmp = os.path.join(os.path.dirname(os.path.abspath(path)), "." + os.path.basename(path) + ".tmp.png")
    fig.savefig(tmp, dpi=DPI)
    os.replace(tmp, path)
    plt.close(fig)


def equal_box(ax, pts):
    ax.set_box_aspect(np.ptp(pts, axis=0) + 1e-3)


ERR_CMAP = plt.get_cmap("viridis").with_extremes(over="tab:red")
ERR_NORM = colors.Normalize(0.0, ERR_MAX_MM)


# --- Fig. 4 ---------------------------------------------------------------------------------

def fig4(data, out):
    summary = rows_of(os.path.join(data, "fig4_summary.csv"))
    cases = list(dict.fromkeys(r["case"] for r in summary))
    methods = list(dict.fromkeys(r["method"] for r in summary))
    ncols = 2 * len(methods) if len(cases) > 1 else len(methods)
    per_row = ncols // len(methods)
    nrows = math.ceil(len(cases) / per_row)
    fig = plt.figure(figsize=(4.0 * ncols, 3.6 * nrows + 0.6))
    shown = []
    for i, case in enumerate(cases):
        cloud = subsample(read_ply_xyz(os.path.join(data, f"fig4_{case}_cloud.ply")), 3000)
        for j, method in enumerate(methods):
            rows = rows_of(os.path.join(data, f"fig4_{case}_{method}.csv"))
            ok = [r for r in rows if r["status"] == "ok" and r["err_along_ray_mm"] != "nan"]
            err = np.array([float(r["err_along_ray_mm"]) for r in ok])
            nerr = np.array([float(r["normal_err_deg"]) for r in ok])
            des, foot = vec(rows, "des_"), vec(ok, "foot_")
            bad = [r for r in rows if r["status"] != "ok"]
            stats = {"case": case, "method": method, "samples": len(rows), "ok": len(ok),
                     "rms_along_ray_mm": float(np.sqrt(np.mean(err ** 2))) if len(err) else None,
                     "max_along_ray_mm": float(np.max(np.abs(err))) if len(err) else None,
                     "normal_mean_deg": float(np.mean(nerr)) if len(nerr) else None,
                     "normal_max_deg": float(np.max(nerr)) if len(nerr) else None}
            shown.append(stats)
            ax = fig.add_subplot(nrows, ncols, (i // per_row) * ncols + (i % per_row) * len(methods) + j + 1,
                                 projection="3d")
            ax.scatter(*cloud.T, s=0.8, c="0.62", marker="o", linewidths=0, depthshade=False)
            ax.plot(*des.T, color="tab:green", lw=1.2)
            if len(foot):
                ax.scatter(*foot.T, s=5, c=np.abs(err), cmap=ERR_CMAP, norm=ERR_NORM, depthshade=False)
            if bad:
                t = vec(bad, "true_")
                t = t[np.isfinite(t).all(axis=1)]
                if len(t):
                    ax.scatter(*t.T, s=14, marker="x", c="k", depthshade=False)
            equal_box(ax, np.vstack([cloud, des]))
            ax.view_init(elev=22, azim=-60)
            ax.set_axis_off()  # the panes and grids of 12 panels weigh more than the data
            cond = next(r["condition"] for r in summary if r["case"] == case)
            ax.set_title(f"{case} · {method} ({cond})\nok {len(ok)}/{len(rows)}, RMS {stats['rms_along_ray_mm']:.2f} mm, "
                         f"max {stats['max_along_ray_mm']:.2f} mm, normal {stats['normal_mean_deg']:.2f}°", fontsize=8)
    cax = fig.add_axes([0.25, 0.055, 0.5, 0.015])
    fig.colorbar(plt.cm.ScalarMappable(norm=ERR_NORM, cmap=ERR_CMAP), cax=cax, orientation="horizontal", extend="max",
                 label="|footpoint error along the ray| against the true surface (mm); x: no ok footpoint")
    fig.suptitle("Fig. 4: desired curves (green) projected onto noisy clouds with density changes and outliers, "
                 "vbic's fit vs the paper's dp", fontsize=11)
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.1, top=0.9, wspace=0.05, hspace=0.25)
    tmp = os.path.join(os.path.dirname(os.path.abspath(out)), "." + os.path.basename(out) + ".tmp.png")
    fig.savefig(tmp, dpi=DPI)
    os.replace(tmp, out)
    plt.close(fig)
    print(json.dumps({"figure": "fig4", "png": os.path.basename(out), "panels": shown}))


# --- Fig. 5 ---------------------------------------------------------------------------------

STYLES = {"kept": ("tab:green", "o", "kept: the footpoint's set C_k"),
          "weight": ("tab:orange", "s", "removed by eq. (6), α_i < α_lim"),
          "distance": ("tab:red", "^", "removed by the back-side cut"),
          "weight_and_distance": ("darkred", "v", "removed by both")}


def fig5_row(axes, data, tag, cloud, letter):
    s = rows_of(os.path.join(data, f"fig5{tag}_summary.csv"))[0]
    pts = rows_of(os.path.join(data, f"fig5{tag}_points.csv"))
    its = rows_of(os.path.join(data, f"fig5{tag}_iterations.csv"))
    start = np.array([float(s["start_" + a]) for a in "xyz"])
    d = np.array([float(s["dir_" + a]) for a in "xyz"])
    rho = float(s["cylinder_radius_m"])
    # The ray runs along −z: draw x (across the ray) against z (along it), in the slab around y.
    slab = cloud[np.abs(cloud[:, 1] - start[1]) < 0.01]
    xyz = vec(pts, "")
    cut = [r["cut"] for r in pts]
    back = xyz[:, 2] < 0
    true_z = start[2] + float(s["true_t"]) * d[2]
    fit_z = start[2] + float(s["fit_t"]) * d[2] if s["fit_status"] == "ok" else float("nan")
    test_z = [float(r["test_z"]) for r in its]
    proj_z = [float(r["proj_z"]) for r in its]
    removed = np.array([int(r["removed_after"]) for r in pts])
    rmm = rho * 1e3

    ax = axes[0]
    ax.scatter(slab[:, 0], slab[:, 2], s=0.5, c="0.65", label=f"cloud, |y − y₀| < 1 cm (of {len(cloud)} points)")
    ax.axvspan(start[0] - rho, start[0] + rho, color="tab:blue", alpha=0.2, label=f"selection cylinder, ρ = {rmm:.1f} mm")
    ax.plot([start[0]] * 2, [start[2], -0.2], color="tab:blue", lw=0.8, ls="--")
    ax.plot(start[0], start[2], "k*", ms=10, label="ξ_des (curve sample)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m), across the ray")
    ax.set_ylabel("z (m), along the ray (n̂ = −z)")
    ax.set_title(f"({letter}1) the pipe's section, the cylinder ρ = {rmm:.1f} mm", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")

    def draw_points(ax, xs, zs, mask=None, legend=True):
        for name, (c, m, label) in STYLES.items():
            sel = np.array([k == name for k in cut]) & (mask if mask is not None else True)
            if sel.any():
                ax.scatter(xs[sel], zs[sel], s=18, c=c, marker=m, label=f"{label} ({int(sel.sum())})" if legend else None,
                           zorder=3, edgecolors="none")

    ax = axes[1]
    across = (xyz[:, 0] - start[0]) * 1e3
    draw_points(ax, across, xyz[:, 2])
    ax.axvspan(-rmm, rmm, color="tab:blue", alpha=0.1)
    for j, (tz, pz) in enumerate(zip(test_z, proj_z), start=1):
        x = -rmm + 2 * rmm * j / (len(its) + 1)  # one arrow per iteration, side by side
        ax.annotate("", xy=(x, pz), xytext=(x, tz), arrowprops=dict(arrowstyle="->", color="k", lw=1.0))
        ax.plot(x, tz, "k*", ms=6)
        ax.text(x, tz, f" {j}", fontsize=7, va="bottom")
    ax.axhline(true_z, color="k", lw=0.5, ls=":")
    ax.set_xlim(-1.3 * rmm, 1.3 * rmm)
    ax.set_ylim(-0.2, start[2] + 0.05)
    ax.set_xlabel("across the ray (mm)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"({letter}2) C_k at j = 1: {len(pts)} points, {int(back.sum())} on the back;\n"
                 "arrows: ξ_test → ξ_proj of iteration j", fontsize=10)
    ax.legend(fontsize=6, loc="upper right")

    ax = axes[2]
    front = ~back
    # The front face's points by the iteration they left at (colour) and the cut (marker).
    along = (xyz[:, 2] - true_z) * 1e3
    draw_points(ax, across, along, front, legend=False)
    for j in sorted(set(removed[front & (removed > 0)])):
        sel = front & (removed == j)
        ax.scatter(across[sel], along[sel], s=60, facecolors="none", edgecolors=plt.cm.plasma(j / (len(its) + 1)),
                   lw=0.8, label=f"left after j = {j} ({int(sel.sum())})")
    for j, pz in enumerate(proj_z, start=1):
        if abs(pz - true_z) < 0.02:
            ax.axhline((pz - true_z) * 1e3, color="tab:purple", lw=0.7, ls="--")
            ax.text(1.25 * rmm, (pz - true_z) * 1e3, f"ξ_proj {j}", fontsize=6, va="bottom", ha="right", color="tab:purple")
    ax.axhline(0, color="k", lw=1, label="true surface on the ray")
    if math.isfinite(fit_z):
        ax.axhline((fit_z - true_z) * 1e3, color="tab:cyan", lw=1, ls="-.", label=f"fit's footpoint: {(fit_z - true_z) * 1e3:+.2f} mm")
    ax.set_xlim(-1.3 * rmm, 1.3 * rmm)
    ax.set_xlabel("across the ray (mm)")
    ax.set_ylabel("z − z of the true crossing (mm)")
    dp_along = (float(s["dp_t"]) - float(s["true_t"])) * 1e3  # along the ray: > 0 behind the surface
    fit_along = (float(s["fit_t"]) - float(s["true_t"])) * 1e3
    where = "behind" if dp_along > 0 else "in front of"
    ax.set_title(f"({letter}3) front face: dp {s['dp_status']}, {abs(dp_along):.2f} mm {where} the true surface,\n"
                 f"the mean of {s['dp_points_used']} points after {s['dp_iterations']} iterations", fontsize=10)
    ax.legend(fontsize=6, loc="lower left")

    ax = axes[3]
    j = np.arange(1, len(its) + 1)
    ax.bar(j, [int(r["working_points"]) for r in its], color="tab:green", alpha=0.5, label="|C_k| at the start of j")
    ax.set_xlabel("iteration j")
    ax.set_ylabel("|C_k|")
    ax.set_xticks(j)
    ax2 = ax.twinx()
    step = [abs(p - t) for p, t in zip(proj_z, test_z)]
    ax2.semilogy(j, step, "ko-", label="|ξ_proj − ξ_test| (m)")
    ax2.semilogy(j, [float(r["epsilon_m"]) for r in its], "b--", label="ε = max(tol, σ/√|C_k|) (m)")
    dl = [float(r["distance_limit_m"]) for r in its]
    ax2.semilogy(j, [x if math.isfinite(x) else np.nan for x in dl], "r^:", label="back-side distance cut (m)")
    ax2.set_ylabel("m")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    ax.set_title(f"({letter}4) the working set shrinking, the step against ε", fontsize=10)
    counts = {k: cut.count(k) for k in STYLES}
    return {"tag": tag or "default", "cylinder_radius_mm": rmm, "cylinder_points": len(pts),
            "back_side_points": int(back.sum()), "back_side_kept": int(sum(1 for k, b in zip(cut, back) if b and k == "kept")),
            "cuts": counts, "iterations": len(its), "working_points": [int(r["working_points"]) for r in its],
            "dp_status": s["dp_status"], "dp_error_mm": dp_along, "fit_error_mm": fit_along}


def fig5(data, out):
    cloud = read_ply_xyz(os.path.join(data, "fig5_cloud.ply"))
    tags = [t for t in ("", "_wide") if os.path.exists(os.path.join(data, f"fig5{t}_summary.csv"))]
    fig, axes = plt.subplots(len(tags), 4, figsize=(18, 5.4 * len(tags)), squeeze=False,
                             gridspec_kw={"width_ratios": [1.3, 1.0, 1.3, 1.2]})
    rows = [fig5_row(axes[i], data, t, cloud, "ab"[i]) for i, t in enumerate(tags)]
    fig.suptitle("Fig. 5: the paper's dp for one footpoint on a pipe (σ = 1 mm), (a) with its default cylinder, "
                 "(b) with a 2 cm one: the cylinder holds both faces,\nthe back side is cut, eqs. (3)-(6) settle on the "
                 "front", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    tmp = os.path.join(os.path.dirname(os.path.abspath(out)), "." + os.path.basename(out) + ".tmp.png")
    fig.savefig(tmp, dpi=DPI)
    os.replace(tmp, out)
    plt.close(fig)
    print(json.dumps({"figure": "fig5", "png": os.path.basename(out), "traces": rows}))


# --- Figs. 6 and 7 --------------------------------------------------------------------------

def run_numbers(run, errors_csv):
    m = json.load(open(os.path.join(run, "metrics.json")))
    rows = rows_of(errors_csv)
    ok = [r for r in rows if r["status"] == "0"]
    err = np.array([float(r["err_mm"]) for r in ok])
    nerr = np.array([float(r["normal_err_deg"]) for r in ok])
    return m, rows, ok, err, nerr


def projection_axes(ax, run, errors_csv, title):
    m, rows, ok, err, nerr = run_numbers(run, errors_csv)
    # The planner projects onto the feature map (bundle-adjusted) and fills its holes from the
    # dense stereo cloud (autonomy/plan_phase.cpp): both drawn, the map on top.
    dense_path = os.path.join(run, "dense.ply")
    fmap = read_ply_xyz(os.path.join(run, "map.ply"))
    dense = read_ply_xyz(dense_path) if os.path.exists(dense_path) else np.zeros((0, 3))
    proj = rows_of(os.path.join(run, "projected.csv"))
    proj_ok = [r for r in proj if r["status"] == "ok"]
    des, pfoot = vec(proj, "des_"), vec(proj_ok, "foot_")
    foot, normal = vec(ok, ""), np.array([[float(r["n" + a]) for a in "xyz"] for r in ok]).reshape(-1, 3)
    # The curve plane is far from the target (0.7 m): drawn moved along n̂ to 8 cm before the
    # nearest footpoint, as the paper draws it in a plane at the tool.
    n_hat = pfoot[0] - vec(proj_ok[:1], "des_")[0]
    n_hat /= np.linalg.norm(n_hat)
    shift = (np.min((pfoot - vec(proj_ok, "des_")) @ n_hat) - 0.08) * n_hat
    des = des + shift
    # The cloud near the curve: what the planner's projection saw.
    lo, hi = foot.min(axis=0) - 0.06, foot.max(axis=0) + 0.06
    inside = lambda c: c[((c > lo) & (c < hi)).all(axis=1)]  # noqa: E731
    near_dense, near_map = subsample(inside(dense), 4000), inside(fmap)
    near = np.vstack([near_dense, near_map])
    ax.scatter(*near_dense.T, s=0.8, c="0.75", marker="o", linewidths=0, depthshade=False,
               label=f"dense cloud ({len(dense)} points; {m['planning']['from_dense']} footpoints from it)")
    ax.scatter(*near_map.T, s=2.5, c="0.3", marker="o", linewidths=0, depthshade=False,
               label=f"feature map, the planner's cloud ({len(fmap)} points)")
    ax.plot(*des.T, color="tab:green", lw=1.5, label="desired curve γ_d (its plane moved to 8 cm before the surface)")
    for k in range(0, len(proj), max(1, len(proj) // 10)):
        r = proj[k]
        if r["status"] == "ok":
            a = np.array([float(r["des_" + c]) for c in "xyz"]) + shift
            b = np.array([float(r["foot_" + c]) for c in "xyz"])
            ax.plot(*np.stack([a, b]).T, color="tab:green", lw=0.5, ls=":")
    sc = ax.scatter(*foot.T, s=9, c=err, cmap=ERR_CMAP, norm=colors.Normalize(0, max(2.0, float(err.max()))),
                    depthshade=False, label="projected curve γ_p (plan), by error")
    every = max(1, len(foot) // 25)
    ax.quiver(*foot[::every].T, *normal[::every].T, length=0.03, color="tab:red", lw=0.8, label="normals n_p")
    equal_box(ax, np.vstack([near, des, foot]))
    ax.view_init(elev=18, azim=-150)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.set_zlabel("z (m)", fontsize=8)
    ax.tick_params(labelsize=6)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title, fontsize=9)
    return sc, m, ok, err, nerr


def numbers(name, m, ok, err, nerr):
    p = m["planning"]
    return {"name": name, "status": m["status"], "footpoints_ok": len(ok),
            "footpoint_rms_mm": float(np.sqrt(np.mean(err ** 2))), "footpoint_max_mm": float(err.max()),
            "normal_mean_deg": float(np.mean(nerr)), "normal_max_deg": float(nerr.max()),
            "metrics_footpoint_rmse_mm": p["footpoint_rmse_m"] * 1e3, "metrics_normal_mean_err_deg": p["normal_mean_err_deg"],
            "ok_fraction": p["ok_fraction"], "dense_points": m["mapping"]["dense_points"],
            "map_points": m["mapping"]["map_points"], "map_median_err_mm": m["mapping"]["map_median_err_m"] * 1e3}


def fig6(run, errors_csv, out):
    fig = plt.figure(figsize=(14, 6))
    ax = fig.add_subplot(1, 2, 1)
    scene = os.path.join(run, "figures", "third_person.png")
    if os.path.exists(scene):
        ax.imshow(mpimg.imread(scene))
    else:
        ax.text(0.5, 0.5, "no third_person.png in the run", ha="center")
    ax.axis("off")
    ax.set_title("(a) the robot and the target in the simulator (third-person render)", fontsize=10)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    m0, _, ok0, err0, nerr0 = run_numbers(run, errors_csv)
    title = (f"(b) the plan: {len(ok0)} footpoints, RMS {np.sqrt(np.mean(err0 ** 2)):.2f} mm "
             f"from the true surface, normals {np.mean(nerr0):.2f}°")
    sc, m, ok, err, nerr = projection_axes(ax3, run, errors_csv, title)
    fig.colorbar(sc, ax=ax3, shrink=0.6, label="footpoint distance to the true surface (mm)")
    fig.suptitle(f"Fig. 6: {os.path.basename(os.path.normpath(run))} (vbic run, {m['status']})", fontsize=11)
    save(fig, out)
    print(json.dumps({"figure": "fig6", "png": os.path.basename(out), "runs": [numbers(os.path.basename(os.path.normpath(run)), m, ok, err, nerr)]}))


def fig7(out, runs):
    fig = plt.figure(figsize=(7.5 * len(runs), 10))
    shown = []
    for i, (name, run, errors_csv) in enumerate(runs):
        ax3 = fig.add_subplot(2, len(runs), i + 1, projection="3d")
        sc, m, ok, err, nerr = projection_axes(ax3, run, errors_csv, f"({'ab'[i]}) {name}")
        fig.colorbar(sc, ax=ax3, shrink=0.6, label="footpoint error (mm)")
        ax = fig.add_subplot(2, len(runs), len(runs) + i + 1)
        k = np.array([int(r["sample"]) for r in ok])
        ax.plot(k, err, "o-", ms=2.5, color="tab:blue", label="footpoint distance to the true surface (mm)")
        ax.set_xlabel("curve sample")
        ax.set_ylabel("mm", color="tab:blue")
        ax2 = ax.twinx()
        ax2.plot(k, nerr, "s-", ms=2.5, color="tab:red", label="normal error (°)")
        ax2.set_ylabel("deg", color="tab:red")
        n = numbers(name, m, ok, err, nerr)
        shown.append(n)
        ax.set_title(f"{name}: RMS {n['footpoint_rms_mm']:.2f} mm (metrics.json {n['metrics_footpoint_rmse_mm']:.2f}), "
                     f"max {n['footpoint_max_mm']:.2f} mm;\nnormals mean {n['normal_mean_deg']:.2f}° "
                     f"(metrics.json {n['metrics_normal_mean_err_deg']:.2f}°), max {n['normal_max_deg']:.2f}°", fontsize=9)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    fig.suptitle("Fig. 7: the projected curve (plan) and its normals on the mapped cloud, against the true target", fontsize=11)
    save(fig, out)
    print(json.dumps({"figure": "fig7", "png": os.path.basename(out), "runs": shown}))


# --- Fig. 8 ---------------------------------------------------------------------------------

def read_tum(path):
    data = np.loadtxt(path, ndmin=2) if os.path.getsize(path) > 0 else np.zeros((0, 8))
    return data[:, 0], data[:, 1:4]


def fig8(out, runs):
    fig, axes = plt.subplots(4, len(runs), figsize=(7.5 * len(runs), 9.5), sharex="col", squeeze=False)
    shown = []
    for i, (name, run) in enumerate(runs):
        m = json.load(open(os.path.join(run, "metrics.json")))
        t_true, p_true = read_tum(os.path.join(run, "trajectory_true.txt"))
        t_est, p_est = read_tum(os.path.join(run, "trajectory_estimated.txt"))
        # Each estimate beside the true pose of its frame (same timestamp, to the file's precision).
        idx = np.array([int(np.argmin(np.abs(t_true - t))) for t in t_est], dtype=int)
        diff = p_est - p_true[idx]
        err = np.linalg.norm(diff, axis=1)
        for a, axis in enumerate("xyz"):
            ax = axes[a][i]
            ax.plot(t_true, p_true[:, a], color="tab:blue", lw=2, label="true (simulator)")
            ax.plot(t_est, p_est[:, a], "--", color="tab:red", lw=1.4, label="estimated (vbic's feature mapper)")
            ax.set_ylabel(f"{axis} (m)")
            ax.text(0.99, 0.05, f"RMS {1e3 * np.sqrt(np.mean(diff[:, a] ** 2)):.1f} mm", transform=ax.transAxes,
                    ha="right", fontsize=8)
        axes[0][i].legend(fontsize=7, loc="upper left")
        ate = float(np.sqrt(np.mean(err ** 2)))
        axes[0][i].set_title(f"({'ab'[i]}) {name}: camera position during the scan; ATE {1e3 * ate:.1f} mm "
                             f"(metrics.json {1e3 * m['mapping']['ate_rmse_m']:.1f})", fontsize=9)
        axes[3][i].plot(t_est, 1e3 * err, color="k")
        axes[3][i].set_ylabel("|error| (mm)")
        axes[3][i].set_xlabel("mission time (s)")
        per_axis = {axis: float(np.sqrt(np.mean(diff[:, a] ** 2))) * 1e3 for a, axis in enumerate("xyz")}
        shown.append({"name": name, "frames": len(t_est), "ate_mm": ate * 1e3, "max_err_mm": float(err.max()) * 1e3,
                      "rms_per_axis_mm": per_axis, "metrics_ate_mm": m["mapping"]["ate_rmse_m"] * 1e3,
                      "scan_s": float(t_est[-1] - t_est[0]) if len(t_est) else 0.0})
    note = ("Fig. 8: estimated vs true camera position in vbic's default conditions (the simulated, noise-free "
            "stereo camera, the scenario's autonomous scan, vbic's feature mapper registered to the world at the "
            "first camera). The paper's conditions (a real D435 with lens distortion, calibration errors, motion "
            "blur and auto-exposure, a manual flight of about 200 s, ORB-SLAM2; about 10 cm of error, mostly in z) "
            "need sensor models vbic does not have yet (issue 19, section 2): they are not drawn.")
    import textwrap
    lines = textwrap.wrap(note, 95 * len(runs))
    fig.suptitle("\n".join(lines), fontsize=9)
    fig.tight_layout()  # makes room for the suptitle itself
    tmp = os.path.join(os.path.dirname(os.path.abspath(out)), "." + os.path.basename(out) + ".tmp.png")
    fig.savefig(tmp, dpi=DPI)
    os.replace(tmp, out)
    plt.close(fig)
    print(json.dumps({"figure": "fig8", "png": os.path.basename(out), "runs": shown}))


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "fig4":
        fig4(*args)
    elif cmd == "fig5":
        fig5(*args)
    elif cmd == "fig6":
        fig6(*args)
    elif cmd == "fig7":
        fig7(args[0], [tuple(args[k:k + 3]) for k in range(1, len(args), 3)])
    elif cmd == "fig8":
        fig8(args[0], [tuple(args[k:k + 2]) for k in range(1, len(args), 2)])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()

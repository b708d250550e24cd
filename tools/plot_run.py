#!/usr/bin/python3
"""Figures of a `vbic run` output folder (matplotlib), written to RUN/figures/:

  projection.png  the projected curve and normals on the map cloud (the paper's Fig. 7)
  camera.png      estimated vs true camera position during the scan (Fig. 8)
  force.png       normal force vs desired force during contact and slide
  tank.png        the energy tank, the spring and the kinetic energy over the mission
  margin.png      the plan's worst-case rotor margin along the path (envelope.csv), beside the
                  force along the same arc length, and the allocation scale in contact

Usage: plot_run.py RUN_DIR
Each figure is written to a temporary file and renamed, so a figure is never half-written.
"""
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_ascii_ply_xyz(path):
    with open(path) as f:
        count = 0
        for line in f:
            if line.startswith("element vertex"):
                count = int(line.split()[2])
            if line.startswith("end_header"):
                break
        rows = [f.readline().split()[:3] for _ in range(count)]
    return np.array(rows, dtype=float).reshape(-1, 3)


def read_binary_ply_xyz(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    count = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
    double = any(l.startswith("property double x") for l in header)
    dtype, size = ("<f8", 24) if double else ("<f4", 12)
    return np.frombuffer(data[end:end + size * count], dtype=dtype).reshape(count, 3).astype(float)


def read_tum(path):
    data = np.loadtxt(path, ndmin=2) if os.path.getsize(path) > 0 else np.zeros((0, 8))
    return data[:, 0], data[:, 1:4]


def save(fig, out_dir, name):
    os.makedirs(out_dir, exist_ok=True)
    tmp = os.path.join(out_dir, "." + name + ".tmp.png")
    # One layout pass and one draw: bbox_inches="tight" draws every figure twice.
    fig.tight_layout()
    fig.savefig(tmp)
    os.replace(tmp, os.path.join(out_dir, name))
    plt.close(fig)


def projection_figure(run, out):
    ply, dense, table = (os.path.join(run, n) for n in ("map.ply", "dense.ply", "projected.csv"))
    if not (os.path.exists(ply) and os.path.exists(table)):
        return
    # The planner's cloud: the dense one when the run made it, else the feature map.
    cloud = read_binary_ply_xyz(dense) if os.path.exists(dense) else read_ascii_ply_xyz(ply)
    if len(cloud) > 20000:
        cloud = cloud[np.random.default_rng(0).choice(len(cloud), 20000, replace=False)]
    rows = list(csv.DictReader(open(table)))
    ok = [r for r in rows if r["status"] == "ok"]
    des = np.array([[float(r["des_x"]), float(r["des_y"]), float(r["des_z"])] for r in rows])
    foot = np.array([[float(r["foot_x"]), float(r["foot_y"]), float(r["foot_z"])] for r in ok]).reshape(-1, 3)
    normal = np.array([[float(r["normal_x"]), float(r["normal_y"]), float(r["normal_z"])] for r in ok]).reshape(-1, 3)
    fig = plt.figure(figsize=(8, 7), dpi=100)
    ax = fig.add_subplot(projection="3d")
    ax.scatter(cloud[:, 0], cloud[:, 1], cloud[:, 2], s=0.3, c="0.55", alpha=0.4, label="map cloud")
    ax.plot(des[:, 0], des[:, 1], des[:, 2], color="tab:green", lw=2, label="desired curve γ_d")
    if len(foot):
        ax.plot(foot[:, 0], foot[:, 1], foot[:, 2], ".", color="tab:blue", ms=3, label="projected curve γ_p")
        every = max(1, len(foot) // 30)
        ax.quiver(foot[::every, 0], foot[::every, 1], foot[::every, 2], normal[::every, 0], normal[::every, 1],
                  normal[::every, 2], length=0.06, color="tab:red", lw=1, label="normals n_p")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_box_aspect(np.ptp(np.vstack([cloud, des]), axis=0) + 1e-3)
    ax.view_init(elev=20, azim=-150)
    ax.set_title(f"{len(ok)}/{len(rows)} footpoints ok")
    ax.legend(loc="upper left", fontsize=8)
    save(fig, out, "projection.png")


def camera_figure(run, out):
    true_path, est_path = os.path.join(run, "trajectory_true.txt"), os.path.join(run, "trajectory_estimated.txt")
    if not (os.path.exists(true_path) and os.path.exists(est_path)):
        return
    t_true, p_true = read_tum(true_path)
    t_est, p_est = read_tum(est_path)
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), dpi=100, sharex=True)
    for i, name in enumerate("xyz"):
        axes[i].plot(t_true, p_true[:, i], color="0.3", lw=2, label="true")
        axes[i].plot(t_est, p_est[:, i], "--", color="tab:orange", lw=1.5, label="estimated")
        axes[i].set_ylabel(f"{name} (m)")
    if len(t_est):
        err = np.linalg.norm(p_est - np.array([p_true[np.searchsorted(t_true, t)] for t in t_est]), axis=1)
        axes[3].plot(t_est, 1e3 * err, color="tab:red")
    axes[3].set_ylabel("error (mm)")
    axes[3].set_xlabel("time (s)")
    axes[0].legend(fontsize=8)
    axes[0].set_title("camera position: estimated (map frame anchored at the first camera) vs true")
    save(fig, out, "camera.png")


def margin_figure(run, out):
    """The wrench envelope along the path: the plan's margin (chosen and nominal attitude), the
    tool's tilt and roll, and, from log.csv, the force and the allocation scale over the slide."""
    path = os.path.join(run, "envelope.csv")
    if not os.path.exists(path):
        return
    env = list(csv.DictReader(open(path)))
    s = np.array([float(r["arc_length_m"]) for r in env])
    fig, (ax_m, ax_f) = plt.subplots(1, 2, figsize=(12, 4), dpi=100)
    ax_m.plot(s, [float(r["margin_N"]) for r in env], label="planned attitude")
    ax_m.plot(s, [float(r["nominal_margin_N"]) for r in env], "--", label="nominal (normal, user's roll)")
    ax_m.axhline(0.25, color="tab:red", lw=0.8, ls=":", label="asked minimum")
    ax_m.set_xlabel("arc length along the path (m)")
    ax_m.set_ylabel("worst-case rotor margin (N)")
    ax_a = ax_m.twinx()
    ax_a.plot(s, [float(r["tilt_deg"]) for r in env], color="0.5", lw=0.8, label="tilt (deg)")
    ax_a.plot(s, [float(r["normal_pitch_deg"]) for r in env], color="0.7", lw=0.8, ls="-.", label="normal's pitch (deg)")
    ax_a.set_ylabel("deg")
    ax_m.legend(fontsize=8, loc="lower left")
    ax_a.legend(fontsize=8, loc="lower right")
    ax_m.set_title("plan: wrench envelope margin")
    log = os.path.join(run, "log.csv")
    if os.path.exists(log):
        rows = [r for r in csv.DictReader(open(log)) if r["phase"] == "slide"]
        if rows:
            t = np.array([float(r["t"]) for r in rows])
            ax_f.plot(t, [float(r["normal_force"]) for r in rows], label="normal force (true)")
            ax_f.plot(t, [float(r["desired_force"]) for r in rows], "--", label="f_d")
            ax_s = ax_f.twinx()
            ax_s.plot(t, [float(r["allocation_scale"]) for r in rows], color="tab:red", lw=0.8, label="allocation scale")
            ax_s.set_ylim(0, 1.05)
            ax_s.set_ylabel("allocation scale")
            ax_f.set_xlabel("time (s)")
            ax_f.set_ylabel("force (N)")
            ax_f.legend(fontsize=8, loc="lower left")
            ax_s.legend(fontsize=8, loc="lower right")
            ax_f.set_title("slide: force and allocation")
    fig.tight_layout()
    save(fig, out, "margin.png")


def log_figures(run, out):
    path = os.path.join(run, "log.csv")
    if not os.path.exists(path):
        return
    rows = list(csv.DictReader(open(path)))
    t = np.array([float(r["t"]) for r in rows])
    phase = [r["phase"] for r in rows]
    contact = np.array([p in ("contact", "slide") for p in phase])
    if contact.any():
        fig, ax = plt.subplots(figsize=(8, 4), dpi=100)
        ax.plot(t[contact], [float(r["normal_force"]) for r, c in zip(rows, contact) if c], label="normal force (true)")
        ax.plot(t[contact], [float(r["desired_force"]) for r, c in zip(rows, contact) if c], "--", label="desired f_d")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("force (N)")
        ax.legend()
        ax.set_title("contact and slide")
        save(fig, out, "force.png")
    # The tank (≈ 100 J) on its own axis: the robot's energies are a few joules.
    fig, (ax_tank, ax) = plt.subplots(2, 1, figsize=(8, 5), dpi=100, sharex=True)
    ax_tank.plot(t, [float(r["tank_J"]) for r in rows], color="tab:blue")
    ax_tank.axhline(5.0, color="tab:red", lw=0.8, ls="--", label="T_min")
    ax_tank.set_ylabel("tank (J)")
    ax_tank.legend(fontsize=8)
    ax.plot(t, [float(r["spring_J"]) for r in rows], label="spring", color="tab:orange")
    ax.plot(t, [float(r["kinetic_J"]) for r in rows], label="kinetic", color="tab:green")
    for k in range(1, len(rows)):
        if phase[k] != phase[k - 1]:
            for a in (ax_tank, ax):
                a.axvline(t[k], color="0.8", lw=0.8)
            ax.text(t[k], ax.get_ylim()[1] * 0.95, phase[k], rotation=90, fontsize=7, va="top")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("energy (J)")
    ax.legend(fontsize=8)
    save(fig, out, "tank.png")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    out = os.path.join(run, "figures")
    projection_figure(run, out)
    camera_figure(run, out)
    log_figures(run, out)
    margin_figure(run, out)


if __name__ == "__main__":
    main()

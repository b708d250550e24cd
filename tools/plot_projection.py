#!/usr/bin/python3
"""Draws a projected curve and its normals on the cloud (the paper's Fig. 7) with matplotlib.

Usage: plot_projection.py CLOUD.ply PROJECTED.csv OUT.png
CLOUD.ply: a binary little-endian PLY with float x, y, z (as vbic writes); PROJECTED.csv: the
output of `vbic project`.
"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_ply_xyz(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    if "format binary_little_endian 1.0" not in header:
        sys.exit("plot_projection: expected a binary little-endian PLY (as vbic writes)")
    count = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
    return np.frombuffer(data[end:end + 12 * count], dtype="<f4").reshape(count, 3)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    cloud = read_ply_xyz(sys.argv[1])
    rows = list(csv.DictReader(open(sys.argv[2])))
    ok = [r for r in rows if r["status"] == "ok"]
    des = np.array([[float(r["des_x"]), float(r["des_y"]), float(r["des_z"])] for r in rows])
    foot = np.array([[float(r["foot_x"]), float(r["foot_y"]), float(r["foot_z"])] for r in ok])
    normal = np.array([[float(r["normal_x"]), float(r["normal_y"]), float(r["normal_z"])] for r in ok])

    rng = np.random.default_rng(0)
    shown = cloud[rng.choice(len(cloud), size=min(len(cloud), 15000), replace=False)]
    fig = plt.figure(figsize=(9, 7), dpi=110)
    ax = fig.add_subplot(projection="3d")
    ax.scatter(shown[:, 0], shown[:, 1], shown[:, 2], s=0.3, c="0.6", alpha=0.4, label="point cloud")
    ax.plot(des[:, 0], des[:, 1], des[:, 2], color="tab:green", lw=2, label="desired curve γ_d (curve plane)")
    ax.plot(foot[:, 0], foot[:, 1], foot[:, 2], color="tab:blue", lw=2, label="projected curve γ_p")
    every = max(1, len(foot) // 40)
    ax.quiver(foot[::every, 0], foot[::every, 1], foot[::every, 2],
              normal[::every, 0], normal[::every, 1], normal[::every, 2],
              length=0.08, color="tab:red", lw=1, label="surface normals n_p")
    for k in range(0, len(rows), max(1, len(rows) // 12)):  # a few projection rays
        r = rows[k]
        if r["status"] == "ok":
            ax.plot([float(r["des_x"]), float(r["foot_x"])], [float(r["des_y"]), float(r["foot_y"])],
                    [float(r["des_z"]), float(r["foot_z"])], color="tab:green", lw=0.5, ls=":")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_box_aspect(np.ptp(np.vstack([shown, des]), axis=0))
    ax.view_init(elev=28, azim=-60)
    counts = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    ax.set_title("vbic project: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[3])


if __name__ == "__main__":
    main()

"""One picture of a `vbic run` output folder's figures side by side (third-person view, the
projected curve on the map, force against desired force), and its README table row.

    /usr/bin/python3 tools/scenario_figures.py RUN_DIR OUT.png NAME "USAGE TEXT"
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

run, png, name, usage = sys.argv[1:5]
m = json.load(open(os.path.join(run, "metrics.json")))
figures = [("third_person.png", "third-person view"), ("projection.png", "curve on the map"), ("force.png", "force")]
shown = [(f, t) for f, t in figures if os.path.exists(os.path.join(run, "figures", f))]
if shown:
    fig, axes = plt.subplots(1, len(shown), figsize=(5.2 * len(shown), 4.0), dpi=80)
    axes = axes if len(shown) > 1 else [axes]
    for ax, (f, title) in zip(axes, shown):
        ax.imshow(mpimg.imread(os.path.join(run, "figures", f)))
        ax.set_title(f"{name} ({m['status']}): {title}", fontsize=11)
        ax.axis("off")
    fig.tight_layout()
    tmp = png + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, png)


def v(section, key, scale=1.0, fmt="{:.1f}"):
    x = m.get(section, {}).get(key)
    return "—" if x is None else fmt.format(scale * x)


mp = m["mapping"]
print(f"| `{name}` | {m['state_source']} | {m['status']} | {v('mapping', 'ate_rmse_m', 1e3)} | "
      f"{v('mapping', 'map_median_err_m', 1e3)} | {mp['map_points']} / {mp['dense_points']} | "
      f"{v('planning', 'footpoint_rmse_m', 1e3, '{:.2f}')} | {v('planning', 'normal_mean_err_deg', 1, '{:.2f}')} | "
      f"{v('planning', 'ok_fraction', 100)} | {v('interaction', 'contact_fraction', 100)} | "
      f"{v('interaction', 'force_rmse_N', 1, '{:.3f}')} | {v('interaction', 'path_rmse_m', 1e3)} | "
      f"{v('interaction', 'tank_min_J')} | {v('state', 'position_rmse_m', 1e3)} | "
      f"{m['timing']['sim_s']:.0f} s sim; {usage} |")

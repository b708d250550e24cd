#!/usr/bin/python3
"""A campaign's run folders into one table and a summary.

    /usr/bin/python3 tools/campaign/collect.py OUTDIR

Reads every OUTDIR/<name>/metrics.json and, where the drivers wrote them, OUTDIR/jobs/<name>.tsv
(job.sh: the exit code and the manifest line, so that a run that crashed before writing its
metrics is still a row, status `crashed`). Writes into OUTDIR:
- campaign.csv: one row per run: name, scenario, seed, overrides, group, status, failed_phase,
  exit_code, job_wall_s, then every numeric metric of metrics.json flattened
  (`mapping.ate_rmse_m`, `phases.scan.wall_s`, `plant.thrust_scale.3`, ...), empty where null;
- summary.json and summary.md: per group (the scenario and its overrides but the seed) the runs,
  the count of each status, the success rate (status ok), p50 / p95 / max of every metric over
  the runs that have it, and the failures by phase and status;
- figures/: distributions of force RMS error, ATE and footpoint RMS error per group, and the
  failures by phase (matplotlib, headless).
Standard library, numpy and matplotlib only.
"""
import csv
import json
import math
import os
import sys

import numpy as np

HEADLINE = [  # metric, shown as, scale
    ("mapping.ate_rmse_m", "ATE (mm)", 1e3),
    ("mapping.map_median_err_m", "map median (mm)", 1e3),
    ("planning.footpoint_rmse_m", "footpoint RMS (mm)", 1e3),
    ("planning.normal_mean_err_deg", "normal (°)", 1.0),
    ("interaction.force_rmse_N", "force RMS (N)", 1.0),
    ("interaction.contact_fraction", "contact (%)", 100.0),
    ("interaction.path_rmse_m", "path RMS (mm)", 1e3),
    ("interaction.first_touch_peak_N", "touch (N)", 1.0),
    ("timing.wall_s", "wall (s)", 1.0),
]
FIGURES = [("interaction.force_rmse_N", "force RMS error (N)", 1.0, "force_rmse.png"),
           ("mapping.ate_rmse_m", "camera ATE (mm)", 1e3, "ate.png"),
           ("planning.footpoint_rmse_m", "footpoint RMS error (mm)", 1e3, "footpoint_rmse.png")]
ID_COLUMNS = ["name", "scenario", "seed", "overrides", "group", "status", "failed_phase", "exit_code", "job_wall_s"]


def flatten(prefix, value, out):
    """Numbers (and lists of them) of a metrics.json section as dotted keys; null is NaN."""
    if isinstance(value, bool):
        out[prefix] = float(value)
    elif isinstance(value, (int, float)):
        out[prefix] = float(value)
    elif value is None:
        out[prefix] = math.nan
    elif isinstance(value, dict):
        for k, v in value.items():
            flatten(f"{prefix}.{k}", v, out)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            flatten(f"{prefix}.{i}", v, out)


def read_jobs(outdir):
    jobs = {}
    folder = os.path.join(outdir, "jobs")
    if not os.path.isdir(folder):
        return jobs
    for entry in sorted(os.listdir(folder)):
        if not entry.endswith(".tsv"):
            continue
        with open(os.path.join(folder, entry), encoding="utf-8") as f:
            parts = f.read().rstrip("\n").split("\t")
        if len(parts) >= 4:
            fields = parts[3].split()
            jobs[parts[0]] = {"exit_code": int(parts[1]), "job_wall_s": float(parts[2]),
                              "scenario": fields[0], "seed": fields[1] if len(fields) > 1 else "",
                              "overrides": fields[2:]}
    return jobs


def stem(path):
    return os.path.splitext(os.path.basename(path))[0]


def read_run(outdir, name, job):
    """One row: what the run's metrics.json says, or what its job saw when there is none."""
    row = {"name": name, "exit_code": "", "job_wall_s": ""}
    metrics = {}
    path = os.path.join(outdir, name, "metrics.json")
    if job:
        row.update(exit_code=job["exit_code"], job_wall_s=job["job_wall_s"])
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            m = json.load(f)
        overrides = [o for o in m.get("overrides", []) if not o.startswith("seed=")]
        row.update(scenario=stem(m.get("scenario", "")), seed=m.get("seed", ""), overrides=" ".join(overrides),
                   status=m.get("status", ""))
        failed = [p for p in m.get("phases", []) if p.get("status") != "ok"]
        row["failed_phase"] = failed[0]["name"] if failed else ""
        for p in m.get("phases", []):
            flatten(f"phases.{p['name']}", {"wall_s": p.get("wall_s"), "sim_s": _span(p)}, metrics)
        for key, value in m.items():
            if isinstance(value, dict):
                flatten(key, {k: v for k, v in value.items() if k != "preset"}, metrics)
    elif job:  # no metrics.json: the run stopped before writing it (bad input, a crash, a kill)
        row.update(scenario=stem(job["scenario"]), seed=job["seed"], overrides=" ".join(job["overrides"]),
                   status="crashed" if job["exit_code"] != 2 else "bad_input", failed_phase="")
    else:
        return None
    row["group"] = row["scenario"] + (f" [{row['overrides']}]" if row["overrides"] else "")
    return row, metrics


def _span(phase):
    start, end = phase.get("start_s"), phase.get("end_s")
    return None if start is None or end is None else end - start


def percentiles(values):
    v = np.array([x for x in values if not math.isnan(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "p50": None, "p95": None, "max": None}
    return {"n": int(v.size), "p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)),
            "max": float(v.max())}


def summarise(rows, metrics, keys):
    groups = {}
    for row, m in zip(rows, metrics):
        groups.setdefault(row["group"], []).append((row, m))
    out = {}
    for group, members in sorted(groups.items()):
        statuses, failures = {}, {}
        for row, _ in members:
            statuses[row["status"]] = statuses.get(row["status"], 0) + 1
            if row["status"] != "ok":
                phase = row["failed_phase"] or "(no phase)"
                failures.setdefault(phase, {})
                failures[phase][row["status"]] = failures[phase].get(row["status"], 0) + 1
        out[group] = {
            "scenario": members[0][0]["scenario"], "overrides": members[0][0]["overrides"], "runs": len(members),
            "statuses": statuses, "success_rate": statuses.get("ok", 0) / len(members),
            "failures_by_phase": failures,
            "metrics": {k: percentiles([m.get(k, math.nan) for _, m in members]) for k in keys},
        }
    return out


def fmt(value, scale=1.0):
    return "—" if value is None else f"{value * scale:.3g}"


def write_markdown(path, summary, wall):
    lines = ["# Campaign summary", ""]
    if wall:
        lines += [f"{wall.get('runs', '?')} runs, {wall.get('jobs', '?')} at a time, {wall.get('wall_s', '?')} s wall "
                  "(campaign_wall.txt).", ""]
    lines += ["| group | runs | ok (%) | statuses | failures by phase |", "| --- | --- | --- | --- | --- |"]
    for group, g in summary.items():
        statuses = ", ".join(f"{k} {v}" for k, v in sorted(g["statuses"].items()))
        failures = ", ".join(f"{p}: " + ", ".join(f"{s} {n}" for s, n in sorted(by.items()))
                             for p, by in sorted(g["failures_by_phase"].items())) or "—"
        lines.append(f"| `{group}` | {g['runs']} | {100 * g['success_rate']:.0f} | {statuses} | {failures} |")
    lines += ["", "p50 / p95 / max over the runs that have the metric:", "",
              "| group | " + " | ".join(label for _, label, _ in HEADLINE) + " |",
              "| --- |" + " --- |" * len(HEADLINE)]
    for group, g in summary.items():
        cells = []
        for key, _, scale in HEADLINE:
            p = g["metrics"].get(key, {"p50": None, "p95": None, "max": None})
            cells.append(" / ".join(fmt(p[q], scale) for q in ("p50", "p95", "max")))
        lines.append(f"| `{group}` | " + " | ".join(cells) + " |")
    for group, g in summary.items():
        lines += ["", f"## `{group}`: every metric (SI units as in metrics.json)", "",
                  "| metric | n | p50 | p95 | max |", "| --- | --- | --- | --- | --- |"]
        for key, p in g["metrics"].items():
            if p["n"]:
                lines.append(f"| {key} | {p['n']} | {fmt(p['p50'])} | {fmt(p['p95'])} | {fmt(p['max'])} |")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def write_figures(folder, rows, metrics, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(folder, exist_ok=True)
    groups = list(summary)
    for key, label, scale, file in FIGURES:
        fig, ax = plt.subplots(figsize=(7, 0.6 * len(groups) + 1.5))
        for i, group in enumerate(groups):
            v = [m.get(key, math.nan) * scale for r, m in zip(rows, metrics) if r["group"] == group]
            v = [x for x in v if not math.isnan(x)]
            if v:
                ax.boxplot([v], positions=[i], vert=False, widths=0.5, showfliers=False)
                ax.plot(v, np.full(len(v), i) + np.linspace(-0.15, 0.15, len(v)), "o", ms=3, alpha=0.7)
        ax.set_yticks(range(len(groups)), groups, fontsize=7)
        ax.set_xlabel(label)
        ax.set_title(f"{label} per run (the runs that have it)", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(folder, file), dpi=110)
        plt.close(fig)
    phases = sorted({p for g in summary.values() for p in g["failures_by_phase"]})
    fig, ax = plt.subplots(figsize=(7, 3.5))
    if phases:
        bottom = np.zeros(len(phases))
        for group in groups:
            counts = np.array([sum(summary[group]["failures_by_phase"].get(p, {}).values()) for p in phases], float)
            if counts.any():
                ax.bar(phases, counts, bottom=bottom, label=group)
                bottom += counts
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no failures", ha="center", va="center", transform=ax.transAxes)
    ax.set_ylabel("failed runs")
    ax.set_title("failures by phase", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "failures_by_phase.png"), dpi=110)
    plt.close(fig)


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print("usage: collect.py OUTDIR (a campaign's output folder)", file=sys.stderr)
        return 2
    outdir = argv[1]
    jobs = read_jobs(outdir)
    names = set(jobs)
    for entry in os.listdir(outdir):
        if os.path.isfile(os.path.join(outdir, entry, "metrics.json")) and not entry.endswith(".failed"):
            names.add(entry)
    rows, metrics = [], []
    for name in sorted(names):
        got = read_run(outdir, name, jobs.get(name))
        if got:
            rows.append(got[0])
            metrics.append(got[1])
    if not rows:
        print(f"collect.py: no runs in {outdir}", file=sys.stderr)
        return 1
    keys = sorted({k for m in metrics for k in m})
    with open(os.path.join(outdir, "campaign.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(ID_COLUMNS + keys)
        for row, m in zip(rows, metrics):
            w.writerow([row.get(c, "") for c in ID_COLUMNS] +
                       ["" if math.isnan(m.get(k, math.nan)) else repr(m[k]) for k in keys])
    summary = summarise(rows, metrics, keys)
    wall = {}
    wall_file = os.path.join(outdir, "campaign_wall.txt")
    if os.path.isfile(wall_file):
        with open(wall_file, encoding="utf-8") as f:
            wall = dict(line.rstrip("\n").split("\t", 1) for line in f if "\t" in line)
    with open(os.path.join(outdir, "summary.json"), "w", encoding="utf-8") as f:
        json.dump({"runs": len(rows), "campaign": wall, "groups": summary}, f, indent=1)
        f.write("\n")
    write_markdown(os.path.join(outdir, "summary.md"), summary, wall)
    write_figures(os.path.join(outdir, "figures"), rows, metrics, summary)
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"collect.py: {len(rows)} runs ({ok} ok) in {len(summary)} groups -> {outdir}/campaign.csv, summary.md, "
          "summary.json, figures/")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

#!/usr/bin/env bash
# A tiny campaign end to end (tools/campaign): three runs of the quick scenario through GNU
# parallel, two at a time, then the collector. The CSV has a row per run, the summary's numbers
# are the runs' own metrics.json, a curve beside the target counts as a failure of its phase
# (plan, footpoint_not_ok), not a crash. Also: --threads 1 changes no output; the resolved
# scenario runs again; the Slurm array script runs a manifest line with SLURM_* set by hand.
set -u
vbic="$1"; src="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
py=/usr/bin/python3; [ -x "$py" ] || py=python3
tools="$src/tools/campaign"

for f in job.sh run_parallel.sh slurm_array.sbatch; do check "bash -n $f" "bash -n $tools/$f"; done
check "the manifest has 3 runs" "[ \$(bash $tools/job.sh --count $src/tests/campaign/tiny.manifest) -eq 3 ]"
printf '%s\n' "$src/tests/scenario/data/quick_half_cylinder.yaml one" > "$work/bad.manifest"
bash "$tools/run_parallel.sh" "$work/bad.manifest" "$work/bad" -j 2 2> "$work/err"; rc=$?
check "a bad manifest line: refused before any run, exit 2" "[ $rc -eq 2 ] && grep -q 'seed must be' $work/err && [ ! -e $work/bad ]"

if command -v parallel > /dev/null; then
  VBIC="$vbic" bash "$tools/run_parallel.sh" "$src/tests/campaign/tiny.manifest" "$work/c" -j 2 2> "$work/err"; rc=$?
  check "run_parallel.sh exits 0 with a failing run among them" "[ $rc -eq 0 ]"
  check "GNU parallel ran 3 jobs" "[ \$(tail -n +2 $work/c/joblog.tsv | wc -l) -eq 3 ]"
  check "every run recorded" "[ \$(ls $work/c/jobs/*.tsv | wc -l) -eq 3 ]"
  check "each run ran with --threads 1 and the override" \
    "grep -q 'plant.preset=realistic' $work/c/0002-quick_half_cylinder-s2/metrics.json && [ -s $work/c/0002-quick_half_cylinder-s2/scenario.resolved.yaml ]"
  "$py" "$tools/collect.py" "$work/c" > "$work/collect.out" 2>&1; rc=$?
  check "collect.py exits 0" "[ $rc -eq 0 ] || { cat $work/collect.out; false; }"
  for f in campaign.csv summary.md summary.json figures/force_rmse.png figures/ate.png figures/footpoint_rmse.png figures/failures_by_phase.png; do
    check "collect.py writes $f" "[ -s $work/c/$f ]"
  done
  "$py" - "$work/c" > "$work/py.out" 2>&1 <<'PY'; rc=$?
import csv, json, math, os, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "campaign.csv"))))
assert len(rows) == 3, f"{len(rows)} rows"
by = {r["name"]: r for r in rows}
bad = by["0003-quick_half_cylinder-s1"]
assert bad["status"] == "footpoint_not_ok" and bad["failed_phase"] == "plan" and bad["exit_code"] == "1", bad
assert by["0002-quick_half_cylinder-s2"]["seed"] == "2" and by["0002-quick_half_cylinder-s2"]["overrides"] == "plant.preset=realistic"
summary = json.load(open(os.path.join(out, "summary.json")))["groups"]
assert summary["quick_half_cylinder [curve.origin=[0.8,1.5,1.5]]"]["failures_by_phase"] == {"plan": {"footpoint_not_ok": 1}}
assert summary["quick_half_cylinder [curve.origin=[0.8,1.5,1.5]]"]["success_rate"] == 0
for name, group in (("0001-quick_half_cylinder-s1", "quick_half_cylinder"),
                    ("0002-quick_half_cylinder-s2", "quick_half_cylinder [plant.preset=realistic]")):
    m = json.load(open(os.path.join(out, name, "metrics.json")))
    g = summary[group]
    assert g["runs"] == 1 and g["success_rate"] == 1 and g["statuses"] == {"ok": 1}, g
    for section, key in (("mapping", "ate_rmse_m"), ("planning", "footpoint_rmse_m"), ("interaction", "force_rmse_N"),
                         ("interaction", "contact_fraction"), ("timing", "wall_s")):
        p = g["metrics"][f"{section}.{key}"]
        assert p["p50"] == p["p95"] == p["max"] == m[section][key], (group, key, p, m[section][key])
        assert float(by[name][f"{section}.{key}"]) == m[section][key]
print("summary equals the runs' metrics.json")
PY
  check "campaign.csv and summary.json hold the runs' metrics, the failure by its phase" "[ $rc -eq 0 ] || { cat $work/py.out; false; }"
  check "--threads 1 (the campaign's) changes no output" \
    "'$vbic' run $src/tests/scenario/data/quick_half_cylinder.yaml --quiet --no-figures --out $work/plain > /dev/null 2>&1 && cmp -s $work/plain/log.csv $work/c/0001-quick_half_cylinder-s1/log.csv && cmp -s $work/plain/map.ply $work/c/0001-quick_half_cylinder-s1/map.ply"
  check "the resolved scenario runs the same mission again" \
    "'$vbic' run $work/c/0002-quick_half_cylinder-s2/scenario.resolved.yaml --quiet --no-figures --threads 1 --out $work/again > /dev/null 2>&1 && cmp -s $work/again/log.csv $work/c/0002-quick_half_cylinder-s2/log.csv"
else
  echo "SKIP: GNU parallel is not installed (tools/setup.sh installs it)"
fi

# The Slurm array task, without a cluster: the variables sbatch would set, by hand.
( cd "$src" && SLURM_ARRAY_TASK_ID=3 SLURM_SUBMIT_DIR="$src" SLURM_CPUS_PER_TASK=1 VBIC="$vbic" \
  bash "$tools/slurm_array.sbatch" "$src/tests/campaign/tiny.manifest" "$work/s" ) > /dev/null 2>&1; rc=$?
check "slurm_array.sbatch runs line \$SLURM_ARRAY_TASK_ID, its failure recorded (task exit 0)" \
  "[ $rc -eq 0 ] && grep -q footpoint_not_ok $work/s/0003-quick_half_cylinder-s1/metrics.json && [ \$(cut -f2 $work/s/jobs/0003-quick_half_cylinder-s1.tsv) = 1 ]"
( unset SLURM_ARRAY_TASK_ID; bash "$tools/slurm_array.sbatch" "$src/tests/campaign/tiny.manifest" "$work/s2" ) > /dev/null 2>&1; rc=$?
check "slurm_array.sbatch outside an array task: refused" "[ $rc -ne 0 ] && [ ! -e $work/s2 ]"
check "the sbatch script declares an array" "grep -q '^#SBATCH --array=' $tools/slurm_array.sbatch"
exit $fail

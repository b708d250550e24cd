#!/usr/bin/env bash
# A campaign on one machine through GNU parallel: every run line of MANIFEST as an independent
# one-thread `vbic run` (job.sh), N at a time (default: as many as CPUs).
#   bash tools/campaign/run_parallel.sh MANIFEST OUTDIR [-j N]
# Writes OUTDIR/<name>/ per run (job.sh), OUTDIR/joblog.tsv (GNU parallel's --joblog) and
# OUTDIR/campaign_wall.txt (runs, jobs at a time, wall seconds). A failed or crashed run is
# recorded and the campaign goes on; the exit code is 0 unless a job could not be recorded at all
# (then 1, after the wall time is written).
# Then: /usr/bin/python3 tools/campaign/collect.py OUTDIR.
set -euo pipefail
usage() { echo "usage: run_parallel.sh MANIFEST OUTDIR [-j N]" >&2; exit 2; }
(($# >= 2)) || usage
manifest="$1"; outdir="$2"; shift 2
jobs=$(nproc)
while (($#)); do
  case "$1" in
    -j) (($# >= 2)) || usage; jobs="$2"; shift 2 ;;
    -j*) jobs="${1#-j}"; shift ;;
    *) usage ;;
  esac
done
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "run_parallel.sh: -j must be 1 or more, got '$jobs'" >&2; exit 2; }
command -v parallel >/dev/null || { echo "run_parallel.sh: needs GNU parallel (Debian: apt-get install parallel; tools/setup.sh)" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
count=$(bash "$here/job.sh" --count "$manifest")
((count > 0)) || { echo "run_parallel.sh: $manifest has no run lines" >&2; exit 2; }
# Every line is checked before any run starts: a typo fails now, not an hour in.
for ((k = 1; k <= count; k++)); do bash "$here/job.sh" --name "$manifest" "$k" > /dev/null; done
mkdir -p "$outdir"
echo "campaign: $count runs of $manifest, $jobs at a time, into $outdir" >&2
start=$(date +%s.%N)
# job.sh exits 0 for every run it recorded, so parallel's exit code counts the jobs it could not
# even record (a killed job, an unreadable script): reported, after the wall time is written.
unrecorded=0
seq 1 "$count" | parallel --will-cite -j "$jobs" --joblog "$outdir/joblog.tsv" \
  bash "$here/job.sh" "$manifest" {} "$outdir" || unrecorded=$?
wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
printf 'runs\t%s\njobs\t%s\nwall_s\t%s\n' "$count" "$jobs" "$wall" > "$outdir/campaign_wall.txt"
ok=$(cat "$outdir"/jobs/*.tsv 2>/dev/null | awk -F'\t' '$2 == 0' | wc -l)
echo "campaign: $count runs in $wall s, $ok exited 0 (OUTDIR/jobs/*.tsv, OUTDIR/logs/)" >&2
if ((unrecorded)); then
  echo "run_parallel.sh: $unrecorded jobs were not recorded (see $outdir/joblog.tsv); run them again with job.sh" >&2
  exit 1
fi

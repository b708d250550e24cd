#!/usr/bin/env bash
# One run of a campaign manifest: the K-th run line, through `vbic run`. Shared by the drivers
# (run_parallel.sh through GNU parallel, slurm_array.sbatch as a Slurm array task); the
# README's "Campaigns".
#
#   job.sh MANIFEST K OUTDIR   runs line K (1-based, counting run lines only) into OUTDIR/<name>
#   job.sh --count MANIFEST    prints how many run lines MANIFEST has
#   job.sh --name MANIFEST K   prints the K-th run's folder name
#
# A manifest holds one run a line: `SCENARIO SEED [key=value ...]`, fields split on blanks (write
# YAML values without spaces: `curve.origin=[0.8,1.5,1.5]`), each key=value a `--set`; `#` starts
# a comment, blank lines are skipped. A relative SCENARIO is relative to the manifest's folder.
# The run's folder is OUTDIR/NNNN-<scenario>-s<SEED> (NNNN = K). Whatever vbic's exit code, the
# job writes OUTDIR/jobs/<name>.tsv (name, exit code, wall seconds, the manifest line) and its
# stdout/stderr to OUTDIR/logs/<name>.{out,err}, and exits 0: a failed or crashed run is
# recorded, not fatal. It exits 2 only for a bad manifest or arguments.
# Environment: VBIC (the vbic program; default the build tree's, else vbic on PATH), VBIC_THREADS
# (--threads of each run, default 1), VBIC_FIGURES=1 to write each run's figures.
set -uo pipefail

runs() {  # the manifest's run lines, comments and blank lines removed
  sed -e 's/#.*//' -e 's/^[[:space:]]*//' -e 's/[[:space:]]*$//' "$1" | grep -v '^$'
}
die() { echo "job.sh: $*" >&2; exit 2; }

if [ "${1:-}" = --count ]; then
  [ -f "${2:-}" ] || die "no manifest '${2:-}'"
  runs "$2" | wc -l; exit 0
fi
mode=run
if [ "${1:-}" = --name ]; then mode=name; shift; fi
manifest="${1:-}"; k="${2:-}"; outdir="${3:-}"
[ -f "$manifest" ] || die "no manifest '$manifest'"
[[ "$k" =~ ^[1-9][0-9]*$ ]] || die "run number must be 1 or more, got '$k'"
line=$(runs "$manifest" | sed -n "${k}p")
[ -n "$line" ] || die "$manifest has no run $k (it has $(runs "$manifest" | wc -l))"
read -r -a fields <<< "$line"
((${#fields[@]} >= 2)) || die "$manifest, run $k: expected 'SCENARIO SEED [key=value ...]', got '$line'"
scenario="${fields[0]}"; seed="${fields[1]}"
[[ "$seed" =~ ^[0-9]+$ ]] || die "$manifest, run $k: the seed must be a whole number >= 0, got '$seed'"
[[ "$scenario" = /* ]] || scenario="$(cd "$(dirname "$manifest")" && pwd)/$scenario"
stem=$(basename "$scenario"); stem="${stem%.*}"
name=$(printf '%04d-%s-s%s' "$k" "$stem" "$seed")
if [ "$mode" = name ]; then echo "$name"; exit 0; fi
[ -n "$outdir" ] || die "usage: job.sh MANIFEST K OUTDIR"

sets=()
for kv in "${fields[@]:2}"; do
  [[ "$kv" == *=* ]] || die "$manifest, run $k: an override must be key=value, got '$kv'"
  sets+=(--set "$kv")
done
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
vbic="${VBIC:-}"
if [ -z "$vbic" ]; then
  if [ -x "$here/build/apps/vbic/vbic" ]; then vbic="$here/build/apps/vbic/vbic"; else vbic=vbic; fi
fi
figures=(--no-figures); [ "${VBIC_FIGURES:-0}" = 1 ] && figures=()

mkdir -p "$outdir/jobs" "$outdir/logs"
# A run again (a retried array task): this job's own earlier outputs make way.
rm -rf "${outdir:?}/$name" "${outdir:?}/$name.failed"
start=$(date +%s.%N)
"$vbic" run "$scenario" --seed "$seed" "${sets[@]}" --threads "${VBIC_THREADS:-1}" --quiet "${figures[@]}" \
  --out "$outdir/$name" > "$outdir/logs/$name.out" 2> "$outdir/logs/$name.err"
rc=$?
wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }')
printf '%s\t%s\t%s\t%s\n' "$name" "$rc" "$wall" "$line" > "$outdir/jobs/$name.tsv"
exit 0

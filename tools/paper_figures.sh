#!/bin/bash
# The seed paper's Figs. 4-8, reproduced by vbic with the ground truth the paper lacked
# (issue 22; docs/paper.md shows them beside the paper's):
#
#   bash tools/paper_figures.sh OUTDIR [--quick] [--runs DIR]
#
#   OUTDIR/fig4.png  curves projected onto analytic surfaces with density changes, noise and
#                    outliers, coloured by the footpoint error, fit beside dp
#   OUTDIR/fig5.png  one dp footpoint: the selection cylinder, the back-side cut, the iterations
#   OUTDIR/fig6.png  the half-cylinder mission: the scene and the plan with its normals
#   OUTDIR/fig7.png  the plans on the board and the half-cylinder, with footpoint and normal errors
#   OUTDIR/fig8.png  estimated vs true camera position per axis, vbic's default conditions
#   OUTDIR/summary.json  every number the figures print (one entry per figure)
#   OUTDIR/data/     what they are drawn from; OUTDIR/runs/<scenario>/: the vbic runs
#
# --quick: small clouds and the short test scenario (tests/scenario/data/quick_half_cylinder.yaml)
# for Figs. 6-8 instead of board.yaml and half_cylinder.yaml; for the test suite.
# --runs DIR: take the runs from DIR/<scenario name>/ (earlier `vbic run --out` folders) instead
# of flying them again.
# Builds the programs it needs (paper_projection, run_footpoint_errors, vbic) in build/ if they
# are missing (BUILD_DIR overrides; VBIC, PAPER_PROJECTION, RUN_FOOTPOINT_ERRORS name them).
# About 2 minutes on 2 cores after the build, most of it the two vbic runs.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
usage() { echo "usage: $0 OUTDIR [--quick] [--runs DIR]" >&2; exit 2; }
(($# >= 1)) || usage
out=$1; shift
quick=0; runs_from=
while (($#)); do
  case $1 in
    --quick) quick=1 ;;
    --runs) (($# >= 2)) || usage; runs_from=$(cd "$2" && pwd); shift ;;
    *) usage ;;
  esac
  shift
done
build=${BUILD_DIR:-$repo/build}
vbic=${VBIC:-$build/apps/vbic/vbic}
projection=${PAPER_PROJECTION:-$build/tools/paper_projection}
errors=${RUN_FOOTPOINT_ERRORS:-$build/tools/run_footpoint_errors}
python=${PYTHON:-/usr/bin/python3}
missing=()
[[ -x $projection ]] || missing+=(paper_projection)
[[ -x $errors ]] || missing+=(run_footpoint_errors)
[[ -n $runs_from || -x $vbic ]] || missing+=(vbic)
if ((${#missing[@]})); then
  if [[ -f $build/build.ninja ]]; then
    echo "paper_figures: building ${missing[*]} in $build" >&2
    ninja -C "$build" -j2 "${missing[@]}" >&2
  else
    echo "paper_figures: missing ${missing[*]}; configure and build them: cmake -S . -B build -G Ninja && ninja -C build ${missing[*]}" >&2
    exit 2
  fi
fi
"$python" -c "import matplotlib, numpy" 2>/dev/null || { echo "paper_figures: $python lacks matplotlib or numpy (apt-get install python3-matplotlib)" >&2; exit 2; }

mkdir -p "$out/data" "$out/runs"
out=$(cd "$out" && pwd)
q=(); ((quick)) && q=(--quick)
start=$(date +%s.%N)
summary=$out/.summary.jsonl
: > "$summary"

echo "== Figs. 4 and 5: projections on analytic surfaces" >&2
"$projection" fig4 "$out/data" "${q[@]}" > "$out/data/fig4_stdout.txt"
"$projection" fig5 "$out/data" "${q[@]}" > "$out/data/fig5_stdout.txt"
"$python" "$repo/tools/paper_figures.py" fig4 "$out/data" "$out/fig4.png" >> "$summary"
"$python" "$repo/tools/paper_figures.py" fig5 "$out/data" "$out/fig5.png" >> "$summary"

if ((quick)); then
  scenarios=(tests/scenario/data/quick_half_cylinder.yaml)
else
  scenarios=(data/scenarios/board.yaml data/scenarios/half_cylinder.yaml)
fi
fig7_args=(); fig8_args=(); half=; half_run=
for sc in "${scenarios[@]}"; do
  name=$(basename "$sc" .yaml)
  if [[ -n $runs_from ]]; then
    run=$runs_from/$name
    [[ -f $run/metrics.json ]] || { echo "paper_figures: no run of $name in $runs_from" >&2; exit 1; }
  else
    run=$out/runs/$name
    echo "== vbic run $sc" >&2
    (cd "$repo" && "$vbic" run "$sc" --out "$run" --quiet --no-figures) > "$out/runs/$name.log" 2>&1 || {
      echo "paper_figures: vbic run $sc failed (exit $?); see $out/runs/$name.log" >&2; exit 1; }
  fi
  (cd "$repo" && "$errors" "$sc" "$run" "$out/data/${name}_footpoint_errors.csv") > "$out/data/${name}_footpoint_errors.txt"
  fig7_args+=("$name" "$run" "$out/data/${name}_footpoint_errors.csv")
  fig8_args+=("$name" "$run")
  [[ $name == *half_cylinder* ]] && { half=$name; half_run=$run; }
done
echo "== Figs. 6-8 from the runs" >&2
"$python" "$repo/tools/paper_figures.py" fig6 "$half_run" "$out/data/${half}_footpoint_errors.csv" "$out/fig6.png" >> "$summary"
"$python" "$repo/tools/paper_figures.py" fig7 "$out/fig7.png" "${fig7_args[@]}" >> "$summary"
"$python" "$repo/tools/paper_figures.py" fig8 "$out/fig8.png" "${fig8_args[@]}" >> "$summary"

end=$(date +%s.%N)
"$python" - "$summary" "$out/summary.json" "$start" "$end" "$quick" <<'EOF'
import json, sys
figures = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
json.dump({"quick": sys.argv[5] == "1", "wall_s": round(float(sys.argv[4]) - float(sys.argv[3]), 1),
           "figures": figures}, open(sys.argv[2], "w"), indent=1)
EOF
rm -f "$summary"
for f in fig4 fig5 fig6 fig7 fig8; do printf '%s  %s\n' "$out/$f.png" "$(stat -c %s "$out/$f.png") bytes"; done
awk -v a="$start" -v b="$end" 'BEGIN { printf "paper_figures: done in %.0f s\n", b - a }'

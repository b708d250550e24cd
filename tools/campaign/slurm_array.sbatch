#!/usr/bin/env bash
# A campaign on a Slurm cluster: one array task per run line of the manifest, each an
# independent one-core `vbic run` (job.sh runs line $SLURM_ARRAY_TASK_ID). From the repository
# (a shared filesystem, vbic built in build/ or VBIC=/path/to/vbic):
#
#   n=$(bash tools/campaign/job.sh --count MANIFEST)
#   sbatch --array=1-$n tools/campaign/slurm_array.sbatch MANIFEST OUTDIR   # --array=1-$n%20: 20 at a time
#   # when every task is done:
#   /usr/bin/python3 tools/campaign/collect.py OUTDIR
#
# The --array on the command line replaces the one below (a single task). Slurm runs a copy of
# this script from its spool, so job.sh is found from the submit folder (or VBIC_ROOT). A run
# that fails is recorded by job.sh (OUTDIR/jobs/, OUTDIR/logs/) and its task still succeeds; a
# task that fails is one job.sh could not run (a bad manifest line).
#SBATCH --job-name=vbic-campaign
#SBATCH --array=1-1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:20:00
#SBATCH --output=vbic-campaign-%A_%a.out
set -euo pipefail
(($# == 2)) || { echo "usage: sbatch --array=1-N slurm_array.sbatch MANIFEST OUTDIR" >&2; exit 2; }
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}"
root="${VBIC_ROOT:-${SLURM_SUBMIT_DIR:-$PWD}}"
export VBIC_THREADS="${VBIC_THREADS:-${SLURM_CPUS_PER_TASK:-1}}"
exec bash "$root/tools/campaign/job.sh" "$1" "$SLURM_ARRAY_TASK_ID" "$2"

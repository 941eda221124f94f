#!/usr/bin/env bash
# One task of a campaign's job array: shard I of N of `aerovdc sweep` (docs/campaigns.md).
#
#   sbatch --array=0-7 scripts/slurm/sweep.sbatch SPEC.toml OUT_DIR
#
# runs 8 shards; each writes OUT_DIR/results-shard-I-of-8.csv. Then merge.sbatch joins them
# (submit.sh submits both, the merge dependent on the whole array). The shard is the task's
# place in the array (SLURM_ARRAY_TASK_ID − MIN of MAX − MIN + 1 tasks), so any contiguous
# --array range works; a task uses the cores Slurm gives it (--cpus-per-task).
#SBATCH --job-name=aerovdc-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=aerovdc-sweep-%A_%a.out
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: sbatch --array=0-(N-1) sweep.sbatch SPEC.toml OUT_DIR" >&2
  exit 2
fi
: "${SLURM_ARRAY_TASK_ID:?not a job-array task: submit with sbatch --array}"
min=${SLURM_ARRAY_TASK_MIN:-0}
max=${SLURM_ARRAY_TASK_MAX:-$((SLURM_ARRAY_TASK_COUNT - 1))}
i=$((SLURM_ARRAY_TASK_ID - min))
n=$((max - min + 1))
exec "${AEROVDC:-aerovdc}" sweep "$1" --out "$2" --shard "$i/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}"

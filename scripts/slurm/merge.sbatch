#!/usr/bin/env bash
# The last job of a campaign on Slurm: `aerovdc sweep merge` of the N shards' tables into
# OUT_DIR/results.csv (the table of the unsharded campaign) and its figures. Submitted by
# submit.sh with --dependency=afterok on the job array of sweep.sbatch.
#
#   sbatch --dependency=afterok:ARRAY_JOB merge.sbatch SPEC.toml OUT_DIR N
#SBATCH --job-name=aerovdc-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=aerovdc-sweep-merge-%j.out
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: sbatch merge.sbatch SPEC.toml OUT_DIR N" >&2
  exit 2
fi
spec=$1 out=$2 n=$3
tables=()
for ((i = 0; i < n; i++)); do tables+=("$out/results-shard-$i-of-$n.csv"); done
exec "${AEROVDC:-aerovdc}" sweep merge "$spec" --out "$out" "${tables[@]}"

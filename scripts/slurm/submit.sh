#!/usr/bin/env bash
# Runs a campaign on a Slurm cluster: a job array of N shards (sweep.sbatch), then the merge
# (merge.sbatch) once every shard has succeeded. docs/campaigns.md.
#
#   scripts/slurm/submit.sh SPEC.toml OUT_DIR N [extra sbatch options, e.g. --wait]
#
# The jobs run in the current directory with its environment (sbatch's default --export=ALL);
# AEROVDC names the binary (default: aerovdc on the PATH). Extra options go to both sbatch
# calls except --wait, which only the merge gets (sbatch then returns when the campaign is done).
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 SPEC.toml OUT_DIR N [sbatch options]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
spec=$1 out=$2 n=$3
shift 3
opts=() wait=()
for o in "$@"; do
  if [ "$o" = --wait ]; then wait=(--wait); else opts+=("$o"); fi
done
mkdir -p "$out"
array=$(sbatch --parsable "${opts[@]}" --array="0-$((n - 1))" \
  --output="$out/slurm-%A_%a.out" "$here/sweep.sbatch" "$spec" "$out")
array=${array%%;*}
echo "job array $array: $n shards of $spec"
merge=$(sbatch --parsable "${opts[@]}" "${wait[@]}" --dependency="afterok:$array" \
  --kill-on-invalid-dep=yes --output="$out/slurm-merge-%j.out" \
  "$here/merge.sbatch" "$spec" "$out" "$n")
echo "merge job ${merge%%;*}: $out/results.csv"

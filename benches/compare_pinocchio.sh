#!/usr/bin/env bash
# Generated inverse dynamics against Pinocchio's C++ rnea on the same URDFs, measured side by
# side in one run. Prints a table and writes target/pinocchio-bench/compare.json.
#   benches/compare_pinocchio.sh [--iters N]      (Pinocchio calls per repetition, default 300000)
set -euo pipefail
cd "$(dirname "$0")/.."
iters=300000
[ "${1:-}" = "--iters" ] && iters=$2
cargo build --release -q
set +e
benches/pinocchio/run.sh --iters "$iters" robots/*.urdf >/dev/null
status=$?
set -e
[ $status -eq 0 ] || { echo "Pinocchio benchmark unavailable (exit $status)"; exit $status; }
for f in robots/*.urdf; do
  name=$(basename "$f" .urdf)
  target/release/aerovdc bench --robot "$name" --kernel inverse_dynamics --json --budget-ms 500
done > target/pinocchio-bench/aerovdc.jsonl
python3 - <<'PY'
import json
pin = {r["urdf"].split("/")[-1][:-5]: r for r in json.load(open("target/pinocchio-bench/results.json"))}
rows = []
for line in open("target/pinocchio-bench/aerovdc.jsonl"):
    a = json.loads(line)
    k = a["kernels"]["inverse_dynamics"]
    p = pin[a["robot"]]
    rows.append({"robot": a["robot"], "nv": p["nv"], "pinocchio_rnea_ns": p["rnea_ns"],
                 "generated_ns": k["generated_ns"], "reference_ns": k["reference_ns"],
                 "speedup_vs_pinocchio": p["rnea_ns"] / k["generated_ns"]})
print(f"{'robot':<22} {'nv':>3} {'pinocchio rnea':>15} {'generated':>10} {'ratio':>6}")
for r in rows:
    print(f"{r['robot']:<22} {r['nv']:>3} {r['pinocchio_rnea_ns']:>12.0f} ns {r['generated_ns']:>7.0f} ns {r['speedup_vs_pinocchio']:>5.1f}x")
json.dump(rows, open("target/pinocchio-bench/compare.json", "w"), indent=1)
PY

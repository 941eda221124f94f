#!/usr/bin/env bash
# The simulator's speed beside MuJoCo, in one run: `cargo bench --bench sim_speed` (whole
# missions without files, and the plant alone, each with the generated forward dynamics and
# with the dense Cholesky path), then benches/mujoco_step.py stepping the same URDFs with RK4
# at the same substep for the same simulated second. Prints a table and writes
# target/sim-speed/compare.json.
#   benches/sim_speed.sh [--python .venv-oracle/bin/python] [-- criterion args]
# Pin it to one core for the "one core" figure: taskset -c 0 benches/sim_speed.sh
set -euo pipefail
cd "$(dirname "$0")/.."
py=.venv-oracle/bin/python
[ "${1:-}" = "--python" ] && { py=$2; shift 2; }
[ "${1:-}" = "--" ] && shift
cargo bench --bench sim_speed -- "$@"
mkdir -p target/sim-speed
{
  "$py" benches/mujoco_step.py robots/thesis_octo_arm3.urdf --dt "$(python3 -c 'print(1/2040)')" --seconds 1
  "$py" benches/mujoco_step.py robots/thesis_sim_octo_arm2.urdf --dt 0.0005 --seconds 1
} > target/sim-speed/mujoco.txt
cat target/sim-speed/mujoco.txt
python3 - <<'PY'
import glob, json, os
def mean_ns(group, bench, path):
    f = os.path.join("target/criterion", group, bench, path, "new/estimates.json")
    return json.load(open(f))["mean"]["point_estimate"] if os.path.exists(f) else None
mj = {}
for line in open("target/sim-speed/mujoco.txt"):
    if line.startswith("mujoco "):
        parts = dict(p.split("=") for p in line.split() if "=" in p)
        mj[os.path.basename(line.split()[2])[:-5]] = float(parts["x_real_time"])
cases = [("thesis_octo_arm3", "thesis-11.2-I"), ("thesis_sim_octo_arm2", "thesis-11.1")]
rows = []
print(f"\n{'robot':<22} {'mission':<14} {'what':<22} {'kernel ×RT':>11} {'dense ×RT':>10} {'MuJoCo ×RT':>11}")
for robot, mission in cases:
    est = json.load(open(glob.glob(f"target/criterion/sim_{mission}/{robot}/kernel/new/benchmark.json")[0]))
    sim_s = est["throughput"]["Elements"] / 1000.0
    for what, group, bench, seconds in [
        ("whole mission", f"sim_{mission}", robot, sim_s),
        ("plant alone, 1 s", f"plant_{robot}", "1s", 1.0),
    ]:
        k, d = mean_ns(group, bench, "kernel"), mean_ns(group, bench, "dense")
        xk, xd = seconds / (k * 1e-9), seconds / (d * 1e-9)
        m = mj.get(robot) if what.startswith("plant") else None
        rows.append({"robot": robot, "mission": mission, "what": what, "simulated_s": seconds,
                     "kernel_wall_s": k * 1e-9, "dense_wall_s": d * 1e-9,
                     "kernel_x_real_time": xk, "dense_x_real_time": xd, "mujoco_x_real_time": m})
        ms = f"{m:.1f}" if m else "-"
        print(f"{robot:<22} {mission:<14} {what:<22} {xk:>11.1f} {xd:>10.1f} {ms:>11}")
json.dump(rows, open("target/sim-speed/compare.json", "w"), indent=1)
PY

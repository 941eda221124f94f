#!/usr/bin/env bash
# The generated dynamics kernels beside their peers, in one run on the same URDFs:
#   - aerovdc's generated `inverse_dynamics` and `mass_matrix` (`aerovdc bench --json`);
#   - Pinocchio's C++ `rnea` and `crba` (benches/pinocchio/run.sh, the PyPI `pin` wheel);
#   - the C that CasADi generates from Pinocchio 2.6's `rnea` and `crba` run on casadi::SX
#     (PyPI `cmeel-casadi-kin-dyn`, benches/casadi/gen.py), compiled with cc -O3 -march=native
#     and timed by benches/casadi/bench.c.
# Prints a Markdown table (op counts, ns per call, ratios) with the machine it ran on, and
# writes target/peer-bench/compare.json.
#
#   benches/compare_peers.sh [--iters N] [--reps R] [--rounds K] [--before BIN] [ROBOT...]
#
# ROBOT: a name of robots/NAME.urdf (default: every one).
# --iters, --reps: Pinocchio and CasADi are timed in R repetitions (default 20000) of N calls
#   (default 32), and the median repetition is kept, as `aerovdc bench` keeps the median of
#   batches of 32 calls: on a loaded machine, long repetitions count descheduled time.
# --rounds: every timing is taken in K rounds (default 3) and each cell keeps its lowest
#   round, so that a burst of load from other processes spoils one round only.
# --before BIN: also time the kernels of BIN, an aerovdc binary built from an earlier commit,
#   each right after the current one, and print a second table, before and after.
# Installs what it needs: a venv target/casadi-bench/venv with cmeel-casadi-kin-dyn (it pins
# Pinocchio 2.6 and CasADi 3.6, hence a venv of its own), and Pinocchio 4 as run.sh does
# ($PINOCCHIO_VENV, default .venv-oracle). Needs python3 with venv and pip, cc and g++.
# A manual benchmark, not part of .ci/run: run it on a machine as idle as you can get.
set -euo pipefail
cd "$(dirname "$0")/.."

iters=32
reps=20000
rounds=3
before=
robots=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --iters) iters=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --before) before=$2; shift 2 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) robots+=("$(basename "$1" .urdf)"); shift ;;
  esac
done
if [[ ${#robots[@]} -eq 0 ]]; then
  for f in robots/*.urdf; do robots+=("$(basename "$f" .urdf)"); done
fi
urdfs=()
for r in "${robots[@]}"; do
  [[ -f robots/$r.urdf ]] || { echo "compare_peers: no robots/$r.urdf" >&2; exit 1; }
  urdfs+=("robots/$r.urdf")
done

fail() { echo "compare_peers: $*" >&2; exit 2; }
command -v python3 >/dev/null 2>&1 || fail "python3 is not available (needed for the CasADi and Pinocchio venvs)"
python3 -c 'import venv, ensurepip' 2>/dev/null \
  || fail "python3 has no venv/pip (ensurepip); install python3-venv"
command -v cc >/dev/null 2>&1 || fail "no C compiler (cc)"

OUT=target/peer-bench
LOAD0=$(cut -d' ' -f1 /proc/loadavg)
CAS=target/casadi-bench
mkdir -p "$OUT" "$CAS/c"

echo "compare_peers: building aerovdc (cargo build --release)" >&2
cargo build --release -q

# --- CasADi: venv, generated C, op counts, times -------------------------------------------
PY=$CAS/venv/bin/python
if [[ ! -x $PY ]]; then
  echo "compare_peers: creating $CAS/venv" >&2
  python3 -m venv "$CAS/venv" || fail "cannot create the venv $CAS/venv"
fi
if ! "$PY" -c 'import casadi_kin_dyn, casadi' 2>/dev/null; then
  echo "compare_peers: pip install cmeel-casadi-kin-dyn into $CAS/venv" >&2
  "$PY" -m pip install --quiet --disable-pip-version-check cmeel-casadi-kin-dyn \
    || fail "pip install cmeel-casadi-kin-dyn failed (no pip or no network?)"
fi
echo "compare_peers: CasADi: generating C of rnea and crba" >&2
"$PY" benches/casadi/gen.py "$CAS/c" "${urdfs[@]}" > "$OUT/casadi_ops.jsonl"
for r in "${robots[@]}"; do
  for k in rnea crba; do
    echo "compare_peers: CasADi: compiling ${r}_$k.c" >&2
    cc -O3 -march=native -include "$CAS/c/${r}_$k.h" -DFN="${r}_$k" \
      benches/casadi/bench.c "$CAS/c/${r}_$k.c" -lm -o "$CAS/c/${r}_$k"
  done
done

# --- the timings, round by round ----------------------------------------------------------
: > "$OUT/casadi_ns.jsonl"
: > "$OUT/aerovdc.jsonl"
rm -f "$OUT/before.jsonl" "$OUT"/pinocchio.*.json
for round in $(seq "$rounds"); do
  echo "compare_peers: round $round of $rounds" >&2
  for r in "${robots[@]}"; do
    for k in rnea crba; do
      echo "compare_peers: CasADi: timing ${r}_$k" >&2
      "$CAS/c/${r}_$k" --iters "$iters" --reps "$reps" >> "$OUT/casadi_ns.jsonl"
    done
  done

  echo "compare_peers: Pinocchio C++ (benches/pinocchio/run.sh)" >&2
  status=0
  benches/pinocchio/run.sh --iters "$iters" --reps "$reps" "${urdfs[@]}" > /dev/null || status=$?
  [[ $status -eq 0 ]] || fail "benches/pinocchio/run.sh failed (exit $status; 2 = Pinocchio unavailable)"
  cp target/pinocchio-bench/results.json "$OUT/pinocchio.$round.json"

  # Kernel by kernel, the --before binary right after the current one: both see the same load.
  for r in "${robots[@]}"; do
    for k in inverse_dynamics mass_matrix; do
      for bin in target/release/aerovdc ${before:+"$before"}; do
        echo "compare_peers: $bin bench --robot $r --kernel $k" >&2
        [[ $bin == target/release/aerovdc ]] && to=$OUT/aerovdc.jsonl || to=$OUT/before.jsonl
        "$bin" bench --robot "$r" --kernel "$k" --json --budget-ms 500 >> "$to"
      done
    done
  done
done

# --- the table -----------------------------------------------------------------------------
CPU=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
NCPU=$(nproc)
CCV=$(cc --version | head -1)
PIN=$(ls -d "${PINOCCHIO_VENV:-.venv-oracle}"/lib/python3*/site-packages/pin-*.dist-info | xargs basename | sed 's/^pin-//; s/\.dist-info$//')
"$PY" - "$OUT" "$CPU" "$NCPU" "$CCV" "$PIN" "$iters" "$reps" "$LOAD0" "$rounds" <<'PY'
import datetime, glob, importlib.metadata as md, json, os, sys
out, cpu, ncpu, ccv, pin_version, iters, reps, load0, rounds = sys.argv[1:]

def lowest(pairs, by):
    """{key: the entry with the lowest `by`} over (key, entry) pairs (one per round)."""
    best = {}
    for key, entry in pairs:
        if key not in best or entry[by] < best[key][by]:
            best[key] = entry
    return best

ops = {r["robot"]: r for r in map(json.loads, open(f"{out}/casadi_ops.jsonl"))}
cas = lowest(((r["function"], r) for r in map(json.loads, open(f"{out}/casadi_ns.jsonl"))), "median_ns")
pin_rows = [r for f in glob.glob(f"{out}/pinocchio.*.json") for r in json.load(open(f))]
pin = {peer: lowest(((os.path.basename(r["urdf"])[:-5], r) for r in pin_rows), f"{peer}_median_ns")
       for peer in ("rnea", "crba")}
def aerovdc(path):
    if not os.path.exists(path):
        return None
    return lowest((((a["robot"], k), v) for a in map(json.loads, open(path))
                   for k, v in a["kernels"].items()), "generated_ns")
gen, before = aerovdc(f"{out}/aerovdc.jsonl"), aerovdc(f"{out}/before.jsonl")
machine = {"cpu": cpu, "cpus": int(ncpu), "cc": ccv, "load": [float(load0), os.getloadavg()[0]],
           "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
           "pinocchio": pin_version, "casadi_kin_dyn": md.version("cmeel-casadi-kin-dyn"),
           "casadi": next(iter(ops.values()))["casadi"]}
rows = []
for robot, o in ops.items():
    for kernel, peer in [("inverse_dynamics", "rnea"), ("mass_matrix", "crba")]:
        g = gen[(robot, kernel)]
        row = {"robot": robot, "nv": o["nv"], "kernel": kernel,
               "aerovdc_ops": g["ops"], "casadi_ops": o[f"{peer}_ops"],
               "aerovdc_ns": g["generated_ns"], "aerovdc_p99_ns": g["generated_p99_ns"],
               "casadi_ns": cas[f"{robot}_{peer}"]["median_ns"],
               "casadi_best_ns": cas[f"{robot}_{peer}"]["ns"],
               "pinocchio_ns": pin[peer][robot][f"{peer}_median_ns"],
               "pinocchio_best_ns": pin[peer][robot][f"{peer}_ns"]}
        row["casadi_over_aerovdc"] = row["casadi_ns"] / row["aerovdc_ns"]
        row["pinocchio_over_aerovdc"] = row["pinocchio_ns"] / row["aerovdc_ns"]
        if before:
            row["before_ops"] = before[(robot, kernel)]["ops"]
            row["before_ns"] = before[(robot, kernel)]["generated_ns"]
        rows.append(row)
json.dump({"machine": machine, "iters": int(iters), "reps": int(reps), "rounds": int(rounds), "rows": rows},
          open(f"{out}/compare.json", "w"), indent=1)
print(f"Machine: {cpu}, {ncpu} CPUs; {machine['date']}, load average {load0} at the start, "
      f"{machine['load'][1]:.2f} at the end; "
      f"{ccv}; Pinocchio {pin_version} (C++, no -march=native); casadi-kin-dyn "
      f"{machine['casadi_kin_dyn']} (Pinocchio 2.6, CasADi {machine['casadi']}).")
opts = "" if (iters, reps) == ("32", "20000") else f" --iters {iters} --reps {reps}"
opts += "" if rounds == "3" else f" --rounds {rounds}"
print(f"Command: `benches/compare_peers.sh{opts}`. ns: median per call of batches of 32 calls over "
      f"256 (Pinocchio, CasADi) or 64 (aerovdc) random states, the lowest of {rounds} rounds.")
print()
print("| robot | kernel | ops aerovdc / CasADi | aerovdc ns | CasADi C ns | Pinocchio C++ ns "
      "| CasADi / aerovdc | Pinocchio / aerovdc |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['robot']} | `{r['kernel']}` | {r['aerovdc_ops']} / {r['casadi_ops']} "
          f"| {r['aerovdc_ns']:.0f} | {r['casadi_ns']:.0f} | {r['pinocchio_ns']:.0f} "
          f"| {r['casadi_over_aerovdc']:.1f}× | {r['pinocchio_over_aerovdc']:.1f}× |")
if before:
    print("\nBefore (`--before`) and after, same run:\n")
    print("| robot | kernel | ops before → after | aerovdc ns before → after | CasADi C ns | Pinocchio C++ ns |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['robot']} | `{r['kernel']}` | {r['before_ops']} → {r['aerovdc_ops']} "
              f"| {r['before_ns']:.0f} → {r['aerovdc_ns']:.0f} | {r['casadi_ns']:.0f} | {r['pinocchio_ns']:.0f} |")
print(f"\n({out}/compare.json)")
PY

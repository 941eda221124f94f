#!/usr/bin/env bash
# Executed instructions per call of a generated kernel, counted by callgrind, beside the DAG's
# operation count. Two runs with different call counts; the difference divided by the extra
# calls removes start-up and input generation.
#   benches/callgrind.sh [ROBOT] [KERNEL]
# BATCHED=1: the kernel's batched form KERNEL_x4 (4 states per call); the counts are then also
# given per state.
set -euo pipefail
cd "$(dirname "$0")/.."
robot=${1:-thesis_sim_octo_arm2}
kernel=${2:-inverse_dynamics}
batched=()
fn=$kernel
lanes=1
if [ "${BATCHED:-0}" != 0 ]; then batched=(--batched); fn=${kernel}_x4; lanes=4; fi
command -v valgrind >/dev/null || { echo "valgrind is not installed"; exit 2; }
cargo build --release -q
bin=${CARGO_TARGET_DIR:-target}/release/aerovdc
count() {
  local out; out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$out" -q "$bin" bench --robot "$robot" --kernel "$kernel" --calls "$1" "${batched[@]}" >/dev/null
  callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
  rm -f "$out"
}
n1=2000; n2=12000
i1=$(count $n1); i2=$(count $n2)
per_call=$(( (i2 - i1) / (n2 - n1) ))
# The kernel's own body (without the libm calls it makes), from one profile: the public function
# (the dispatch, and the inlined baseline body) plus its AVX2 + FMA entry `KERNEL_avx2`.
# AEROVDC_BASELINE=1 in the environment measures the baseline path.
out=$(mktemp)
valgrind --tool=callgrind --callgrind-out-file="$out" -q "$bin" bench --robot "$robot" --kernel "$kernel" --calls "$n2" "${batched[@]}" >/dev/null
# (awk reads to the end: an early exit would kill callgrind_annotate with SIGPIPE.)
body=$(callgrind_annotate "$out" 2>/dev/null | awk -v f="::$fn " -v g="::${fn}_avx2 " '
  (index($0, f) || index($0, g)) && /robots::/ {gsub(",", "", $1); sum += $1} END {print sum + 0}')
rm -f "$out"
body_per_call=$(( ${body:-0} / n2 ))
ops=$("$bin" gen "robots/$robot.urdf" --kernel "$kernel" 2>&1 >/dev/null | awk -v k="$kernel" '$1 == k {print $2}')
ratio=$(python3 -c "print(f'{$per_call / $ops:.2f}')")
body_ratio=$(python3 -c "print(f'{$body_per_call / $ops:.2f}')")
echo "{\"robot\": \"$robot\", \"kernel\": \"$fn\", \"states_per_call\": $lanes, \"instructions_per_state\": $(( per_call / lanes )), \"kernel_body_instructions_per_state\": $(( body_per_call / lanes )), \"dag_ops\": $ops, \"instructions_per_call\": $per_call, \"ratio\": $ratio, \"kernel_body_instructions_per_call\": $body_per_call, \"kernel_body_ratio\": $body_ratio}"

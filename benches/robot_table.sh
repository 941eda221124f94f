#!/usr/bin/env bash
# The README's table of robots x scenarios x forms with the gains derived from the model
# (`aerovdc init-config`) on the generic mission: maximum errors from each run's summary.json.
# Usage: benches/robot_table.sh [BIN]   (default: target/release/aerovdc)
set -uo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/aerovdc}"
tmp=$(mktemp -d)
echo "| robot | scenario | form | altitude (m) | attitude (rad) (II, III: yaw) | joints (rad) | end-effector (m) | base xy (m) | outcome |"
echo "|---|---|---|---|---|---|---|---|---|"
for urdf in robots/*.urdf; do
  r=$(basename "$urdf" .urdf)
  for sc in I II III IV; do
    for form in rotor-dynamics lumped; do
      flag=""; [ "$form" = rotor-dynamics ] && flag="--rotor-dynamics"
      cfg="$tmp/$r-$sc-$form.toml"
      "$bin" init-config "$urdf" --scenario "$sc" $flag --out "$cfg" >/dev/null 2>"$tmp/err" \
        || { echo "| $r | $sc | $form | | | | | | init-config: $(head -c 200 "$tmp/err" | tr '\n' ' ') |"; continue; }
      out="$tmp/$r-$sc-$form"
      fl="--lumped"; [ "$form" = rotor-dynamics ] && fl="--rotor-dynamics"
      "$bin" sim --robot "$r" --config "$cfg" --mission generic --scenario "$sc" $fl --out "$out" \
        >/dev/null 2>"$tmp/err"
      if [ ! -s "$out/summary.json" ]; then
        echo "| $r | $sc | $form | | | | | | error: $(grep -m1 -i error "$tmp/err" | head -c 200) |"
        continue
      fi
      python3 - "$out/summary.json" "$r" "$sc" "$form" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); e = s["max_abs_error"]; sc = sys.argv[3]
f = lambda x: f"{x:.4f}"
# Only what the scenario controls (§5.3): I altitude, attitude, joints; II base position, yaw,
# end-effector; III base position, yaw, joints; IV altitude, attitude, end-effector.
alt = f(e["altitude_m"]) if sc in ("I", "IV") else "—"
att = f(max(e["roll_rad"], e["pitch_rad"], e["yaw_rad"]) if sc in ("I", "IV") else e["yaw_rad"])
joints = f(max(e["joints_rad"])) if sc in ("I", "III") else "—"
ee = f(e["ee_position_m"]) if sc in ("II", "IV") else "—"
xy = f(e["base_xy_drift_m"]) if sc in ("II", "III") else "—"
if s["diverged"]:
    outcome = f"diverged at {s['flown_s']:.2f} s" + (f": {s['failure'][:70]}" if s.get("failure") else "")
    alt = att = joints = ee = xy = "—"
else:
    outcome = "flew"
print(f"| {sys.argv[2]} | {sc} | {sys.argv[4]} | {alt} | {att} | {joints} | {ee} | {xy} | {outcome} |")
PY
    done
  done
done
rm -rf "$tmp"

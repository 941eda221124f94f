#!/usr/bin/env bash
# Plain-Pinocchio (C++) timing baseline: rnea / aba / crba per URDF.
#
# Usage: benches/pinocchio/run.sh [--iters N] [--reps R] [--rebuild] [URDF...]
#
#   With no URDF, runs every robots/*.urdf plus a generated variant of
#   thesis_octo_arm3 whose rotor joints are fixed (nv = 9, the "no rotor
#   bodies" speed anchor of shared/design/oracles.md).
#
# Environment:
#   PINOCCHIO_VENV   venv holding the `pin` wheel (default: <repo>/.venv-oracle;
#                    created with `pip install pin` if missing)
#   CXX              C++ compiler (default: g++)
#
# Outputs (under <repo>/target/pinocchio-bench/):
#   bench            cached binary (rebuilt when bench.cpp, flags or the wheel change)
#   results.json     JSON array, one object per URDF
#
# Exit codes: 0 ok; 1 a benchmark run failed; 2 Pinocchio (venv, wheel,
# headers or a C++ compiler) is unavailable -- callers should skip;
# 3 the benchmark did not compile.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
OUT="$ROOT/target/pinocchio-bench"
VENV="${PINOCCHIO_VENV:-$ROOT/.venv-oracle}"
CXX="${CXX:-g++}"

ITERS=1000000
REPS=3
REBUILD=0
URDFS=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --iters) ITERS="$2"; shift 2 ;;
    --reps) REPS="$2"; shift 2 ;;
    --rebuild) REBUILD=1; shift ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) URDFS+=("$1"); shift ;;
  esac
done

unavailable() {
  echo "pinocchio-bench: UNAVAILABLE: $*" >&2
  echo "pinocchio-bench: skipping (exit 2)" >&2
  exit 2
}

mkdir -p "$OUT"

# --- 1. the venv and the wheel -------------------------------------------------
if [[ ! -x "$VENV/bin/python" ]]; then
  echo "pinocchio-bench: creating venv $VENV" >&2
  python3 -m venv "$VENV" >&2 || unavailable "cannot create venv at $VENV"
fi
PY="$VENV/bin/python"
PIP=("$PY" -m pip install --quiet --disable-pip-version-check)

SITE="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')" \
  || unavailable "venv python at $PY does not run"
PRE="$SITE/cmeel.prefix"

if [[ ! -f "$PRE/include/pinocchio/multibody.hpp" || ! -e "$PRE/lib/libpinocchio_default.so" ]]; then
  echo "pinocchio-bench: installing pin into $VENV" >&2
  "${PIP[@]}" pin >&2 || unavailable "pip install pin failed"
fi
if [[ ! -f "$PRE/include/eigen3/Eigen/Core" || ! -f "$PRE/include/urdfdom_headers/urdf_model/model.h" ]]; then
  echo "pinocchio-bench: installing cmeel-eigen cmeel-urdfdom-headers into $VENV" >&2
  "${PIP[@]}" cmeel-eigen cmeel-urdfdom-headers >&2 \
    || unavailable "pip install cmeel-eigen cmeel-urdfdom-headers failed"
fi
for f in include/pinocchio/multibody.hpp include/eigen3/Eigen/Core \
         include/urdfdom_headers/urdf_model/model.h lib/libpinocchio_default.so \
         lib/libpinocchio_parsers.so lib/liburdfdom_model.so; do
  [[ -e "$PRE/$f" ]] || unavailable "missing $PRE/$f after install"
done
command -v "$CXX" >/dev/null 2>&1 || unavailable "no C++ compiler ($CXX)"

# --- 2. build (cached) ---------------------------------------------------------
# No -march=native: the wheel's parser library is generic x86-64, and mixing it
# with -march=native code segfaults (oracles.md).
CXXFLAGS=(-std=c++17 -O3 -DNDEBUG
  -I"$PRE/include" -I"$PRE/include/eigen3"
  -I"$PRE/include/urdfdom_headers" -I"$PRE/include/urdfdom"
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
LDFLAGS=(-L"$PRE/lib" -Wl,-rpath,"$PRE/lib"
  -lpinocchio_parsers -lpinocchio_default -lurdfdom_model)

PIN_VERSION="$(ls -d "$SITE"/libpinocchio-*.dist-info "$SITE"/pin-*.dist-info 2>/dev/null | xargs -n1 basename | tr '\n' ' ')"
KEY="$( { cat "$HERE/bench.cpp"; echo "$CXX ${CXXFLAGS[*]} ${LDFLAGS[*]}"; "$CXX" --version | head -1; echo "$PIN_VERSION"; } | sha256sum | cut -d' ' -f1)"
BIN="$OUT/bench"

if [[ $REBUILD == 1 || ! -x "$BIN" || "$(cat "$OUT/bench.key" 2>/dev/null)" != "$KEY" ]]; then
  echo "pinocchio-bench: compiling bench.cpp against $PIN_VERSION(takes ~2 min)" >&2
  TMP="$OUT/bench.tmp.$$"
  T0=$(date +%s)
  if ! "$CXX" "${CXXFLAGS[@]}" "$HERE/bench.cpp" -o "$TMP" "${LDFLAGS[@]}" 2> "$OUT/build.log"; then
    rm -f "$TMP"
    tail -30 "$OUT/build.log" >&2
    echo "pinocchio-bench: COMPILE FAILED (full log: $OUT/build.log)" >&2
    exit 3
  fi
  T1=$(date +%s)
  mv -f "$TMP" "$BIN"
  echo "$KEY" > "$OUT/bench.key"
  echo "$((T1 - T0))" > "$OUT/build_seconds"
  echo "pinocchio-bench: built $BIN in $((T1 - T0)) s" >&2
else
  echo "pinocchio-bench: using cached $BIN" >&2
fi

# --- 3. URDFs ----------------------------------------------------------------
if [[ ${#URDFS[@]} -eq 0 ]]; then
  shopt -s nullglob
  URDFS=("$ROOT"/robots/*.urdf)
  shopt -u nullglob
  [[ ${#URDFS[@]} -gt 0 ]] || { echo "pinocchio-bench: no robots/*.urdf" >&2; exit 1; }
  # Anchor variant: thesis_octo_arm3 with its rotor joints fixed, so the rotors
  # are lumped into the base (nv = 9).
  SRC="$ROOT/robots/thesis_octo_arm3.urdf"
  if [[ -f "$SRC" ]]; then
    VAR="$OUT/thesis_octo_arm3_rotors_fixed.urdf"
    "$PY" - "$SRC" "$VAR" <<'EOF'
import re, sys
src, dst = sys.argv[1], sys.argv[2]
text = open(src).read()
n = 0
def fix(m):
    global n
    tag = m.group(0)
    name = re.search(r'\bname\s*=\s*"([^"]*)"', tag)
    if name and "rotor" in name.group(1).lower() and re.search(r'\btype\s*=\s*"continuous"', tag):
        n += 1
        return re.sub(r'\btype\s*=\s*"continuous"', 'type="fixed"', tag)
    return tag
text = re.sub(r'<joint\b[^>]*>', fix, text)
# Keep the variant's model name distinct.
text = re.sub(r'(<robot\b[^>]*\bname\s*=\s*")([^"]*)(")', r'\1\2_rotors_fixed\3', text, count=1)
open(dst, "w").write(text)
print(f"pinocchio-bench: {dst}: {n} rotor joints continuous -> fixed", file=sys.stderr)
EOF
    URDFS+=("$VAR")
  fi
fi

# --- 4. run ------------------------------------------------------------------
LINES="$OUT/results.jsonl"
: > "$LINES"
STATUS=0
for u in "${URDFS[@]}"; do
  echo "pinocchio-bench: timing $u" >&2
  if ! "$BIN" --iters "$ITERS" --reps "$REPS" "$u" >> "$LINES"; then
    echo "pinocchio-bench: benchmark failed for $u" >&2
    STATUS=1
  fi
done

"$PY" - "$LINES" "$OUT/results.json" "$ROOT" <<'EOF'
import json, os, sys
lines, out, root = sys.argv[1], sys.argv[2], sys.argv[3]
rows = [json.loads(l) for l in open(lines) if l.strip()]
for r in rows:
    p = os.path.abspath(r["urdf"])
    r["urdf"] = os.path.relpath(p, root) if p.startswith(root + os.sep) else p
with open(out, "w") as f:
    json.dump(rows, f, indent=1)
    f.write("\n")
w = max([len(r["name"]) for r in rows] + [5])
print(f"{'robot':<{w}}  {'nq':>3} {'nv':>3}  {'rnea ns':>8} {'aba ns':>8} {'crba ns':>8}")
for r in rows:
    print(f"{r['name']:<{w}}  {r['nq']:>3} {r['nv']:>3}  {r['rnea_ns']:>8.0f} {r['aba_ns']:>8.0f} {r['crba_ns']:>8.0f}")
if rows:
    print(f"(best of {rows[0]['reps']} x {rows[0]['iters']} calls over {rows[0]['states']} random states; {out})")
else:
    print(f"(no results; {out})")
EOF
rm -f "$LINES"
exit $STATUS

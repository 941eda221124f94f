#!/usr/bin/env python3
"""Compare `aerovdc eval` with Pinocchio's inverse dynamics (rnea).

    .venv-oracle/bin/python tests/oracle/compare_eval.py                 # every robots/*.urdf, eval --urdf
    .venv-oracle/bin/python tests/oracle/compare_eval.py --robot NAME    # eval --robot NAME (generated code)
    .venv-oracle/bin/python tests/oracle/compare_eval.py --urdf path/to/x.urdf
    .venv-oracle/bin/python tests/oracle/compare_eval.py --from-fixture  # stored fixtures, no pinocchio needed
    .venv-oracle/bin/python tests/oracle/compare_eval.py --regenerate    # rewrite tests/fixtures/*.json

For each robot it draws N seeded random states (pinocchio_fixtures.Robot.random_states),
writes them to a temporary {"states": [...]} file, runs

    <bin> eval --urdf robots/<file> --states <tmp>     (or: eval --robot NAME)

parses stdout {"results": [...]}, and compares every base_wrench and joint_effort
entry with a fresh pin.rnea of the same state.

Metric: per entry, |aerovdc - pinocchio| / max(1, |pinocchio|); the maximum over all
entries of all states of the robot is printed. The run fails (exit 1) when it
exceeds --tol (default 1e-9), or when the result's joint names differ from the
movable joints.

Without pinocchio it prints SKIP and exits 0 (CI without pip), unless --require
(exit 2). --from-fixture compares with tests/fixtures/<robot>.json instead and
needs only the Python standard library.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pinocchio_fixtures as pf  # noqa: E402  (does not import pinocchio itself)

REPO = pf.REPO


def eval_command(binary):
    """The command prefix to run aerovdc: the given binary, else cargo run."""
    path = binary if os.path.isabs(binary) else os.path.join(REPO, binary)
    if os.path.isfile(path) and os.access(path, os.X_OK):
        return [path]
    if shutil.which("cargo"):
        print(f"note: {binary} not found; using cargo run --release -q --", file=sys.stderr)
        return ["cargo", "run", "--release", "-q", "--"]
    raise SystemExit(f"ERROR: no aerovdc binary at {binary} and no cargo on PATH")


def run_eval(cmd, states, urdf=None, robot=None, timeout=600):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump({"states": states}, f)
        tmp = f.name
    try:
        args = cmd + ["eval"]
        args += ["--robot", robot] if robot else ["--urdf", urdf]
        args += ["--states", tmp]
        p = subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=timeout)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} exited {p.returncode}:\n{p.stderr.strip()}")
        try:
            out = json.loads(p.stdout)
        except json.JSONDecodeError as e:
            raise RuntimeError(f"{' '.join(args)}: stdout is not JSON ({e}): {p.stdout[:300]!r}")
    finally:
        os.unlink(tmp)
    res = out.get("results")
    if not isinstance(res, list) or len(res) != len(states):
        raise RuntimeError(f"expected {len(states)} results, got {None if res is None else len(res)}")
    return res


def compare(results, expected):
    """Max relative error (see module doc) and where it occurred; raises on a name mismatch."""
    worst = (0.0, None)
    for i, (got, exp) in enumerate(zip(results, expected)):
        gb, eb = got["base_wrench"], exp["base_wrench"]
        if len(gb) != 6:
            raise ValueError(f"state {i}: base_wrench has {len(gb)} entries")
        gj, ej = got["joint_effort"], exp["joint_effort"]
        if set(gj) != set(ej):
            raise ValueError(
                f"state {i}: joint names differ: missing {sorted(set(ej) - set(gj))}, "
                f"unexpected {sorted(set(gj) - set(ej))}"
            )
        pairs = [(f"base_wrench[{k}]", gb[k], eb[k]) for k in range(6)]
        pairs += [(f"joint_effort[{n}]", gj[n], ej[n]) for n in ej]
        for where, g, e in pairs:
            if g is None or g != g:  # null or NaN
                return float("inf"), f"state {i} {where} = {g}"
            err = abs(g - e) / max(1.0, abs(e))
            if err > worst[0]:
                worst = (err, f"state {i} {where}: got {g!r}, expected {e!r}")
    return worst


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default="target/release/aerovdc", help="aerovdc binary (default %(default)s; "
                   "falls back to `cargo run --release -q --`)")
    p.add_argument("--robot", action="append", default=[], help="use `eval --robot NAME` (repeatable)")
    p.add_argument("--urdf", action="append", default=[], help="use `eval --urdf FILE` (repeatable); "
                   "default: every robots/*.urdf")
    p.add_argument("-n", type=int, default=pf.DEFAULT_N, help="random states per robot (default %(default)s)")
    p.add_argument("--seed", type=int, default=12345, help="seed (default %(default)s)")
    p.add_argument("--tol", type=float, default=1e-9, help="max relative error (default %(default)g)")
    p.add_argument("--require", action="store_true", help="a missing pinocchio is an error, not a SKIP")
    p.add_argument("--from-fixture", action="store_true",
                   help="compare with the stored tests/fixtures/<robot>.json (no pinocchio needed)")
    p.add_argument("--regenerate", action="store_true", help="rewrite tests/fixtures/*.json and exit")
    args = p.parse_args(argv)

    have_pin = True
    try:
        pf.import_pin()
    except ImportError as e:
        have_pin = False
        pin_error = e
    if not have_pin and not args.from_fixture:
        if args.require:
            print(f"ERROR: pinocchio is required but not importable: {pin_error}")
            return 2
        print(f"SKIP: pinocchio not importable ({pin_error}); install with: pip install pin")
        return 0

    if args.regenerate:
        return pf.main((["-n", str(args.n)]) + args.urdf + [os.path.join(REPO, "robots", r + ".urdf") for r in args.robot])

    jobs = []  # (label, urdf path, robot name or None)
    for r in args.robot:
        jobs.append((f"{r} (generated)", os.path.join(REPO, "robots", r + ".urdf"), r))
    for u in args.urdf:
        jobs.append((pf.rel_to_repo(u), os.path.abspath(u), None))
    if not jobs:
        jobs = [(pf.rel_to_repo(u), u, None) for u in pf.robot_urdfs()]
    if not jobs:
        print("SKIP: no robots/*.urdf")
        return 0

    cmd = eval_command(args.bin)
    failed = 0
    for label, urdf, robot in jobs:
        try:
            if args.from_fixture:
                fx_path = os.path.join(pf.FIXTURES, pf.robot_name(urdf) + ".json")
                with open(fx_path) as f:
                    fx = json.load(f)
                states, expected = fx["states"], fx["inverse"]["results"]
                source = f"fixture {pf.rel_to_repo(fx_path)} ({fx['generator']})"
            else:
                model = pf.Robot(urdf)
                states = model.random_states(args.n, pf.robot_seed(pf.robot_name(urdf), args.seed))
                expected = [model.rnea(st) for st in states]
                source = "pinocchio rnea"
            results = run_eval(cmd, states, urdf=pf.rel_to_repo(urdf), robot=robot)
            err, where = compare(results, expected)
        except Exception as e:  # report and go on with the other robots
            print(f"FAIL {label}: {e}")
            failed += 1
            continue
        ok = err <= args.tol
        failed += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {label}: {len(states)} states vs {source}: "
              f"max rel err {err:.3e} (tol {args.tol:g})" + ("" if ok else f"; worst at {where}"))
    print(f"{len(jobs) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

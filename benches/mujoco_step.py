#!/usr/bin/env python3
"""MuJoCo stepping the same model as the aerovdc plant, for benches/sim_speed.sh.

The URDF is loaded as tests/oracle/mujoco_openloop.py loads it (MjSpec, a free joint on the
root, RK4 at the plant's substep), started in hover with the rotors spinning, and stepped
for the given simulated duration by mj_step in C (`nstep`, no Python per step). The rotor
aerodynamics are not applied (a Python passive callback would time Python, not MuJoCo), so
MuJoCo does less per step than the aerovdc plant (no aerodynamics, ESCs, motors, battery).

    .venv-oracle/bin/python benches/mujoco_step.py robots/thesis_octo_arm3.urdf --dt 4.901960784313725e-4 --seconds 1

Prints one line: `mujoco <version> <urdf> dt=<dt> simulated=<s> wall=<s> x_real_time=<f>`
(the best of --repeat runs).
"""

from __future__ import annotations

import argparse
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("urdf")
    ap.add_argument("--dt", type=float, required=True, help="RK4 step (s)")
    ap.add_argument("--seconds", type=float, default=1.0, help="simulated time per run (s)")
    ap.add_argument("--repeat", type=int, default=5, help="runs; the fastest is reported")
    ap.add_argument("--rotor-speed", type=float, default=600.0, help="initial rotor speed (rad/s)")
    args = ap.parse_args()
    try:
        import mujoco
    except ImportError as e:
        print(f"SKIP: {e}")
        return 0

    spec = mujoco.MjSpec.from_file(args.urdf)
    spec.body(spec.bodies[1].name).add_freejoint()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = args.dt
    m = spec.compile()
    d = mujoco.MjData(m)
    steps = round(args.seconds / args.dt)
    best = float("inf")
    for _ in range(args.repeat):
        mujoco.mj_resetData(m, d)
        for j in range(m.njnt):
            name = m.joint(j).name
            if "rotor" in name.lower() or "prop" in name.lower():
                d.qvel[m.jnt_dofadr[j]] = args.rotor_speed
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=steps)
        best = min(best, time.perf_counter() - t0)
    sim = steps * args.dt
    print(
        f"mujoco {mujoco.__version__} {args.urdf} dt={args.dt:.6g} simulated={sim:.3f} "
        f"wall={best:.6f} x_real_time={sim / best:.1f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

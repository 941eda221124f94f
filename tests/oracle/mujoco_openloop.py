#!/usr/bin/env python3
"""MuJoCo open-loop cross-check of the plant simulator (runtime/sim/src/plant.rs).

The Rust test runtime/tests/sim_mujoco.rs integrates robots/thesis_sim_octo_arm2.urdf for 2 s
under a fixed open-loop input (rotor motor torques balancing the drag at the hover speed,
rotor speeds within 0.2 % of hover, a small arm torque, gravity, rotor aerodynamics (3.28)) with
the plant's RK4 at 2 kHz and writes a CSV. This script replays the same initial state and
input in MuJoCo and compares the trajectories:

- the URDF is loaded with MjSpec, a free joint is added to the root (MuJoCo welds a URDF root
  to the world), RK4 at the CSV's dt;
- the thesis' rotor aerodynamics, thrust kT*w^2 along the rotor axis and drag torque
  -kQ*w*|w| about it, are applied in a passive-force callback (mjcb_passive), so they are
  re-evaluated at every RK4 stage exactly as the Rust plant does (xfrc_applied would freeze
  them over a step);
- motor and arm torques go to qfrc_applied.

    .venv-oracle/bin/python tests/oracle/mujoco_openloop.py             # runs cargo itself
    .venv-oracle/bin/python tests/oracle/mujoco_openloop.py --csv ours.csv
    .venv-oracle/bin/python tests/oracle/mujoco_openloop.py --tol-pos 1e-6 --tol-att 1e-6

Prints the max position / attitude / joint deviations; exits 1 above the tolerances, and 0
with "SKIP: ..." when mujoco or numpy is missing (--require makes that exit 2).
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def read_csv(path):
    """Header dict (the '# key=value' lines) and the rows as lists of floats."""
    header, cols, rows = {}, None, []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            if line.startswith("#"):
                key, _, value = line[1:].strip().partition("=")
                header[key] = value
            elif cols is None:
                cols = line.split(",")
            else:
                rows.append([float(x) for x in line.split(",")])
    return header, cols, rows


def rotation_zyx(roll, pitch, yaw, np):
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def rotation_angle(ra, rb, np):
    """Angle of ra^T rb (rad), accurate for small angles."""
    e = ra.T @ rb
    w = 0.5 * np.array([e[2, 1] - e[1, 2], e[0, 2] - e[2, 0], e[1, 0] - e[0, 1]])
    return math.atan2(np.linalg.norm(w), 0.5 * (np.trace(e) - 1.0))


def produce_csv(path):
    env = dict(os.environ, AEROVDC_MUJOCO_OUT=path)
    cmd = ["cargo", "test", "-p", "aerovdc-sim", "--release", "--test", "sim_mujoco",
           "--", "--ignored"]
    print("running:", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, cwd=REPO, env=env, check=True, stdout=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--csv", help="trajectory written by the Rust test (default: run cargo)")
    ap.add_argument("--tol-pos", type=float, default=1e-6, help="max position deviation (m)")
    ap.add_argument("--tol-att", type=float, default=1e-6, help="max attitude deviation (rad)")
    ap.add_argument("--require", action="store_true", help="missing mujoco is an error")
    args = ap.parse_args()

    try:
        import mujoco
        import numpy as np
    except ImportError as e:  # pragma: no cover
        print(f"SKIP: {e}")
        return 2 if args.require else 0

    if args.csv:
        path = args.csv
    else:
        path = os.path.join(tempfile.mkdtemp(prefix="aerovdc-mujoco-"), "ours.csv")
        produce_csv(path)
    header, cols, rows = read_csv(path)
    dt = float(header["dt"])
    joints = header["joints"].split(",")
    tau = [float(x) for x in header["tau"].split(",")]
    rotors = []
    for item in header["rotors"].split(","):
        name, kt, kq = item.split(":")
        rotors.append((name, float(kt), float(kq)))
    nj = len(joints)

    spec = mujoco.MjSpec.from_file(header["urdf"])
    root = spec.bodies[1].name  # bodies[0] is the world
    spec.body(root).add_freejoint()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = dt
    m = spec.compile()
    d = mujoco.MjData(m)
    jid = {n: m.joint(n).id for n in joints}
    qadr = {n: m.jnt_qposadr[jid[n]] for n in joints}
    vadr = {n: m.jnt_dofadr[jid[n]] for n in joints}
    rotor_set = [(jid[n], m.jnt_bodyid[jid[n]], vadr[n], kt, kq) for n, kt, kq in rotors]

    def state_of(row):
        p = np.array(row[1:4])
        e = row[4:7]
        q = row[7:7 + nj]
        v = row[7 + nj:7 + nj + 6 + nj]
        return p, e, q, v

    # Initial state: qpos = [p, quat (w x y z), hinge angles], qvel = [R v, omega (body), qd].
    p, e, q, v = state_of(rows[0])
    r0 = rotation_zyx(*e, np)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r0.flatten())
    d.qpos[0:3] = p
    d.qpos[3:7] = quat
    d.qvel[0:3] = r0 @ np.array(v[0:3])
    d.qvel[3:6] = v[3:6]
    for k, n in enumerate(joints):
        d.qpos[qadr[n]] = q[k]
        d.qvel[vadr[n]] = v[6 + k]
        d.qfrc_applied[vadr[n]] = tau[k]

    def aero(model, data):
        for j, body, dof, kt, kq in rotor_set:
            w = data.qvel[dof]
            axis = data.xaxis[j]
            force = kt * w * w * axis
            torque = -kq * w * abs(w) * axis
            mujoco.mj_applyFT(model, data, force, torque, data.xanchor[j], body,
                              data.qfrc_passive)

    mujoco.set_mjcb_passive(aero)
    try:
        worst = {"position (m)": 0.0, "attitude (rad)": 0.0, "arm joints (rad)": 0.0,
                 "rotor angles (rad)": 0.0, "base twist": 0.0, "joint rates (rad/s)": 0.0}
        mujoco.mj_forward(m, d)
        step = 0
        for row in rows:
            target = round(row[0] / dt)
            while step < target:
                mujoco.mj_step(m, d)
                step += 1
            p, e, q, v = state_of(row)
            # From qpos: after mj_step, d.xmat still holds the kinematics of the step's start.
            r_flat = np.zeros(9)
            mujoco.mju_quat2Mat(r_flat, d.qpos[3:7])
            r_mj = r_flat.reshape(3, 3)
            dev_p = np.linalg.norm(d.qpos[0:3] - p)
            dev_a = rotation_angle(r_mj, rotation_zyx(*e, np), np)
            v_lin_body = r_mj.T @ d.qvel[0:3]
            twist_mj = np.concatenate([v_lin_body, d.qvel[3:6]])
            dev_v = np.max(np.abs(twist_mj - np.array(v[0:6])))
            arm = [k for k, n in enumerate(joints) if n not in {r[0] for r in rotors}]
            rot = [k for k, n in enumerate(joints) if n in {r[0] for r in rotors}]
            dq = [abs(d.qpos[qadr[joints[k]]] - q[k]) for k in range(nj)]
            dqd = [abs(d.qvel[vadr[joints[k]]] - v[6 + k]) for k in range(nj)]
            worst["position (m)"] = max(worst["position (m)"], dev_p)
            worst["attitude (rad)"] = max(worst["attitude (rad)"], dev_a)
            worst["arm joints (rad)"] = max([worst["arm joints (rad)"]] + [dq[k] for k in arm])
            worst["rotor angles (rad)"] = max([worst["rotor angles (rad)"]] + [dq[k] for k in rot])
            worst["base twist"] = max(worst["base twist"], dev_v)
            worst["joint rates (rad/s)"] = max([worst["joint rates (rad/s)"]] + dqd)
    finally:
        mujoco.set_mjcb_passive(None)

    last = rows[-1]
    moved = np.linalg.norm(np.array(last[1:4]) - np.array(rows[0][1:4]))
    print(f"MuJoCo {mujoco.__version__} RK4 vs aerovdc plant RK4, dt = {dt} s, "
          f"{rows[-1][0]:.3f} s, base moved {moved:.3f} m, final Euler {np.round(last[4:7], 4)}")
    for k, x in worst.items():
        print(f"  max deviation {k:20s} {x:.3e}")
    ok = worst["position (m)"] <= args.tol_pos and worst["attitude (rad)"] <= args.tol_att
    print("PASS" if ok else f"FAIL (tolerances {args.tol_pos} m, {args.tol_att} rad)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Self-checks of the Pinocchio oracle: its conventions and its fixtures.

    .venv-oracle/bin/python tests/oracle/self_check.py [URDF ...] [--require]

For each URDF (default: robots/*.urdf) it checks, on random states, that
 1. euler_zyx_to_R(roll, pitch, yaw) == Rz(yaw) Ry(pitch) Rx(roll) == pin.rpy.rpyToMatrix,
    and that the quaternion put into q[3:7] (x, y, z, w) makes Pinocchio's base
    placement data.oMi[1].rotation equal to R;
 2. base_twist is in the base frame: pin.integrate(q, v dt) moves the base
    origin by R v_lin dt and turns it by R exp(w dt);
 3. gravity: rnea(q, 0, 0)[0:6] == [m R^T g_up; c x m R^T g_up] with c the
    whole-robot centre of mass in B0 and g_up = (0, 0, 9.81);
 4. power balance by central finite differences: d/dt(kinetic + potential)
    == v . rnea(q, v, a) along q(t) = integrate(q0, v t + a t^2/2), which
    checks that a is the component-wise derivative of v and that the base
    wrench is paired with the base-frame twist;
 5. locked joints: the reduced model equals Pinocchio's model of the same URDF
    rewritten with the locked joints as type="fixed";
and then runs the fixture self-check (pinocchio_fixtures.check_fixture:
stored rnea/aba/crba == fresh, M a + nle == rnea, rnea(aba(tau)) == tau) on
every tests/fixtures/*.json.

Exits 0 with SKIP when pinocchio is missing, unless --require.
"""

from __future__ import annotations

import argparse
import glob
import math
import os
import re
import sys
import tempfile

try:
    import numpy as np
except ImportError:  # reported as SKIP in main()
    np = None

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pinocchio_fixtures as pf  # noqa: E402


def check_robot(path, n=16, seed=7):
    pin = pf.import_pin()
    robot = pf.Robot(path)
    model, data = robot.model, robot.data
    worst = {}

    def note(key, e):
        worst[key] = max(worst.get(key, 0.0), float(e))

    states = robot.random_states(n, seed)
    mtot = sum(model.inertias[i].mass for i in range(1, model.njoints))
    g_up = np.array([0.0, 0.0, 9.81])
    for st in states:
        roll, pitch, yaw = st["base_euler_zyx"]
        R = pf.euler_zyx_to_R(roll, pitch, yaw)
        # 1. Euler and quaternion
        c, s = math.cos, math.sin
        Rz = np.array([[c(yaw), -s(yaw), 0], [s(yaw), c(yaw), 0], [0, 0, 1]])
        Ry = np.array([[c(pitch), 0, s(pitch)], [0, 1, 0], [-s(pitch), 0, c(pitch)]])
        Rx = np.array([[1, 0, 0], [0, c(roll), -s(roll)], [0, s(roll), c(roll)]])
        note("R vs Rz Ry Rx", np.abs(R - Rz @ Ry @ Rx).max())
        note("R vs pin.rpy.rpyToMatrix", np.abs(R - pin.rpy.rpyToMatrix(roll, pitch, yaw)).max())
        q, v, a = robot.qva(st)
        x, y, z, w = q[3:7]
        Rq = pin.Quaternion(w, x, y, z).toRotationMatrix()  # constructor takes w first!
        note("quaternion (x,y,z,w) -> R", np.abs(Rq - R).max())
        pin.forwardKinematics(model, data, q)
        note("data.oMi[1] rotation vs R", np.abs(data.oMi[1].rotation - R).max())
        note("data.oMi[1] translation vs p", np.abs(data.oMi[1].translation - q[0:3]).max())

        # 2. local-frame base velocity
        dt = 1e-7
        vb = np.zeros(model.nv)
        vb[0:6] = v[0:6]
        q2 = pin.integrate(model, q, vb * dt)
        dp = (q2[0:3] - q[0:3]) / dt
        note("integrate: dp/dt vs R v_lin (rel)", np.abs(dp - R @ v[0:3]).max() / max(1, np.abs(v[0:3]).max()))
        R2 = pin.Quaternion(q2[6], q2[3], q2[4], q2[5]).toRotationMatrix()
        note("integrate: R' vs R exp(w dt)", np.abs(R2 - R @ pin.exp3(v[3:6] * dt)).max())

        # 3. gravity
        tau_g = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))
        com_w = pin.centerOfMass(model, data, q)
        c_b = R.T @ (com_w - q[0:3])
        f = mtot * (R.T @ g_up)
        note("gravity force (rel)", np.abs(tau_g[0:3] - f).max() / np.abs(f).max())
        note("gravity moment (rel)", np.abs(tau_g[3:6] - np.cross(c_b, f)).max() / max(1, np.abs(f).max()))

        # 4. power balance
        tau = pin.rnea(model, data, q, v, a)

        def energy(t):
            qt = pin.integrate(model, q, v * t + 0.5 * a * t * t)
            vt = v + a * t
            M = np.array(pin.crba(model, data, qt))
            M = np.triu(M) + np.triu(M, 1).T
            comz = pin.centerOfMass(model, data, qt)[2]
            return 0.5 * vt @ M @ vt + mtot * 9.81 * comz

        h = 1e-5
        dE = (energy(h) - energy(-h)) / (2 * h)
        P = float(v @ tau)
        scale = max(1.0, float(np.abs(v * tau).sum()))
        note("power balance dE/dt vs v.tau (rel)", abs(dE - P) / scale)

    # 5. locked joints vs a URDF with them as fixed
    locked = robot.info.locked()
    if locked:
        text = open(path).read()
        for name in locked:
            pat = re.compile(r'(<joint\b[^>]*\bname="%s"[^>]*\btype=")revolute(")' % re.escape(name))
            pat2 = re.compile(r'(<joint\b[^>]*\btype=")revolute("[^>]*\bname="%s")' % re.escape(name))
            text, k = pat.subn(r"\1fixed\2", text)
            if not k:
                text, k = pat2.subn(r"\1fixed\2", text)
            assert k == 1, f"could not rewrite joint {name}"
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as tf:
            tf.write(text)
            tmp = tf.name
        try:
            fixed = pin.buildModelFromUrdf(tmp, pin.JointModelFreeFlyer())
            fdata = fixed.createData()
            assert list(fixed.names) == list(model.names), (list(fixed.names), list(model.names))
            for st in states:
                q, v, a = robot.qva(st)
                e = pf.rel_err(pin.rnea(fixed, fdata, q, v, a), pin.rnea(model, data, q, v, a))
                note("locked joints vs type=fixed rnea", e)
        finally:
            os.unlink(tmp)

    tol = {
        "integrate: dp/dt vs R v_lin (rel)": 1e-6,
        "integrate: R' vs R exp(w dt)": 1e-12,
        "power balance dE/dt vs v.tau (rel)": 1e-6,
    }
    ok = True
    for k, e in worst.items():
        t = tol.get(k, 1e-10)
        flag = "ok  " if e <= t else "FAIL"
        ok &= e <= t
        print(f"  {flag} {robot.info.name}: {k:40s} {e:.3e}  (tol {t:g})")
    return ok


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("urdfs", nargs="*")
    p.add_argument("--fixtures", default=pf.FIXTURES, help="fixture directory to self-check")
    p.add_argument("--require", action="store_true", help="a missing pinocchio is an error")
    args = p.parse_args(argv)
    try:
        pf.import_pin()
    except ImportError as e:
        if args.require:
            print(f"ERROR: pinocchio is required but not importable: {e}")
            return 2
        print(f"SKIP: pinocchio not importable ({e})")
        return 0
    urdfs = args.urdfs or pf.robot_urdfs()
    ok = True
    for u in urdfs:
        print(f"conventions: {pf.rel_to_repo(u)}")
        ok &= check_robot(u)
    for fx in sorted(glob.glob(os.path.join(args.fixtures, "*.json"))):
        good, _ = pf.check_fixture(fx)
        print(f"  {'ok  ' if good else 'FAIL'} fixture {pf.rel_to_repo(fx)}")
        ok &= good
    if not urdfs and not glob.glob(os.path.join(args.fixtures, "*.json")):
        print("SKIP: no robots/*.urdf and no fixtures")
        return 0
    print("self-check passed" if ok else "self-check FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

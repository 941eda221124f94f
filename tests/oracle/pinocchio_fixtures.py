#!/usr/bin/env python3
"""Pinocchio oracle: random eval-format states and their rigid-body dynamics.

For every robots/*.urdf (or the URDFs named on the command line) this writes
tests/fixtures/<robot>.json with seeded random states in the `aerovdc eval`
format of docs/conventions.md, Pinocchio's inverse dynamics (rnea) for them,
forward dynamics (aba) for perturbed generalized forces, and the mass matrix
(crba) of the first state.

    .venv-oracle/bin/python tests/oracle/pinocchio_fixtures.py            # all robots
    .venv-oracle/bin/python tests/oracle/pinocchio_fixtures.py -n 64 robots/x.urdf
    .venv-oracle/bin/python tests/oracle/pinocchio_fixtures.py --check    # self-check fixtures

The module is also imported by compare_eval.py and self_check.py. Importing it
does not import pinocchio; `load_robot` does.

Conventions (docs/conventions.md, shared/design/oracles.md):
- R_I_B0 = Rz(yaw) Ry(pitch) Rx(roll); q[3:7] = quaternion of R as (x, y, z, w).
- Pinocchio v[0:6] = [v; w] of the base in the base frame = "base_twist";
  a[0:6] = d/dt of those components = "base_twist_dot".
- rnea tau[0:6] = base wrench [f; m] about the base origin in the base frame.
- A `continuous` joint takes two q entries [cos q, sin q] (nq > nv).
- A revolute joint whose <limit> gives lower == upper is FIXED for aerovdc's
  front-end. Pinocchio would keep it as a revolute joint, so it is locked at
  q = 0 with pin.buildReducedModel and left out of the state's "joints".
"""

from __future__ import annotations

import argparse
import glob
import json
import math
import os
import sys
import xml.etree.ElementTree as ET
import zlib

try:  # numpy comes with pinocchio; without it only the pure helpers work
    import numpy as np
except ImportError:  # pragma: no cover
    np = None

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FIXTURES = os.path.join(REPO, "tests", "fixtures")
DEFAULT_N = 64
DEFAULT_SEED = 20240601


# --------------------------------------------------------------------------
# URDF reading (plain XML, so the rotor declarations are seen too)
# --------------------------------------------------------------------------

class UrdfInfo:
    """What the oracle needs from the raw URDF, independently of Pinocchio."""

    def __init__(self, path: str):
        self.path = path
        root = ET.parse(path).getroot()
        self.name = root.get("name", os.path.splitext(os.path.basename(path))[0])
        self.joints = {}  # name -> dict(type, parent, child, lower, upper)
        self.joint_order = []  # URDF declaration order
        for j in root.findall("joint"):
            name = j.get("name")
            lim = j.find("limit")
            lower = upper = None
            if lim is not None:
                if lim.get("lower") is not None:
                    lower = float(lim.get("lower"))
                if lim.get("upper") is not None:
                    upper = float(lim.get("upper"))
            self.joints[name] = dict(
                type=j.get("type"),
                parent=j.find("parent").get("link"),
                child=j.find("child").get("link"),
                lower=lower,
                upper=upper,
            )
            self.joint_order.append(name)

        # Rotors: RotorS motor_model plugins (<gazebo><plugin><jointName>) and
        # the project's own <aerovdc><rotor joint="..."/> extension.
        declared = []
        for plugin in root.iter("plugin"):
            jn = plugin.find("jointName")
            if jn is not None and jn.text and jn.text.strip():
                declared.append(jn.text.strip())
        for ext in root.iter("aerovdc"):
            for r in ext.iter("rotor"):
                if r.get("joint"):
                    declared.append(r.get("joint"))
        self.rotor_source = "declared"
        if not declared:
            # Fallback heuristic: continuous joints named like rotors/props.
            self.rotor_source = "name heuristic"
            for name in self.joint_order:
                j = self.joints[name]
                key = (name + " " + j["child"]).lower()
                if j["type"] == "continuous" and ("rotor" in key or "prop" in key):
                    declared.append(name)
        self.rotors = set(d for d in declared if d in self.joints)

    def is_locked(self, name: str) -> bool:
        """aerovdc's front-end treats revolute joints with lower == upper as fixed."""
        j = self.joints[name]
        return (
            j["type"] == "revolute"
            and j["lower"] is not None
            and j["upper"] is not None
            and j["lower"] == j["upper"]
        )

    def movable(self):
        return [
            n
            for n in self.joint_order
            if self.joints[n]["type"] in ("revolute", "continuous", "prismatic")
            and not self.is_locked(n)
        ]

    def locked(self):
        return [n for n in self.joint_order if self.joints[n]["type"] in ("revolute", "continuous", "prismatic") and self.is_locked(n)]


def robot_urdfs():
    return sorted(glob.glob(os.path.join(REPO, "robots", "*.urdf")))


def rel_to_repo(path: str) -> str:
    ap = os.path.abspath(path)
    if ap.startswith(REPO + os.sep):
        return os.path.relpath(ap, REPO)
    return ap


def robot_name(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


# --------------------------------------------------------------------------
# Pinocchio model
# --------------------------------------------------------------------------

def import_pin():
    import pinocchio as pin  # noqa: F401  (ImportError is handled by callers)

    return pin


class Robot:
    """A Pinocchio free-flyer model of a URDF, with locked joints removed."""

    def __init__(self, path: str):
        pin = import_pin()
        self.pin = pin
        self.path = path
        self.info = UrdfInfo(path)
        full = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        lock_ids = [full.getJointId(n) for n in self.info.locked()]
        if lock_ids:
            # Reference configuration: neutral = 0 for every joint (cos=1, sin=0).
            model = pin.buildReducedModel(full, lock_ids, pin.neutral(full))
        else:
            model = full
        self.model = model
        self.data = model.createData()
        names = list(model.names)
        assert names[0] == "universe" and names[1] == "root_joint", names[:2]
        assert model.joints[1].shortname() == "JointModelFreeFlyer"
        self.joint_names = names[2:]  # Pinocchio (tree / idx_v) order
        expected = set(self.info.movable())
        if set(self.joint_names) != expected:
            raise RuntimeError(
                f"{path}: Pinocchio joints {sorted(self.joint_names)} != movable URDF joints {sorted(expected)}"
            )
        self.kind = {}  # name -> 'rotor' | 'revolute' | 'continuous' | 'prismatic'
        self.idx_q = {}
        self.idx_v = {}
        self.nq_j = {}
        for n in self.joint_names:
            jid = model.getJointId(n)
            jm = model.joints[jid]
            assert jm.nv == 1, (n, jm.shortname())
            self.idx_q[n] = jm.idx_q
            self.idx_v[n] = jm.idx_v
            self.nq_j[n] = jm.nq
            t = self.info.joints[n]["type"]
            # Continuous <-> nq == 2 ([cos, sin]); check Pinocchio agrees.
            assert (jm.nq == 2) == (t == "continuous"), (n, t, jm.shortname())
            self.kind[n] = "rotor" if n in self.info.rotors else t
        self.rotors = [n for n in self.joint_names if self.kind[n] == "rotor"]
        self.arm = [n for n in self.joint_names if self.kind[n] != "rotor"]

    # ---- state <-> (q, v, a) ----

    def qva(self, state):
        model = self.model
        q = np.zeros(model.nq)
        v = np.zeros(model.nv)
        a = np.zeros(model.nv)
        q[0:3] = state["base_position"]
        R = euler_zyx_to_R(*state["base_euler_zyx"])
        q[3:7] = quat_xyzw(self.pin, R)
        v[0:6] = state["base_twist"]
        a[0:6] = state["base_twist_dot"]
        joints = state["joints"]
        if set(joints) != set(self.joint_names):
            raise KeyError(f"state joints {sorted(joints)} != model joints {sorted(self.joint_names)}")
        for n in self.joint_names:
            j = joints[n]
            iq, iv = self.idx_q[n], self.idx_v[n]
            if self.nq_j[n] == 2:
                q[iq] = math.cos(j["q"])
                q[iq + 1] = math.sin(j["q"])
            else:
                q[iq] = j["q"]
            v[iv] = j["qd"]
            a[iv] = j["qdd"]
        return q, v, a

    def split(self, vec):
        """A vector of size nv -> ([6 base entries], {joint: value})."""
        return [float(x) for x in vec[0:6]], {n: float(vec[self.idx_v[n]]) for n in self.joint_names}

    def join(self, base6, per_joint):
        vec = np.zeros(self.model.nv)
        vec[0:6] = base6
        if set(per_joint) != set(self.joint_names):
            raise KeyError(f"joints {sorted(per_joint)} != model joints {sorted(self.joint_names)}")
        for n, x in per_joint.items():
            vec[self.idx_v[n]] = x
        return vec

    # ---- dynamics ----

    def rnea(self, state):
        q, v, a = self.qva(state)
        tau = self.pin.rnea(self.model, self.data, q, v, a)
        bw, je = self.split(tau)
        return {"base_wrench": bw, "joint_effort": je}

    def aba(self, state, base_wrench, joint_effort):
        q, v, _ = self.qva(state)
        tau = self.join(base_wrench, joint_effort)
        ddq = self.pin.aba(self.model, self.data, q, v, tau)
        return self.split(ddq)

    def mass_matrix(self, state, order):
        q, _, _ = self.qva(state)
        M = np.array(self.pin.crba(self.model, self.data, q))
        M = np.triu(M) + np.triu(M, 1).T  # crba is only guaranteed on the upper triangle
        idx = list(range(6)) + [self.idx_v[n] for n in order]
        return M[np.ix_(idx, idx)]

    # ---- random states ----

    def random_state(self, rng):
        roll = rng.uniform(-1.2, 1.2)
        pitch = rng.uniform(-1.2, 1.2)
        yaw = rng.uniform(-2 * math.pi, 2 * math.pi)
        st = {
            "base_position": [float(x) for x in rng.uniform(-5.0, 5.0, 3)],
            "base_euler_zyx": [float(roll), float(pitch), float(yaw)],
            "base_twist": [float(x) for x in np.concatenate([rng.uniform(-3, 3, 3), rng.uniform(-2, 2, 3)])],
            "base_twist_dot": [float(x) for x in np.concatenate([rng.uniform(-6, 6, 3), rng.uniform(-6, 6, 3)])],
            "joints": {},
        }
        for n in self.joint_names:
            info = self.info.joints[n]
            k = self.kind[n]
            if k == "rotor":
                q = rng.uniform(-math.pi, math.pi)
                qd = rng.choice([-1.0, 1.0]) * rng.uniform(200.0, 1000.0)
                qdd = rng.uniform(-5000.0, 5000.0)
            elif k == "prismatic":
                lo = info["lower"] if info["lower"] is not None else -0.1
                hi = info["upper"] if info["upper"] is not None else 0.1
                q = rng.uniform(lo, hi)
                qd = rng.uniform(-0.5, 0.5)
                qdd = rng.uniform(-2.0, 2.0)
            elif k == "continuous":
                q = rng.uniform(-math.pi, math.pi)
                qd = rng.uniform(-3.0, 3.0)
                qdd = rng.uniform(-8.0, 8.0)
            else:  # revolute arm joint
                lo = info["lower"] if info["lower"] is not None else -math.pi
                hi = info["upper"] if info["upper"] is not None else math.pi
                q = rng.uniform(lo, hi)
                qd = rng.uniform(-3.0, 3.0)
                qdd = rng.uniform(-8.0, 8.0)
            st["joints"][n] = {"q": float(q), "qd": float(qd), "qdd": float(qdd)}
        return st

    def random_states(self, n, seed):
        rng = np.random.default_rng(seed)
        return [self.random_state(rng) for _ in range(n)]

    def random_force_perturbation(self, state, rng):
        """A random generalized force, scaled per coordinate by the mass-matrix
        diagonal so every acceleration changes by O(1..10) units."""
        q, _, _ = self.qva(state)
        M = np.array(self.pin.crba(self.model, self.data, q))
        d = np.diag(M)
        return d * rng.uniform(-10.0, 10.0, self.model.nv)


def euler_zyx_to_R(roll, pitch, yaw):
    """R_I_B0 = Rz(yaw) Ry(pitch) Rx(roll) (conventions.md)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def quat_xyzw(pin, R):
    """Pinocchio free-flyer quaternion entries q[3:7] (x, y, z, w) for rotation R."""
    quat = pin.Quaternion(R)
    quat.normalize()
    return np.array(quat.coeffs())  # Eigen coeffs() order is (x, y, z, w)


# --------------------------------------------------------------------------
# Fixture generation
# --------------------------------------------------------------------------

def robot_seed(name: str, seed: int) -> int:
    return (seed + zlib.crc32(name.encode())) % (2**32)


def build_fixture(path: str, n: int = DEFAULT_N, seed: int = DEFAULT_SEED):
    pin = import_pin()
    robot = Robot(path)
    name = robot_name(path)
    s = robot_seed(name, seed)
    states = robot.random_states(n, s)
    inverse = [robot.rnea(st) for st in states]
    rng = np.random.default_rng(s + 1)
    forward = []
    for st, inv in zip(states, inverse):
        tau0 = robot.join(inv["base_wrench"], inv["joint_effort"])
        tau = tau0 + robot.random_force_perturbation(st, rng)
        bw, je = robot.split(tau)
        acc_base, acc_j = robot.aba(st, bw, je)
        forward.append(
            {
                "generalized_force": {"base_wrench": bw, "joint_effort": je},
                "base_twist_dot": acc_base,
                "joint_qdd": acc_j,
            }
        )
    order = sorted(robot.joint_names)
    M = robot.mass_matrix(states[0], order)
    return {
        "robot": name,
        "urdf": rel_to_repo(path),
        "generator": f"pinocchio {pin.__version__}",
        "seed": s,
        "notes": (
            "states: eval format (docs/conventions.md). inverse.results[i]: pin.rnea for states[i]. "
            "forward[i]: pin.aba at states[i]'s q and velocities (its qdd are ignored) under "
            "generalized_force; base_twist_dot is [dv; dw] in the base frame. mass_matrix: pin.crba at "
            "states[state_index], coordinates [base twist 6; joints in joint_order]. "
            "Locked joints (revolute, lower == upper) are fixed at 0 and absent."
        ),
        "rotor_joints": robot.rotors,
        "arm_joints": robot.arm,
        "locked_joints": robot.info.locked(),
        "states": states,
        "inverse": {"results": inverse},
        "forward": forward,
        "mass_matrix": {
            "state_index": 0,
            "joint_order": order,
            "rows": [[float(x) for x in row] for row in M],
        },
    }


def write_fixture(fx, out_dir=FIXTURES):
    os.makedirs(out_dir, exist_ok=True)
    out = os.path.join(out_dir, fx["robot"] + ".json")
    with open(out, "w") as f:
        f.write(dumps_fixture(fx))
    return out


def dumps_fixture(fx):
    """JSON with one state / result / matrix row per line (json uses repr() for
    floats: shortest round-trip, full double precision)."""

    def compact(x):
        return json.dumps(x, separators=(",", ":"))

    def lines(items, indent):
        pad = " " * indent
        return "[\n" + ",\n".join(pad + compact(it) for it in items) + "\n" + " " * (indent - 1) + "]"

    parts = []
    for k, v in fx.items():
        if k == "inverse":
            body = '{"results": ' + lines(v["results"], 2) + "}"
        elif k == "mass_matrix":
            rest = {kk: vv for kk, vv in v.items() if kk != "rows"}
            body = compact(rest)[:-1] + ',"rows":' + lines(v["rows"], 2) + "}"
        elif k in ("states", "forward"):
            body = lines(v, 2)
        else:
            body = compact(v)
        parts.append(f" {json.dumps(k)}: {body}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


# --------------------------------------------------------------------------
# Self-check of a fixture against a fresh Pinocchio computation
# --------------------------------------------------------------------------

def rel_err(got, exp):
    """max |got - exp| / max(1, |exp|) over entries."""
    got = np.asarray(got, float)
    exp = np.asarray(exp, float)
    return float(np.max(np.abs(got - exp) / np.maximum(1.0, np.abs(exp)))) if exp.size else 0.0


def check_fixture(fx_path, tol=1e-10, verbose=True):
    with open(fx_path) as f:
        fx = json.load(f)
    urdf = fx["urdf"] if os.path.isabs(fx["urdf"]) else os.path.join(REPO, fx["urdf"])
    robot = Robot(urdf)
    pin = robot.pin
    worst = {}

    def note(key, e):
        worst[key] = max(worst.get(key, 0.0), e)

    for st, inv, fwd in zip(fx["states"], fx["inverse"]["results"], fx["forward"]):
        q, v, a = robot.qva(st)
        # 1. stored rnea == fresh rnea
        tau = pin.rnea(robot.model, robot.data, q, v, a)
        note("rnea vs stored", rel_err(tau, robot.join(inv["base_wrench"], inv["joint_effort"])))
        # 2. M a + nle == rnea
        M = np.array(pin.crba(robot.model, robot.data, q))
        M = np.triu(M) + np.triu(M, 1).T
        nle = pin.nonLinearEffects(robot.model, robot.data, q, v)
        note("M*a + nle vs rnea", rel_err(M @ a + nle, tau))
        # 3. rnea(aba(tau_used)) == tau_used
        gf = fwd["generalized_force"]
        tau_used = robot.join(gf["base_wrench"], gf["joint_effort"])
        acc = robot.join(fwd["base_twist_dot"], fwd["joint_qdd"])
        note("rnea(stored aba) vs tau", rel_err(pin.rnea(robot.model, robot.data, q, v, acc), tau_used))
        note("aba vs stored", rel_err(pin.aba(robot.model, robot.data, q, v, tau_used), acc))
    mm = fx["mass_matrix"]
    Ms = np.array(mm["rows"])
    Mf = robot.mass_matrix(fx["states"][mm["state_index"]], mm["joint_order"])
    note("crba vs stored", rel_err(Mf, Ms))
    note("mass matrix asymmetry", float(np.max(np.abs(Ms - Ms.T))))
    if np.min(np.linalg.eigvalsh(Ms)) <= 0:
        worst["mass matrix not positive definite"] = float("inf")
    ok = all(e <= tol for e in worst.values())
    if verbose:
        for k, e in worst.items():
            print(f"  {fx['robot']}: {k:28s} {e:.3e}")
    return ok, worst


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("urdfs", nargs="*", help="URDF files (default: robots/*.urdf)")
    p.add_argument("-n", type=int, default=DEFAULT_N, help="states per robot (default %(default)s)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="base seed (default %(default)s)")
    p.add_argument("--out-dir", default=FIXTURES, help="output directory (default tests/fixtures)")
    p.add_argument("--check", action="store_true", help="self-check existing fixtures instead of writing")
    args = p.parse_args(argv)
    try:
        import_pin()
    except ImportError as e:
        print(f"pinocchio is not importable ({e}); install it: pip install pin", file=sys.stderr)
        return 2
    if args.check:
        files = (
            [os.path.join(args.out_dir, robot_name(u) + ".json") for u in args.urdfs]
            if args.urdfs
            else sorted(glob.glob(os.path.join(args.out_dir, "*.json")))
        )
        if not files:
            print("no fixtures to check")
            return 1
        bad = 0
        for fpath in files:
            ok, _ = check_fixture(fpath)
            print(f"{'ok  ' if ok else 'FAIL'} {rel_to_repo(fpath)}")
            bad += not ok
        return 1 if bad else 0
    urdfs = args.urdfs or robot_urdfs()
    if not urdfs:
        print("no URDF files (robots/*.urdf is empty)", file=sys.stderr)
        return 1
    for u in urdfs:
        fx = build_fixture(u, args.n, args.seed)
        out = write_fixture(fx, args.out_dir)
        print(
            f"wrote {rel_to_repo(out)}: {len(fx['states'])} states, "
            f"{len(fx['arm_joints'])} arm + {len(fx['rotor_joints'])} rotor joints, "
            f"locked {fx['locked_joints']}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

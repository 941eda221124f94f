"""Pinocchio's rnea and crba run symbolically in CasADi (cmeel-casadi-kin-dyn), emitted as C.

    python gen.py OUT_DIR URDF...

For each URDF, writes OUT_DIR/<robot>_rnea.{c,h} and OUT_DIR/<robot>_crba.{c,h} (C functions
named `<robot>_rnea`, `<robot>_crba`) and prints one JSON line with their operation counts.

The inputs are the ones of aerovdc's kernels: the base position, its roll-pitch-yaw angles and
the joint angles (`th`), the base twist and the joint rates (`v`), their derivatives (`a`).
Pinocchio's configuration is built from them inside the function (quaternion of the Euler
angles, cos and sin of each continuous joint), so every function computes its own sin and cos
of the angles, like the generated kernels. Each function is re-wrapped with CasADi's common
subexpression elimination on. Its op count is the number of instructions that are neither an
input, an output nor a constant (sin and cos included).
"""

import json
import os
import sys

import casadi_kin_dyn  # noqa: F401  (must be imported before casadi)
import casadi as cs

NOT_OPS = {cs.OP_INPUT, cs.OP_OUTPUT, cs.OP_CONST}


def op_count(f):
    return sum(f.instruction_id(k) not in NOT_OPS for k in range(f.n_instructions()))


def pinocchio_q(kd, x, th):
    """Pinocchio's q = [x, quaternion (x, y, z, w), joints] from roll-pitch-yaw and joint angles."""
    cr, sr = cs.cos(th[0] / 2), cs.sin(th[0] / 2)
    cp, sp = cs.cos(th[1] / 2), cs.sin(th[1] / 2)
    cy, sy = cs.cos(th[2] / 2), cs.sin(th[2] / 2)
    quat = [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
    parts, k = [x] + quat, 3
    for joint in kd.joint_names()[2:]:  # after "universe" and the free-flyer "root_joint"
        if kd.joint_nq(joint) == 2:  # continuous joint: (cos, sin)
            parts += [cs.cos(th[k]), cs.sin(th[k])]
        else:
            parts.append(th[k])
        k += 1
    return cs.vertcat(*parts)


def main():
    out_dir, urdfs = sys.argv[1], sys.argv[2:]
    os.makedirs(out_dir, exist_ok=True)
    for path in urdfs:
        robot = os.path.basename(path)[: -len(".urdf")]
        ff = casadi_kin_dyn.CasadiKinDyn.JointType.FREE_FLYER
        kd = casadi_kin_dyn.CasadiKinDyn(open(path).read(), root_joint=ff)
        nv = kd.nv()
        x = cs.SX.sym("x", 3)
        th = cs.SX.sym("th", nv - 3)
        v = cs.SX.sym("v", nv)
        a = cs.SX.sym("a", nv)
        q = pinocchio_q(kd, x, th)
        funcs = {
            "rnea": cs.Function(f"{robot}_rnea", [x, th, v, a], [kd.rnea()(q, v, a)], {"cse": True}),
            "crba": cs.Function(f"{robot}_crba", [x, th], [kd.crba()(q)], {"cse": True}),
        }
        row = {"robot": robot, "nq": kd.nq(), "nv": nv, "casadi": cs.__version__}
        cwd = os.getcwd()
        os.chdir(out_dir)
        for kernel, f in funcs.items():
            f.generate(f"{f.name()}.c", {"with_header": True})
            row[f"{kernel}_ops"] = op_count(f)
        os.chdir(cwd)
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()

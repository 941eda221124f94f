#!/usr/bin/env python3
"""Independent sanity check of the robots/*.urdf files with Pinocchio (not part of the build).

Run:  .venv-oracle/bin/python tests/oracle/validate_robots.py [robots/*.urdf]

For each file: loads it with a free-flyer root, prints nq, nv, total mass, the rotors (from the
<aerovdc> extension or the RotorS motor_model plugin blocks), hover thrust per rotor and the hover
rotor speed sqrt(thrust/kT), checks every rotor axis is +z of the root frame, checks each inertial
(positive mass, positive definite, triangle inequality), and reports the rank of the arm's
end-effector Jacobian at q = 0.
"""
import glob, math, sys
import xml.etree.ElementTree as ET
import numpy as np
import pinocchio as pin

G = 9.81

def rotors_of(root):
    out = []
    ext = root.find('aerovdc')
    if ext is not None:
        for r in ext.findall('rotor'):
            out.append(dict(joint=r.get('joint'), kT=float(r.get('kT')), kQ=float(r.get('kQ')),
                            direction=r.get('direction'), max_speed=float(r.get('max_speed', 'nan'))))
        ee = ext.find('end_effector')
        return out, (ee.get('link') if ee is not None else None)
    for p in root.iter('plugin'):
        if p.get('filename', '').endswith('motor_model.so'):
            kT = float(p.findtext('motorConstant'))
            out.append(dict(joint=p.findtext('jointName'), kT=kT,
                            kQ=kT * float(p.findtext('momentConstant')),
                            direction=p.findtext('turningDirection'),
                            max_speed=float(p.findtext('maxRotVelocity'))))
    return out, None

def check_inertials(root):
    bad = []
    for l in root.findall('link'):
        i = l.find('inertial')
        if i is None:
            continue
        m = float(i.find('mass').get('value'))
        a = {k: float(v) for k, v in i.find('inertia').attrib.items()}
        I = np.array([[a['ixx'], a['ixy'], a['ixz']], [a['ixy'], a['iyy'], a['iyz']], [a['ixz'], a['iyz'], a['izz']]])
        ev = np.linalg.eigvalsh(I)
        if m <= 0 or ev.min() <= 0 or any(ev[j] + ev[k] < ev[3 - j - k] * (1 - 1e-9) for j, k in [(0, 1), (0, 2), (1, 2)]):
            bad.append((l.get('name'), m, ev))
    return bad

def main(paths):
    ok = True
    for path in paths:
        root = ET.parse(path).getroot()
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        data = model.createData()
        q0 = pin.neutral(model)
        M = pin.computeTotalMass(model)
        rotors, ee = rotors_of(root)
        m = len(rotors)
        names = [model.names[i] for i in range(2, model.njoints)]
        rotor_names = {r['joint'] for r in rotors}
        # a revolute joint whose lower and upper limits are both given and equal is fixed (RotorS
        # sensor mounts); Pinocchio keeps it as a joint, aerovdc merges it
        locked = {j.get('name') for j in root.findall('joint') if j.get('type') == 'revolute'
                  and j.find('limit') is not None and j.find('limit').get('lower') is not None
                  and float(j.find('limit').get('lower')) == float(j.find('limit').get('upper'))}
        arm = [n for n in names if n not in rotor_names and n not in locked]
        print(f'== {path}')
        print(f'   nq={model.nq} nv={model.nv} total mass={M:.5f} kg  rotors m={m}  arm joints={arm}' + (f' locked={sorted(locked)}' if locked else ''))
        pin.forwardKinematics(model, data, q0)
        pin.updateFramePlacements(model, data)
        base = data.oMi[1]
        kTs = {r['kT'] for r in rotors}
        for r in rotors:
            jid = model.getJointId(r['joint'])
            jm = model.joints[jid]
            pin.computeJointJacobians(model, data, q0)
            Jl = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL)
            col = Jl[:, jm.idx_v]
            ax = base.rotation.T @ data.oMi[jid].rotation @ col[3:]
            pos = (base.inverse() * data.oMi[jid]).translation
            if np.linalg.norm(ax - np.array([0, 0, 1])) > 1e-9:
                print(f'   !! rotor {r["joint"]} axis in B0 = {ax}'); ok = False
            r['pos'] = pos
        yaw = sum((1 if r['direction'] == 'ccw' else -1) for r in rotors)
        for kT in sorted(kTs):
            T = M * G / m
            print(f'   kT={kT:g}  hover thrust/rotor={T:.4f} N  hover speed={math.sqrt(T / kT):.1f} rad/s'
                  f'  (max_speed {min(r["max_speed"] for r in rotors):g}); ccw-cw={yaw}')
        rad = [float(np.hypot(*r['pos'][:2])) for r in rotors]
        print(f'   rotor radius {min(rad):.4f}..{max(rad):.4f} m, z {min(r["pos"][2] for r in rotors):.4f}..{max(r["pos"][2] for r in rotors):.4f} m')
        bad = check_inertials(root)
        if bad:
            print('   !! bad inertials', bad); ok = False
        if ee is None:
            ee = 'ee'
        if model.existFrame(ee):
            fid = model.getFrameId(ee)
            pin.computeJointJacobians(model, data, q0)
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL)
            arm_cols = [model.joints[model.getJointId(n)].idx_v for n in arm]
            Ja = J[:, arm_cols]
            sv = np.linalg.svd(Ja, compute_uv=False)
            p = (base.inverse() * data.oMf[fid]).translation
            print(f'   ee frame "{ee}" at q=0 in B0: {np.round(p, 4)}; arm Jacobian rank {np.linalg.matrix_rank(Ja, 1e-6)}'
                  f' of {len(arm_cols)}, singular values {np.round(sv, 4)}')
        # composite centre of mass in B0 at q = 0
        c = pin.centerOfMass(model, data, q0)
        print(f'   whole-system centre of mass at q=0 in B0: {np.round(c, 5)}')
    return ok

if __name__ == '__main__':
    paths = sys.argv[1:] or sorted(glob.glob('robots/*.urdf'))
    sys.exit(0 if main(paths) else 1)

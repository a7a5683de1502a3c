#!/usr/bin/env python3
"""Reference values of the spatial model from Pinocchio, for tests/spatial_model.rs.

Usage (Pinocchio from PyPI, e.g. in a venv):
    python3 -m venv /tmp/pin && /tmp/pin/bin/pip install pin
    /tmp/pin/bin/python scripts/pinocchio_model_check.py > tests/data/urdf/pinocchio_reference.txt

For each URDF robot of tests/data/urdf and a few configurations (base attitude as URDF rpy,
joint angles in rpl's θ order: arm 1 root to tip, then arm 2), Pinocchio with a free-flyer root
gives, with the root frame's origin at the world origin:
  com  the system CoM (W),
  h    the attitude-fixed, CoM-fixed joint inertia: the joint block of the mass matrix with the
       base translation eliminated (a Schur complement), n × n row-major,
  ib   Ĩ_b, the inertia about the system CoM: the angular × base-angular block of the
       centroidal momentum matrix A_g times R0ᵀ (Pinocchio's base rate is in the base frame),
  ibm  Ĩ_bm: the angular × joint block of A_g, 3 × n row-major,
  lin  M J_c: the linear × joint block of A_g, 3 × n row-major,
  tau  the joint torques for rates theta_dot and accelerations theta_ddot with zero base wrench
       at the zero-momentum base twist, from M u̇ + c = [0; τ] with Pinocchio's M (crba) and
       c (nle, no gravity); τ does not depend on how the base twist is represented.
tests/spatial_model.rs reads the output and compares rpl's values with it (no Python needed).
"""
import sys

import numpy as np
import pinocchio as pin

ROBOTS = [
    ("tests/data/urdf/two_arms.urdf", ["hand1", "hand2"], ["j1", "j2", "k1", "k2"]),
    (
        "tests/data/urdf/seven_dof_arms.urdf",
        ["a1_hand", "a2_hand"],
        [f"a{k}_j{i}" for k in (1, 2) for i in range(1, 8)],
    ),
]


def numbers(values):
    return " ".join(repr(float(v)) for v in np.asarray(values).ravel())


def main():
    rng = np.random.default_rng(20261217)
    print(f"# Pinocchio {pin.__version__} reference values; scripts/pinocchio_model_check.py")
    for path, tips, order in ROBOTS:
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        model.gravity.setZero()
        data = model.createData()
        n = len(order)
        joints = [model.joints[model.getJointId(name)] for name in order]
        idx_v = [j.idx_v for j in joints]
        for c in range(3):
            rpy = np.zeros(3) if c == 0 else rng.uniform(-1.5, 1.5, 3)
            theta = rng.uniform(-2.5, 2.5, n)
            rot = pin.rpy.rpyToMatrix(*rpy)
            q = pin.neutral(model)
            q[3:7] = pin.Quaternion(rot).coeffs()
            for joint, angle in zip(joints, theta):
                if joint.nq == 2:  # a continuous joint: (cos θ, sin θ)
                    q[joint.idx_q], q[joint.idx_q + 1] = np.cos(angle), np.sin(angle)
                else:
                    q[joint.idx_q] = angle
            com = pin.centerOfMass(model, data, q)
            mass = pin.crba(model, data, q)
            mass = np.triu(mass) + np.triu(mass, 1).T
            mm = mass[np.ix_(idx_v, idx_v)]
            mb = mass[np.ix_(idx_v, [0, 1, 2])]
            bb = mass[:3, :3]
            h = mm - mb @ np.linalg.solve(bb, mb.T)
            ag = pin.ccrba(model, data, q, np.zeros(model.nv))
            ib = ag[3:6, 3:6] @ rot.T
            ibm = ag[3:6, idx_v]
            lin = ag[0:3, idx_v]
            theta_dot = rng.uniform(-0.5, 0.5, n)
            theta_ddot = rng.uniform(-0.3, 0.3, n)
            base = [0, 1, 2, 3, 4, 5]
            m_bb = mass[np.ix_(base, base)]
            m_bm = mass[np.ix_(base, idx_v)]
            u = np.zeros(model.nv)
            u[:6] = -np.linalg.solve(m_bb, m_bm @ theta_dot)
            u[idx_v] = theta_dot
            c_all = pin.nle(model, data, q, u)
            a_b = -np.linalg.solve(m_bb, m_bm @ theta_ddot + c_all[:6])
            tau = m_bm.T @ a_b + mass[np.ix_(idx_v, idx_v)] @ theta_ddot + c_all[idx_v]
            print(f"robot {path} {' '.join(tips)}")
            print(f"rpy {numbers(rpy)}")
            print(f"theta {numbers(theta)}")
            print(f"com {numbers(com)}")
            print(f"h {numbers(h)}")
            print(f"ib {numbers(ib)}")
            print(f"ibm {numbers(ibm)}")
            print(f"lin {numbers(lin)}")
            print(f"theta_dot {numbers(theta_dot)}")
            print(f"theta_ddot {numbers(theta_ddot)}")
            print(f"tau {numbers(tau)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

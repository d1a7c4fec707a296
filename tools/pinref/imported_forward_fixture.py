#!/usr/bin/env python3
"""Pinocchio's mass matrix, bias, kinetic energy and forward dynamics of an imported OpenSim
model (general joints, coupled spline steps), as a test fixture.

Builds the same Pinocchio tree as `imported_fixture.py` (one Pinocchio joint per step driven by
a DOF, the knees' spline translations as joints of their own driven by the knee angle). The
Pinocchio joint coordinates are functions of gaitgen's DOFs, `p = P(q)`, with the Jacobian
`J = dP/dq`: a step's row has `f'(theta)` in its DOF's column (1 for a step driven by the DOF
itself). By the chain rule (virtual work and `pdot = J qd`):

- mass matrix: `M = J^T M_pin J`, `M_pin` Pinocchio's CRBA (`pin.crba`, upper triangle
  mirrored);
- bias (the generalised forces at zero gaitgen acceleration, gravity and the measured loads
  included): `J^T RNEA_pin(p, J qd, Jdot qd, f_ext)`, with `Jdot qd` the steps' `f'' thetad^2`;
- kinetic energy: `pin.computeKineticEnergy(p, J qd)`;
- forward dynamics: `qdd = M^-1 (tau - bias)` on the moved DOFs (all but the idle rollover
  DOF). Pinocchio's ABA itself solves the tree of independent joints, which the knee
  couplings constrain; the coupled forward dynamics are solved here from Pinocchio's `M_pin`
  and RNEA through `J` instead. For the same reason the ABA is checked on its own terms: at
  each state, `ABA_pin(p, J qd, RNEA_pin(p, J qd, a), f_ext) = a` for the Pinocchio joint
  accelerations `a = J qdd + Jdot qd` of the fixture's `qdd` (recorded as `aba_check`).

Random states as `imported_fixture.py` draws them (rotations within +-0.6 rad, the knee angles
inside their splines' knots within [-1.5, -0.1] rad, translations within +-1 m, rates +-2 per
s), generalised forces `tau` those of a random acceleration (+-15 per s^2) by Pinocchio's RNEA
through `J`, and random measured loads. Run from the repository's root:

    cargo run -p gaitgen -- describe tests/opensim/specs/gait23.toml --json > /tmp/gait23.json
    /tmp/pinref-venv/bin/python tools/pinref/imported_forward_fixture.py /tmp/gait23.json \\
        tests/fixtures/pinocchio_gait23_forward.json

`tests/forward_general.rs` reads the fixture. Deterministic for a given seed.
"""

import argparse
import json
import os
import sys

import numpy as np
import pinocchio as pin

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from imported_fixture import build, inverse  # noqa: E402


def coordinates(model, drives, q, qd):
    """Pinocchio's p, J qd, Jdot qd and the Jacobian J (nv x n) at gaitgen's q, qd."""
    n = len(q)
    p, v, a0 = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
    jac = np.zeros((model.nv, n))
    for j, (dof, f) in drives.items():
        value, d1, d2 = f(q[dof])
        iq, iv = model.joints[j].idx_q, model.joints[j].idx_v
        p[iq] = value
        v[iv] = d1 * qd[dof]
        a0[iv] = d2 * qd[dof] ** 2
        jac[iv, dof] = d1
    return p, v, a0, jac


def external(model, data, last, loads, p):
    """The measured loads {segment: force, point, torque in ground} as Pinocchio forces."""
    pin.forwardKinematics(model, data, p)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for segment, load in loads.items():
        j = last[segment][0]
        force, point, torque = load[0:3], load[3:6], load[6:9]
        fext[j] = fext[j] + data.oMi[j].actInv(pin.Force(force, torque + np.cross(point, force)))
    return fext


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("describe", help="gaitgen describe --json of an imported spec")
    ap.add_argument("output", help="the fixture to write (JSON)")
    ap.add_argument("--states", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1517)
    args = ap.parse_args()

    with open(args.describe) as f:
        describe = json.load(f)
    floating = [p for p in describe["phases"] if p["kind"] == "floating"]
    if len(floating) != 1:
        raise SystemExit("expected one floating phase")
    phase = floating[0]
    loaded = phase["support"]
    model, drives, last = build(describe)
    data = model.createData()
    dofs = describe["dofs"]
    names = [d["name"] for d in dofs]
    n = len(names)
    moved = [i for i, d in enumerate(dofs) if d["joint"] is not None]
    knots = {}
    for seg in describe["segments"]:
        for step in seg["joint"]["general"]["steps"]:
            f = step["amount"].get("function")
            if isinstance(f, dict) and "spline" in f:
                d = seg["joint"]["dofs"][step["amount"]["dof"]]
                lo, hi = f["spline"]["x"][0], f["spline"]["x"][-1]
                a, b = knots.get(d, (-np.inf, np.inf))
                knots[d] = (max(a, lo), min(b, hi))
    down = -np.array(describe["gravity"], float) / np.linalg.norm(describe["gravity"])

    rng = np.random.default_rng(args.seed)
    states = []
    worst_aba = 0.0
    for _ in range(args.states):
        q, qd, qdd_drawn = np.zeros(n), np.zeros(n), np.zeros(n)
        for i in moved:
            d = dofs[i]
            if d["name"] in knots:
                lo, hi = knots[d["name"]]
                q[i] = rng.uniform(max(lo + 0.05, -1.5), min(hi - 0.05, -0.1))
            elif d.get("translational"):
                q[i] = rng.uniform(-1.0, 1.0)
            else:
                q[i] = rng.uniform(-0.6, 0.6)
            qd[i] = rng.uniform(-2.0, 2.0)
            qdd_drawn[i] = rng.uniform(-15.0, 15.0)
        loads = []
        for _segment in loaded:
            force = rng.uniform(-150.0, 150.0, 3) + 450.0 * down
            point = rng.uniform(-0.5, 0.5, 3)
            torque = rng.uniform(-15.0, 15.0, 3)
            loads.append(np.concatenate([force, point, torque]))
        by_segment = dict(zip(loaded, loads))

        p, v, a0, jac = coordinates(model, drives, q, qd)
        m_pin = pin.crba(model, data, p)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        mass = jac.T @ m_pin @ jac
        fext = external(model, data, last, by_segment, p)
        bias = jac.T @ pin.rnea(model, data, p, v, a0, fext)
        # The same bias through imported_fixture's inverse dynamics (the one the inverse
        # dynamics fixture is made with), at zero acceleration.
        bias_check, _ = inverse(model, data, drives, last, describe, by_segment, q, qd, np.zeros(n))
        if np.max(np.abs(bias - bias_check)) > 1e-9 * max(1.0, np.max(np.abs(bias))):
            raise SystemExit("the two biases differ")
        tau = mass @ qdd_drawn + bias
        kinetic = pin.computeKineticEnergy(model, data, p, v)
        sub = np.ix_(moved, moved)
        qdd = np.zeros(n)
        qdd[moved] = np.linalg.solve(mass[sub], (tau - bias)[moved])
        # ABA on its own terms: the Pinocchio tree's accelerations of these generalised forces.
        a = jac @ qdd + a0
        tau_pin = pin.rnea(model, data, p, v, a, fext)
        fext = external(model, data, last, by_segment, p)
        a_aba = pin.aba(model, data, p, v, tau_pin, fext)
        worst_aba = max(worst_aba, float(np.max(np.abs(a_aba - a))) / max(1.0, np.max(np.abs(a))))
        states.append(
            {
                "q": q.tolist(),
                "qd": qd.tolist(),
                "tau": tau.tolist(),
                "loads": [l.tolist() for l in loads],
                "mass_matrix": mass.tolist(),
                "bias": bias.tolist(),
                "kinetic_energy": kinetic,
                "qdd": qdd.tolist(),
            }
        )
    out = {
        "what": "Pinocchio's CRBA, RNEA, kinetic energy and forward dynamics of an imported "
        "OpenSim model through the chain rule M = J^T M_pin J (coupled spline steps)",
        "made_by": "tools/pinref/imported_forward_fixture.py",
        "pinocchio": pin.__version__,
        "model": describe["name"],
        "pinocchio_joints": model.njoints - 1,
        "phase": phase["name"],
        "dofs": names,
        "loaded_segments": loaded,
        "load_layout": "force x y z, point x y z, torque x y z; ground frame; N, m, Nm",
        "seed": args.seed,
        "aba_check": worst_aba,
        "states": states,
    }
    tmp = args.output + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.output)
    print(f"{args.output}: {len(states)} states, {n} DOFs, ABA check {worst_aba:.1e}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Pinocchio's mass matrix (CRBA) and forward dynamics (ABA) of a gaitgen model with a floating
base, as a test fixture.

Builds the same tree in Pinocchio as `floating_fixture.py` (whose `pinref_model` it uses: the
root joint `PX, PY, PZ` along the ground axes then the base's rotation axes, every other joint
its axis sequence at its origin), draws random states, generalised forces and measured loads on
the floating phase's loaded segments, and writes per state:

* `mass_matrix`: Pinocchio's `crba` (upper triangle, mirrored), rows and columns in gaitgen's
  DOF order, the rollover DOF's (idle in a floating phase) zero;
* `qdd`: Pinocchio's `aba` for `tau` with the loads as external forces (the rollover's 0).

With `--pinref-model FILE` it also writes the pinref JSON of the model, which the C++ timing
harness of `../shared/tools/pinref` (`bench_rnea MODEL.json`) reads to time Pinocchio's RNEA,
CRBA and ABA on the same model.

    cargo run -p gaitgen -- describe generated-model/skeleton.toml --json > /tmp/floating.json
    /tmp/pinref-venv/bin/python tools/pinref/forward_fixture.py /tmp/floating.json \\
        tests/fixtures/pinocchio_forward.json --pinref-model /tmp/floating_pinref.json

`tests/forward_pinocchio.rs` reads the fixture. Deterministic for a given seed.
"""

import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from floating_fixture import pin, pinref, pinref_model  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("describe", help="gaitgen describe --json of a spec with a floating base")
    ap.add_argument("output", help="the fixture to write (JSON)")
    ap.add_argument("--states", type=int, default=20)
    ap.add_argument("--seed", type=int, default=2027)
    ap.add_argument("--pinref-model", help="also write the model in pinref's JSON here")
    args = ap.parse_args()

    with open(args.describe) as f:
        describe = json.load(f)
    floating = [p for p in describe["phases"] if p["kind"] == "floating"]
    if len(floating) != 1:
        raise SystemExit("expected one floating phase")
    phase = floating[0]
    loaded = phase["support"]
    pj, pin_names = pinref_model(describe)
    if args.pinref_model:
        with open(args.pinref_model, "w") as f:
            json.dump(pj, f, indent=1)
            f.write("\n")
    model = pinref.load(pj)
    data = model.createData()
    body_joint = pinref.body_joint_ids(model)
    gaitgen_names = [d["name"] for d in describe["dofs"]]
    translation = {d["name"] for d in describe["dofs"] if d.get("floating") == "translation"}
    to_pin = [gaitgen_names.index(n) for n in pin_names]

    rng = np.random.default_rng(args.seed)
    n = len(gaitgen_names)
    states = []
    for _ in range(args.states):
        q, qd, tau = np.zeros(n), np.zeros(n), np.zeros(n)
        for i, name in enumerate(gaitgen_names):
            if describe["dofs"][i]["joint"] is None:
                continue  # the rollover DOF: idle in a floating phase
            if name in translation:
                q[i] = rng.uniform(-1.0, 1.0) + (1.0 if name.endswith("z") else 0.0)
                tau[i] = rng.uniform(-300.0, 300.0)
            else:
                # within 1.2 rad: three Euler angles are singular at a middle angle of pi/2
                q[i] = rng.uniform(-1.2, 1.2)
                tau[i] = rng.uniform(-20.0, 20.0)
            qd[i] = rng.uniform(-2.0, 2.0)
        loads = []
        for _segment in loaded:
            force = rng.uniform(-150.0, 150.0, 3) + np.array([0.0, 0.0, 450.0])
            point = rng.uniform(-0.5, 0.5, 3)
            torque = rng.uniform(-15.0, 15.0, 3)
            loads.append(np.concatenate([force, point, torque]))
        qp, vp, tp = q[to_pin], qd[to_pin], tau[to_pin]
        pin.forwardKinematics(model, data, qp)
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for segment, load in zip(loaded, loads):
            j = body_joint[segment]
            oMi = data.oMi[j]
            r, o = oMi.rotation, oMi.translation
            force, point, torque = load[0:3], load[3:6], load[6:9]
            local = pin.Force(r.T @ force, r.T @ (torque + np.cross(point - o, force)))
            fext[j] = fext[j] + local
        m_pin = pin.crba(model, data, qp).copy()
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        m = np.zeros((n, n))
        m[np.ix_(to_pin, to_pin)] = m_pin
        a_pin = pin.aba(model, data, qp, vp, tp, fext).copy()
        qdd = np.zeros(n)
        qdd[to_pin] = a_pin
        # Pinocchio's own consistency: RNEA of the ABA result gives tau back.
        back = pin.rnea(model, data, qp, vp, a_pin, fext)
        assert np.max(np.abs(back - tp)) < 1e-8, np.max(np.abs(back - tp))
        states.append(
            {
                "q": q.tolist(),
                "qd": qd.tolist(),
                "tau": tau.tolist(),
                "loads": [l.tolist() for l in loads],
                "mass_matrix": m.tolist(),
                "qdd": qdd.tolist(),
            }
        )
    out = {
        "what": "Pinocchio's CRBA and ABA (with external forces) on gaitgen's model with a floating base",
        "made_by": "tools/pinref/forward_fixture.py",
        "pinocchio": pin.__version__,
        "model": describe["name"],
        "phase": phase["name"],
        "dofs": gaitgen_names,
        "loaded_segments": loaded,
        "load_layout": "force x y z, point x y z, torque x y z; ground frame; N, m, Nm",
        "mass_matrix_layout": "rows and columns in the order of dofs; the idle rollover DOF's zero",
        "seed": args.seed,
        "states": states,
    }
    tmp = args.output + ".tmp"
    with open(tmp, "w") as f:
        # one state a line: the mass matrices make the file large
        head = {k: v for k, v in out.items() if k != "states"}
        text = json.dumps(head, indent=1)[:-2]
        f.write(text + ',\n "states": [\n')
        f.write(",\n".join(json.dumps(s, separators=(",", ":")) for s in states))
        f.write("\n ]\n}\n")
    json.load(open(tmp))  # well-formed
    os.replace(tmp, args.output)
    print(f"{args.output}: {len(states)} states, {n} DOFs, loads on {loaded}")


if __name__ == "__main__":
    main()

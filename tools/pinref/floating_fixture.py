#!/usr/bin/env python3
"""Pinocchio's inverse dynamics of a gaitgen model with a floating base, as a test fixture.

Reads `gaitgen describe --json` of a spec with a `[floating_base]` and a floating phase, builds
the same tree in Pinocchio through the pinref harness (`../shared/tools/pinref/pinref.py`: the
root joint `PX, PY, PZ` along the ground axes then the base's rotation axes, intrinsic; every
other joint its axis sequence at its origin, segment frames as gaitgen's), draws random states
and random measured loads on the floating phase's loaded segments, and writes what Pinocchio's
RNEA gives with those loads as external forces: the generalised forces (the base's six are the
residuals) and each segment's joint wrench (what the parent exerts, in the segment's frame
about its joint centre, gaitgen's `force.<joint>` / `moment.<joint>`).

    python3 -m venv /tmp/pinref-venv
    /tmp/pinref-venv/bin/pip install -r ../shared/tools/pinref/requirements.txt
    cargo run -p gaitgen -- describe generated-model/skeleton.toml --json > /tmp/floating.json
    /tmp/pinref-venv/bin/python tools/pinref/floating_fixture.py /tmp/floating.json \\
        tests/fixtures/pinocchio_floating.json

`tests/floating_pinocchio.rs` reads the fixture. Deterministic for a given seed.
"""

import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PINREF = os.environ.get(
    "PINREF", os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "tools", "pinref"))
)
sys.path.insert(0, PINREF)

import pinocchio as pin  # noqa: E402
import pinref  # noqa: E402


def pinref_model(describe):
    """The pinref JSON of the model and the gaitgen DOF name of each Pinocchio DOF, in order."""
    dofs = describe["dofs"]
    translations = [d for d in dofs if d.get("floating") == "translation"]
    rotations = [d for d in dofs if d.get("floating") == "rotation"]
    if len(translations) != 3 or len(rotations) != 3:
        raise SystemExit("the model has no floating base (describe --json shows none)")
    segments = {s["name"]: s for s in describe["segments"]}
    root = [s for s in describe["segments"] if s["parent"] is None]
    if len(root) != 1:
        raise SystemExit("expected one root segment")
    bodies, names = [], []

    def visit(seg, parent):
        if parent is None:
            axes = ["PX", "PY", "PZ"] + [d["axis"] for d in rotations]
            origin = [0.0, 0.0, 0.0]
            dof_names = [d["name"] for d in translations + rotations]
        else:
            joint = seg["joint"]
            axes = list(joint["axes"])
            origin = joint["origin"]
            dof_names = joint["dofs"]
        bodies.append(
            {
                "name": seg["name"],
                "parent": parent,
                "joint": axes,
                "joint_origin": origin,
                "mass": seg["mass"],
                "com": seg["com"],
                "inertia": seg["inertia"],
            }
        )
        names.extend(dof_names)
        for child in sorted(seg["children"]):
            visit(segments[child], seg["name"])

    visit(root[0], None)
    return {"name": describe["name"], "gravity": describe["gravity"], "bodies": bodies}, names


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("describe", help="gaitgen describe --json of a spec with a floating base")
    ap.add_argument("output", help="the fixture to write (JSON)")
    ap.add_argument("--states", type=int, default=40)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()

    with open(args.describe) as f:
        describe = json.load(f)
    floating = [p for p in describe["phases"] if p["kind"] == "floating"]
    if len(floating) != 1:
        raise SystemExit("expected one floating phase")
    phase = floating[0]
    loaded = phase["support"]
    pj, pin_names = pinref_model(describe)
    model = pinref.load(pj)
    data = model.createData()
    body_joint = pinref.body_joint_ids(model)
    gaitgen_names = [d["name"] for d in describe["dofs"]]
    translation = {d["name"] for d in describe["dofs"] if d.get("floating") == "translation"}
    to_pin = [gaitgen_names.index(n) for n in pin_names]

    rng = np.random.default_rng(args.seed)
    states = []
    for _ in range(args.states):
        n = len(gaitgen_names)
        q, qd, qdd = np.zeros(n), np.zeros(n), np.zeros(n)
        for i, name in enumerate(gaitgen_names):
            if describe["dofs"][i]["joint"] is None:
                continue  # the rollover DOF: idle in a floating phase
            if name in translation:
                q[i] = rng.uniform(-1.0, 1.0) + (1.0 if name.endswith("z") else 0.0)
            else:
                q[i] = rng.uniform(-0.6, 0.6)
            qd[i] = rng.uniform(-2.0, 2.0)
            qdd[i] = rng.uniform(-15.0, 15.0)
        # force, point of application, torque (ground frame; N, m, Nm) per loaded segment
        loads = []
        for _segment in loaded:
            force = rng.uniform(-150.0, 150.0, 3) + np.array([0.0, 0.0, 450.0])
            point = rng.uniform(-0.5, 0.5, 3)
            torque = rng.uniform(-15.0, 15.0, 3)
            loads.append(np.concatenate([force, point, torque]))
        qp, vp, ap_ = q[to_pin], qd[to_pin], qdd[to_pin]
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
        tau_pin = pin.rnea(model, data, qp, vp, ap_, fext)
        tau = np.zeros(len(gaitgen_names))
        tau[to_pin] = tau_pin
        wrenches = {}
        for seg in describe["segments"]:
            if seg["parent"] is None:
                continue
            f = data.f[body_joint[seg["name"]]]
            wrenches[seg["joint"]["name"]] = list(f.linear) + list(f.angular)
        states.append(
            {
                "q": q.tolist(),
                "qd": qd.tolist(),
                "qdd": qdd.tolist(),
                "loads": [l.tolist() for l in loads],
                "tau": tau.tolist(),
                "joint_loads": wrenches,
            }
        )
    out = {
        "what": "Pinocchio's RNEA with external forces on gaitgen's model with a floating base",
        "made_by": "tools/pinref/floating_fixture.py",
        "pinocchio": pin.__version__,
        "model": describe["name"],
        "phase": phase["name"],
        "dofs": gaitgen_names,
        "loaded_segments": loaded,
        "load_layout": "force x y z, point x y z, torque x y z; ground frame; N, m, Nm",
        "joint_load_layout": "force x y z, moment x y z: what the parent exerts, segment frame, about the joint centre",
        "seed": args.seed,
        "states": states,
    }
    tmp = args.output + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.output)
    print(f"{args.output}: {len(states)} states, {len(gaitgen_names)} DOFs, loads on {loaded}")


if __name__ == "__main__":
    main()

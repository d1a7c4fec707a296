#!/usr/bin/env python3
"""Pinocchio's inverse dynamics of an imported OpenSim model (general joints), as a test fixture.

Reads `gaitgen describe --json` of a spec whose joints are general joints (what `gaitgen
import` writes: a parent frame, up to six steps that rotate about or translate along unit axes
by a DOF or by a function of a DOF, the inverse of a child frame) and builds the same tree in
Pinocchio with its Python API directly:

- every step driven by a DOF is a Pinocchio joint of its own, `JointModelRevoluteUnaligned` or
  `JointModelPrismaticUnaligned` about / along the step's axis, placed at the end of the step
  before it (the first at the joint's parent frame, in the parent segment's frame); the
  intermediate bodies are massless; a step by a constant amount is a fixed placement;
- the segment's inertia is appended to its last joint, at the inverse of the child frame;
- a step whose amount is a function f of its DOF theta (the knees' splines) gets position
  f(theta), velocity f'(theta) thetad and acceleration f''(theta) thetad^2 + f'(theta) thetadd,
  and the DOF's generalised force is by virtual work sum over its steps f'(theta) tau_step
  (f' = 1 for a step driven by the DOF itself).

The functions are evaluated here from their definitions, not through gaitgen: linear, polynomial
(constant term first), and OpenSim's SimmSpline (interpolating cubic whose third derivative in
the first and last interval equals that of the cubic through the four knots at that end; a
parabola for three knots, a line for two; linear with the end slope outside the knots),
solved here as a linear system in the knots' second derivatives, times the step's `scale`.

Random states (rotations within +-0.6 rad; a DOF that drives splines, the knee angles, within
[-1.85, 0.15] rad and inside its splines' knots; translations within +-1 m; rates +-2, second
derivatives +-15) and random measured loads on the floating phase's loaded segments (force
+-150 N about 450 N against gravity, point +-0.5 m, torque +-15 Nm, ground frame), as Pinocchio
external forces (each joint's local frame, about its origin). Writes the generalised forces (the
ground joint's six are the residuals) and each segment's joint wrench (what the parent exerts,
in the segment's frame about its origin, gaitgen's `force.<joint>` / `moment.<joint>`).

With `--opensim tests/opensim/fixtures/<model>.json` the script also puts OpenSim's own states
of the model through the same Pinocchio tree and records the largest difference from OpenSim's
generalised forces (`opensim_check`; gait23: 7.3e-15 relative). Run from the repository's root:

    python3 -m venv /tmp/pinref-venv
    /tmp/pinref-venv/bin/pip install -r ../shared/tools/pinref/requirements.txt
    cargo run -p gaitgen -- describe tests/opensim/specs/gait23.toml --json > /tmp/gait23.json
    /tmp/pinref-venv/bin/python tools/pinref/imported_fixture.py /tmp/gait23.json \\
        tests/fixtures/pinocchio_gait23.json --opensim tests/opensim/fixtures/gait23.json

`tests/opensim_pinocchio.rs` reads the fixture. Deterministic for a given seed.
"""

import argparse
import json
import os

import numpy as np
import pinocchio as pin


class SimmSpline:
    """OpenSim's SimmSpline through (x, y), from its second derivatives at the knots."""

    def __init__(self, x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        n = len(x)
        if n < 2 or np.any(np.diff(x) <= 0):
            raise SystemExit("a spline needs two or more increasing knots")
        self.x, self.y = x, y
        h = np.diff(x)
        slope = np.diff(y) / h
        m = np.zeros(n)
        if n >= 3:
            a = np.zeros((n, n))
            r = np.zeros(n)
            for i in range(1, n - 1):
                a[i, i - 1], a[i, i], a[i, i + 1] = h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]
                r[i] = 6.0 * (slope[i] - slope[i - 1])
            if n == 3:
                # constant second derivative: the parabola through the three knots
                a[0, 0], a[0, 1] = -1.0, 1.0
                a[-1, -2], a[-1, -1] = -1.0, 1.0
            else:
                # third derivative of the first (last) interval = that of the cubic through the
                # first (last) four knots, 6 times their third divided difference
                def third(k):
                    xs, ys = x[k : k + 4], y[k : k + 4]
                    w = [np.prod([xs[i] - xs[j] for j in range(4) if j != i]) for i in range(4)]
                    return sum(ys[i] / w[i] for i in range(4))

                a[0, 0], a[0, 1] = -1.0 / h[0], 1.0 / h[0]
                r[0] = 6.0 * third(0)
                a[-1, -2], a[-1, -1] = -1.0 / h[-1], 1.0 / h[-1]
                r[-1] = 6.0 * third(n - 4)
            m = np.linalg.solve(a, r)
        self.m, self.h = m, h

    def __call__(self, t):
        """Value, first and second derivative at t."""
        x, y, m, h = self.x, self.y, self.m, self.h
        n = len(x)
        if t < x[0] or t > x[-1]:
            k = 0 if t < x[0] else n - 1
            b = self(x[k])[1]
            return y[k] + b * (t - x[k]), b, 0.0
        i = min(int(np.searchsorted(x, t, side="right")) - 1, n - 2)
        u, hi = t - x[i], h[i]
        dm = (m[i + 1] - m[i]) / hi
        b = (y[i + 1] - y[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0
        value = y[i] + u * (b + u * (m[i] / 2.0 + u * dm / 6.0))
        first = b + u * (m[i] + u * dm / 2.0)
        second = m[i] + u * dm
        return value, first, second


def function(f):
    """The step function of describe's `function` as x -> (f, f', f'')."""
    if f == "identity":
        return lambda x: (x, 1.0, 0.0)
    if "linear" in f:
        slope, intercept = f["linear"]
        return lambda x: (slope * x + intercept, slope, 0.0)
    if "polynomial" in f:
        c = np.asarray(f["polynomial"], float)  # constant term first
        p = np.polynomial.Polynomial(c)
        d1, d2 = p.deriv(1), p.deriv(2)
        return lambda x: (p(x), d1(x), d2(x))
    if "spline" in f:
        s = SimmSpline(f["spline"]["x"], f["spline"]["y"])
        scale = f.get("scale", 1.0)
        return lambda x: tuple(scale * v for v in s(x))
    raise SystemExit(f"unknown step function {f}")


def frame_se3(f):
    return pin.SE3(np.array(f["rotation"], float), np.array(f["origin"], float))


def fixed_step(kind, axis, amount):
    axis = np.asarray(axis, float)
    if kind == "rotation":
        return pin.SE3(pin.exp3(axis * amount), np.zeros(3))
    return pin.SE3(np.eye(3), axis * amount)


def build(describe):
    """The Pinocchio model; per Pinocchio joint (1..) its gaitgen DOF index and function; per
    segment its last Pinocchio joint and the segment frame in that joint's frame."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array(describe["gravity"], float), np.zeros(3))
    dof_index = {d["name"]: i for i, d in enumerate(describe["dofs"])}
    segments = {s["name"]: s for s in describe["segments"]}
    drives = {}  # pin joint id -> (gaitgen DOF, function)
    last = {}  # segment -> (pin joint id, segment frame in it)
    roots = [s for s in describe["segments"] if s["parent"] is None]
    if len(roots) != 1:
        raise SystemExit("expected one root segment")

    def visit(seg):
        joint = seg["joint"]
        if joint is None or "general" not in joint:
            raise SystemExit(f"segment {seg['name']}: not a general joint (describe shows {joint})")
        g = joint["general"]
        if seg["parent"] is None:
            parent, placement = 0, frame_se3(g["parent_frame"])
        else:
            parent, body_in_parent = last[seg["parent"]]
            placement = body_in_parent * frame_se3(g["parent_frame"])
        for k, step in enumerate(g["steps"]):
            amount = step["amount"]
            if "constant" in amount:
                placement = placement * fixed_step(step["kind"], step["axis"], amount["constant"])
                continue
            axis = np.asarray(step["axis"], float)
            jm = (
                pin.JointModelRevoluteUnaligned(axis)
                if step["kind"] == "rotation"
                else pin.JointModelPrismaticUnaligned(axis)
            )
            parent = model.addJoint(parent, jm, placement, f"{joint['name']}.{k}")
            placement = pin.SE3.Identity()
            dof = dof_index[joint["dofs"][amount["dof"]]]
            drives[parent] = (dof, function(amount["function"]))
        if not any("dof" in step["amount"] for step in g["steps"]):
            raise SystemExit(f"joint {joint['name']}: no step driven by a DOF")
        body = placement * frame_se3(g["child_frame"]).inverse()
        inertia = pin.Inertia(
            seg["mass"], np.array(seg["com"], float), np.array(seg["inertia"], float)
        )
        model.appendBodyToJoint(parent, inertia, body)
        last[seg["name"]] = (parent, body)
        for child in sorted(seg["children"]):
            visit(segments[child])

    visit(roots[0])
    return model, drives, last


def inverse(model, data, drives, last, describe, loads, q, qd, qdd):
    """Pinocchio's generalised forces (gaitgen's DOFs) and joint wrenches (per joint name: force
    then moment, segment frame, about its origin) with `loads` {segment: force, point, torque
    in ground} as external forces."""
    n = len(q)
    qp, vp, ap_ = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
    slopes = {}
    for j, (dof, f) in drives.items():
        v, d1, d2 = f(q[dof])
        iq, iv = model.joints[j].idx_q, model.joints[j].idx_v
        qp[iq] = v
        vp[iv] = d1 * qd[dof]
        ap_[iv] = d2 * qd[dof] ** 2 + d1 * qdd[dof]
        slopes[j] = d1
    pin.forwardKinematics(model, data, qp)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for segment, load in loads.items():
        j = last[segment][0]
        force, point, torque = load[0:3], load[3:6], load[6:9]
        # the load as a wrench about the ground origin, then in the joint's frame
        in_ground = pin.Force(force, torque + np.cross(point, force))
        fext[j] = fext[j] + data.oMi[j].actInv(in_ground)
    tau_pin = pin.rnea(model, data, qp, vp, ap_, fext)
    tau = np.zeros(n)
    for j, (dof, _f) in drives.items():
        tau[dof] += slopes[j] * tau_pin[model.joints[j].idx_v]
    wrenches = {}
    for seg in describe["segments"]:
        j, body = last[seg["name"]]
        f = body.actInv(data.f[j])
        wrenches[seg["joint"]["name"]] = list(f.linear) + list(f.angular)
    return tau, wrenches


def against_opensim(path, model, data, drives, last, describe):
    """OpenSim's states of the model through `inverse`: the largest difference from OpenSim's
    generalised forces, relative to max(1, the state's largest |tau|)."""
    with open(path) as f:
        fixture = json.load(f)
    if not fixture["u_is_qdot"]:
        raise SystemExit(f"{path}: speeds that are not coordinate rates")
    index = {d["name"]: i for i, d in enumerate(describe["dofs"])}
    coords = [index[c["name"]] for c in fixture["coordinates"]]
    n, worst = len(index), 0.0
    for s in fixture["states"]:
        q, qd, qdd = np.zeros(n), np.zeros(n), np.zeros(n)
        q[coords], qd[coords], qdd[coords] = s["q"], s["u"], s["udot"]
        loads = {
            segment: np.concatenate([e["force"], e["point"], e["torque"]])
            for segment, e in s.get("external_loads", {}).items()
        }
        tau, _ = inverse(model, data, drives, last, describe, loads, q, qd, qdd)
        expected = np.array(s["tau"])
        scale = max(1.0, np.max(np.abs(expected)))
        worst = max(worst, float(np.max(np.abs(tau[coords] - expected))) / scale)
    return {"file": os.path.relpath(path), "states": len(fixture["states"]), "worst": worst}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("describe", help="gaitgen describe --json of an imported spec")
    ap.add_argument("output", help="the fixture to write (JSON)")
    ap.add_argument("--states", type=int, default=40)
    ap.add_argument("--seed", type=int, default=2314)
    ap.add_argument(
        "--opensim",
        help="an OpenSim fixture of the same model (tests/opensim/fixtures/<model>.json): its "
        "states through the Pinocchio model, the largest difference recorded in the output",
    )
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
    # The DOFs that drive a spline: their range stays inside every such spline's knots.
    knots = {}
    for seg in describe["segments"]:
        g = seg["joint"]["general"]
        for step in g["steps"]:
            f = step["amount"].get("function")
            if isinstance(f, dict) and "spline" in f:
                d = seg["joint"]["dofs"][step["amount"]["dof"]]
                lo, hi = f["spline"]["x"][0], f["spline"]["x"][-1]
                a, b = knots.get(d, (-np.inf, np.inf))
                knots[d] = (max(a, lo), min(b, hi))
    down = -np.array(describe["gravity"], float) / np.linalg.norm(describe["gravity"])

    opensim = None
    if args.opensim:
        opensim = against_opensim(args.opensim, model, data, drives, last, describe)
        print(f"against {args.opensim}: {opensim['states']} states, {opensim['worst']:.1e}")

    rng = np.random.default_rng(args.seed)
    states = []
    for _ in range(args.states):
        q, qd, qdd = np.zeros(n), np.zeros(n), np.zeros(n)
        for i, d in enumerate(dofs):
            if d["joint"] is None:
                continue  # the rollover DOF: idle in a floating phase
            if d["name"] in knots:
                lo, hi = knots[d["name"]]
                q[i] = rng.uniform(max(lo, -1.9) + 0.05, min(hi, 0.2) - 0.05)
            elif d.get("translational"):
                q[i] = rng.uniform(-1.0, 1.0)
            else:
                q[i] = rng.uniform(-0.6, 0.6)
            qd[i] = rng.uniform(-2.0, 2.0)
            qdd[i] = rng.uniform(-15.0, 15.0)
        loads = []
        for _segment in loaded:
            force = rng.uniform(-150.0, 150.0, 3) + 450.0 * down
            point = rng.uniform(-0.5, 0.5, 3)
            torque = rng.uniform(-15.0, 15.0, 3)
            loads.append(np.concatenate([force, point, torque]))
        by_segment = dict(zip(loaded, loads))
        tau, wrenches = inverse(model, data, drives, last, describe, by_segment, q, qd, qdd)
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
        "what": "Pinocchio's RNEA with external forces on an imported OpenSim model "
        "(general joints, coupled spline steps)",
        "made_by": "tools/pinref/imported_fixture.py",
        "pinocchio": pin.__version__,
        "model": describe["name"],
        "pinocchio_joints": model.njoints - 1,
        "phase": phase["name"],
        "dofs": names,
        "loaded_segments": loaded,
        "load_layout": "force x y z, point x y z, torque x y z; ground frame; N, m, Nm",
        "joint_load_layout": "force x y z, moment x y z: what the parent exerts, segment frame, about the segment origin",
        "seed": args.seed,
        "opensim_check": opensim,
        "states": states,
    }
    tmp = args.output + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.output)
    joints = model.njoints - 1
    print(f"{args.output}: {len(states)} states, {n} DOFs, {joints} Pinocchio joints, loads on {loaded}")


if __name__ == "__main__":
    main()

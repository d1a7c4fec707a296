#!/usr/bin/env python3
"""Write a short synthetic trial of gait23 in OpenSim's file formats, and
OpenSim's own inverse dynamics of it, for the `gaitgen import` + `gaitgen id`
test (gaitgen/tests/cli_id_opensim.rs). Run with the OpenSim 4.6 Python
package (see tests/opensim/README.md):

    /tmp/osim-venv/bin/python tools/opensim/make_trial.py

Writes tests/opensim/trial/:

  coordinates.mot   every coordinate of gait23.osim at 100 Hz for 1 s,
                    rotations in degrees (inDegrees=yes), translations in m
  grf.mot           ground reactions of both feet: r_ground_force_v[xyz],
                    r_ground_force_p[xyz], r_ground_torque_[xyz] and l_...
                    (ground frame: N, m, N m)
  grf_loads.xml     the ExternalLoads that apply them to calcn_r and calcn_l
  id_tool.sto       OpenSim's InverseDynamicsTool on these three files
                    (lowpass_cutoff_frequency_for_coordinates = -1: no filter)

and checks the tool against InverseDynamicsSolver.solve per frame with the
same model and ExternalForces, fed the motion's exact q, qdot, qddot (the
figure is printed; that table is not written).

Each coordinate is a quadratic in time (q = a + b s + c s^2, s = t - 0.5,
seeded coefficients): a motion whose velocities and accelerations every
sound differentiator recovers exactly. The ID tool fits the coordinates
with quintic GCV splines of error variance 0, i.e. interpolating natural
quintic splines, which minimise the integral of (q''')^2 and so reproduce a
quadratic exactly; gaitgen differentiates with sixth-order differences
(one-sided at the ends), exact for polynomials of degree up to 6. Both then
see the same q, qdot, qddot (to rounding), and the comparison checks the
whole chain (files, degrees, the loads' columns and bodies, the tree, the
output names) rather than two differentiators against each other. Numbers
are written as the shortest text that reads back to the same double, so
OpenSim and gaitgen start from identical inputs.

`make_trial.py --sines DIR` writes the same files (and id_exact.sto, the
solver's with the exact kinematics) into DIR, not committed, for
a motion of two harmonics of a 1 Hz stride instead: there the tool's splines
and gaitgen's differences differ, which measures what the differentiators
contribute (tests/opensim/README.md, "The trial").

Deterministic: fixed seed, fixed model; running it again rewrites the same
files (id_tool.sto as OpenSim writes it). Nothing in CI runs this.
"""
import math
import os
import shutil
import sys
import tempfile

import numpy as np
import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
MODEL = os.path.join(REPO, "tests", "opensim", "models", "gait23.osim")
OUT = os.path.join(REPO, "tests", "opensim", "trial")

RATE = 100
N = 101  # 0 .. 1 s
SEED = 14
FEET = (("calcn_r", "r_ground_force_v", "r_ground_force_p", "r_ground_torque_", 0.0),
        ("calcn_l", "l_ground_force_v", "l_ground_force_p", "l_ground_torque_", 0.5))

# the centre (deg, m) and the amplitude of each coordinate's motion over the
# second (rotations: degrees; translations: metres); default 0 and 10 deg
CENTRE = {"pelvis_tx": 0.6, "pelvis_ty": 0.93, "pelvis_tz": 0.02, "knee_angle_r": -35.0,
          "knee_angle_l": -25.0, "hip_flexion_r": 15.0, "hip_flexion_l": 5.0}
AMPLITUDE = {"pelvis_tx": 0.6, "pelvis_ty": 0.02, "pelvis_tz": 0.02, "hip_flexion_r": 25.0,
             "hip_flexion_l": 25.0, "knee_angle_r": 25.0, "knee_angle_l": 25.0,
             "ankle_angle_r": 15.0, "ankle_angle_l": 15.0}


def num(x):
    """The shortest text that reads back to the same double."""
    return repr(float(x))


def write_mot(path, name, labels, times, rows, in_degrees):
    with open(path, "w", newline="\n") as f:
        f.write(f"{name}\nversion=1\nnRows={len(rows)}\nnColumns={len(labels)}\n")
        f.write(f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n")
        f.write("\t".join(labels) + "\n")
        for t, row in zip(times, rows):
            f.write("\t".join([t] + [num(x) for x in row]) + "\n")


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    labels = lines[k + 1].split("\t")
    data = np.array([[float(x) for x in l.split()] for l in lines[k + 2:] if l.strip()])
    return labels, data


def main():
    out = OUT
    sines = len(sys.argv) == 3 and sys.argv[1] == "--sines"
    if sines:
        out = os.path.abspath(sys.argv[2])
    elif len(sys.argv) != 1:
        sys.exit("usage: make_trial.py [--sines DIR]")
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(SEED)
    model = osim.Model(MODEL)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    names = [c.getName() for c in coords]
    rotational = [c.getMotionType() != 2 for c in coords]  # 2: translational
    times_text = [f"{i / RATE:.2f}" for i in range(N)]
    times = [float(t) for t in times_text]

    # q = a + b s + c s^2 in file units, s = t - 0.5: |b s| and |c s^2| up to
    # half the amplitude each
    coef = []
    for name in names:
        a = CENTRE.get(name, 0.0)
        amp = AMPLITUDE.get(name, 10.0)
        b = rng.uniform(-1.0, 1.0) * amp
        c = rng.uniform(-2.0, 2.0) * amp
        if name == "pelvis_tx":
            b = 1.2  # walking forward at 1.2 m/s
        coef.append((a, b, c))
    q_file = np.array([[a + b * (t - 0.5) + c * (t - 0.5) ** 2 for (a, b, c) in coef] for t in times])
    qd_file = np.array([[b + 2.0 * c * (t - 0.5) for (a, b, c) in coef] for t in times])
    qdd_file = np.array([[2.0 * c for (a, b, c) in coef] for _ in times])
    if sines:
        # the same centres, plus two harmonics of a 1 Hz stride instead of the quadratic
        # (pelvis_tx keeps its 1.2 m/s)
        wave = np.random.default_rng(SEED + 1)
        w = 2.0 * math.pi
        q_file, qd_file, qdd_file = (np.zeros((N, len(names))) for _ in range(3))
        for k, name in enumerate(names):
            a, b, _ = coef[k]
            amp = AMPLITUDE.get(name, 10.0)
            lin = b if name == "pelvis_tx" else 0.0
            p1, p2 = wave.uniform(0.0, w, 2)
            for i, t in enumerate(times):
                q_file[i, k] = (a + lin * (t - 0.5) + 0.5 * amp * math.sin(w * t + p1)
                                + 0.25 * amp * math.sin(2 * w * t + p2))
                qd_file[i, k] = (lin + 0.5 * amp * w * math.cos(w * t + p1)
                                 + 0.5 * amp * w * math.cos(2 * w * t + p2))
                qdd_file[i, k] = (-0.5 * amp * w * w * math.sin(w * t + p1)
                                  - amp * w * w * math.sin(2 * w * t + p2))
    write_mot(os.path.join(out, "coordinates.mot"), "coordinates", ["time"] + names, times_text,
              q_file, True)

    # exact kinematics in OpenSim's units (rad, m), from the values as written
    to_si = np.array([math.pi / 180.0 if r else 1.0 for r in rotational])
    q = q_file * to_si
    qd = qd_file * to_si
    qdd = qdd_file * to_si

    # state index of each coordinate's q and u (CustomJoints: u = qdot)
    qi, ui = [], []
    for c in coords:
        state.setQ(osim.Vector(state.getNQ(), 0.0))
        state.setU(osim.Vector(state.getNU(), 0.0))
        c.setValue(state, 0.123, False)
        c.setSpeedValue(state, 0.456)
        qi.append([i for i in range(state.getNQ()) if state.getQ().get(i) == 0.123][0])
        ui.append([i for i in range(state.getNU()) if state.getU().get(i) == 0.456][0])

    def set_state(st, i):
        st.setTime(times[i])
        Q = osim.Vector(st.getNQ(), 0.0)
        U = osim.Vector(st.getNU(), 0.0)
        for k in range(len(coords)):
            Q.set(qi[k], q[i][k])
            U.set(ui[k], qd[i][k])
        st.setQ(Q)
        st.setU(U)

    # ground reactions: a smooth force through a point a few cm from each
    # calcaneus origin (any values serve an equality test; these are of a
    # foot's size), a free torque about the vertical and small others
    grf_labels = ["time"]
    for _, fid, pid, tid, _ in FEET:
        grf_labels += [fid + "x", fid + "y", fid + "z", pid + "x", pid + "y", pid + "z",
                       tid + "x", tid + "y", tid + "z"]
    grf_rows = []
    for i, t in enumerate(times):
        set_state(state, i)
        model.realizePosition(state)
        row = []
        for body, _, _, _, phase in FEET:
            o = model.getBodySet().get(body).getPositionInGround(state)
            w = 2.0 * math.pi * (t + phase)
            fy = 420.0 + 300.0 * math.sin(w)
            force = [0.18 * fy * math.cos(w), fy, 25.0 * math.sin(2.0 * w)]
            point = [o.get(0) + 0.06 + 0.08 * math.sin(w), o.get(1) - 0.04, o.get(2) + 0.01 * math.cos(w)]
            torque = [0.5 * math.sin(w), 6.0 * math.sin(w + 0.3), -0.8 * math.cos(w)]
            row += force + point + torque
        grf_rows.append([float(num(x)) for x in row])
    grf_path = os.path.join(out, "grf.mot")
    write_mot(grf_path, "grf", grf_labels, times_text, grf_rows, False)

    # the ExternalLoads, as OpenSim writes them
    loads = osim.ExternalLoads()
    loads.setName("grf_loads")
    loads.setDataFileName("grf.mot")
    for body, fid, pid, tid, _ in FEET:
        ef = osim.ExternalForce()
        ef.setName(body.replace("calcn", "grf"))
        ef.set_applied_to_body(body)
        ef.set_force_expressed_in_body("ground")
        ef.set_point_expressed_in_body("ground")
        ef.set_force_identifier(fid)
        ef.set_point_identifier(pid)
        ef.set_torque_identifier(tid)
        ef.set_data_source_name("grf")
        loads.cloneAndAppend(ef)
    xml_path = os.path.join(out, "grf_loads.xml")
    loads.printToXML(xml_path)

    # OpenSim's inverse dynamics tool on the three files, no filtering
    scratch = tempfile.mkdtemp(prefix="gaitgen-osim-trial-")
    try:
        tool = osim.InverseDynamicsTool()
        tool.setName("gait23_trial")
        tool.setModelFileName(MODEL)
        tool.setCoordinatesFileName(os.path.join(out, "coordinates.mot"))
        tool.setExternalLoadsFileName(xml_path)
        tool.setLowpassCutoffFrequency(-1.0)
        tool.setStartTime(times[0])
        tool.setEndTime(times[-1])
        tool.setResultsDir(scratch)
        tool.setOutputGenForceFileName("id_tool.sto")
        excluded = osim.ArrayStr()
        tool.setExcludedForces(excluded)
        if not tool.run():
            sys.exit("InverseDynamicsTool failed")
        shutil.copy(os.path.join(scratch, "id_tool.sto"), os.path.join(out, "id_tool.sto"))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    tool_labels, tool_data = read_sto(os.path.join(out, "id_tool.sto"))

    # InverseDynamicsSolver with the exact kinematics and the same loads
    loaded = osim.Model(MODEL)
    grf = osim.Storage(grf_path)
    for body, fid, pid, tid, _ in FEET:
        ef = osim.ExternalForce(grf, fid, pid, tid, body, "ground", "ground")
        ef.setName(body.replace("calcn", "grf"))
        loaded.addForce(ef)
    st = loaded.initSystem()
    solver = osim.InverseDynamicsSolver(loaded)
    lcs = loaded.getCoordinateSet()
    assert [lcs.get(i).getName() for i in range(lcs.getSize())] == names
    exact = []
    for i in range(N):
        set_state(st, i)
        udot = osim.Vector(st.getNU(), 0.0)
        for k in range(len(coords)):
            udot.set(ui[k], qdd[i][k])
        tau = solver.solve(st, udot)
        exact.append([tau.get(ui[k]) for k in range(len(coords))])
    exact = np.array(exact)
    labels = [n + ("_moment" if r else "_force") for n, r in zip(names, rotational)]
    # in the tool's column order
    order = [labels.index(l) for l in tool_labels[1:]]
    if sines:
        with open(os.path.join(out, "id_exact.sto"), "w", newline="\n") as f:
            f.write(f"Inverse Dynamics\nversion=1\nnRows={N}\nnColumns={len(tool_labels)}\n")
            f.write("inDegrees=no\nendheader\n" + "\t".join(tool_labels) + "\n")
            for t, row in zip(times_text, exact[:, order]):
                f.write("\t".join([t] + [num(x) for x in row]) + "\n")

    # how far the tool is from the exact kinematics (per frame, relative to
    # the larger of 1 and the frame's largest generalized force)
    assert np.allclose(tool_data[:, 0], times)
    diff = np.abs(tool_data[:, 1:] - exact[:, order])
    scale = np.maximum(1.0, np.abs(exact).max(axis=1))
    print(f"tool vs exact kinematics: max {(diff.max(axis=1) / scale).max():.2e} relative "
          f"(interior, 5 frames from the ends aside: {(diff[5:-5].max(axis=1) / scale[5:-5]).max():.2e}); "
          f"largest |tau| {np.abs(exact).max():.1f}")
    print(f"wrote {out}: " + ", ".join(sorted(os.listdir(out))))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Synthetic walking trials for the seed's models (gaitgen/data/seed_planar.toml, seed_3d.toml).

Writes gaitgen/tests/fixtures/seed_planar/walk.mot and gaitgen/tests/fixtures/seed_3d/walk.mot:
OpenSim coordinates files (inDegrees=yes; the base's translations in metres, in OpenSim's frame
X forward, Y up, Z right, as `gaitgen id` and `gaitgen track` read them), one column per DOF of
the model, 100 Hz over one gait cycle of 1.1 s, the references of `gaitgen track
gaitgen/data/seed_planar.toml --reference ...` and of the 3D model.

The sagittal joint angles are the mean curves at free speed of Schwartz MH, Rozumalski A,
Trost JP (2008) The effect of walking speed on the gait of typically developing children,
J Biomech 41(8):1639-1650 (../shared/data/normative/Schwartz2008.json, CC-BY-SA), each
replaced by its Fourier series up to the 6th harmonic (periodic and smooth), the left side half
a cycle behind the right. Mapped to the model's angles (about the lateral axis Z, positive turning
X forward towards Y up): hip flexion as it is, knee flexion negated (the model's knee angle is
extension), ankle dorsiflexion as it is, the trunk angle the negated pelvic tilt about its mean
(a forward tilt leans the trunk forward, which is negative). The rest is made up, smooth and of
walking's size: shoulders swinging 15 degrees against the hip of their side, elbows flexed
20 +- 8 degrees, the neck still, the hip moving forward at 1.2 m/s and 0.92 m above the
ground with a 2 cm oscillation twice a cycle. Not a measured motion: a smooth one to track.

The 3D model gets the same sagittal motion on its X (lateral) axes, in gaitgen's signs (which
are the planar model's: hip flexion, knee extension, ankle dorsiflexion positive), the pelvis
tilting as the planar trunk with the torso, neck, head, hands and forefeet fixed to their
parents, the lumbar joint 1.10 m above the ground (+- 1 cm) and every out-of-plane angle zero.

Usage: tools/seed_references.py [SCHWARTZ2008_JSON] [OUTPUT_DIR]
"""

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DATA = os.path.join(ROOT, "..", "shared", "data", "normative", "Schwartz2008.json")
OUT = os.path.join(ROOT, "gaitgen", "tests", "fixtures")

PERIOD = 1.1
RATE = 100
HARMONICS = 6


def fourier(rows):
    """Coefficients (a0, [(a_k, b_k)]) of the mean curve sampled at 0, 2, ..., 98 %."""
    mean = [0.5 * (r[1] + r[2]) for r in rows[:50]]
    n = len(mean)
    a0 = sum(mean) / n
    coefs = []
    for k in range(1, HARMONICS + 1):
        a = 2.0 / n * sum(m * math.cos(2 * math.pi * k * i / n) for i, m in enumerate(mean))
        b = 2.0 / n * sum(m * math.sin(2 * math.pi * k * i / n) for i, m in enumerate(mean))
        coefs.append((a, b))
    return a0, coefs


def evaluate(series, phase):
    """The series at `phase` (fraction of the cycle)."""
    a0, coefs = series
    return a0 + sum(
        a * math.cos(2 * math.pi * k * phase) + b * math.sin(2 * math.pi * k * phase)
        for k, (a, b) in enumerate(coefs, start=1)
    )


def write(path, columns, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("walk\nversion=1\n")
        f.write(f"nRows={len(rows)}\nnColumns={len(columns) + 1}\ninDegrees=yes\nendheader\n")
        f.write("\t".join(["time"] + columns) + "\n")
        for t, row in rows:
            f.write("\t".join([f"{t:.2f}"] + [repr(row.get(c, 0.0)) for c in columns]) + "\n")


def main():
    data = sys.argv[1] if len(sys.argv) > 1 else DATA
    out = sys.argv[2] if len(sys.argv) > 2 else OUT
    free = json.load(open(data))["Schwartz2008"]["Free"]
    hip = fourier(free["HipAngles"]["X"])
    knee = fourier(free["KneeAngles"]["X"])
    ankle = fourier(free["AnkleAngles"]["X"])
    tilt = fourier(free["PelvisAngles"]["X"])
    tilt_mean = tilt[0]
    planar_columns = [
        "hip_tx", "hip_ty", "trunk_angle", "neck_z",
        "right_shoulder_z", "right_elbow_z", "left_shoulder_z", "left_elbow_z",
        "right_hip_z", "right_knee_z", "right_ankle_z",
        "left_hip_z", "left_knee_z", "left_ankle_z",
    ]
    joints_3d = ["lumbar", "lower_neck", "upper_neck"] + [
        f"{side}_{j}"
        for side in ("right", "left")
        for j in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle", "mtp")
    ]
    columns_3d = ["pelvis_tx", "pelvis_ty", "pelvis_tz", "pelvis_tilt", "pelvis_list",
                  "pelvis_rotation"] + [f"{j}_{a}" for j in joints_3d for a in "xyz"]
    n = int(round(PERIOD * RATE)) + 1
    planar, three = [], []
    for r in range(n):
        t = r / RATE
        p = t / PERIOD
        row = {}
        row["hip_tx"] = 1.2 * t
        row["hip_ty"] = 0.92 + 0.01 * math.cos(4 * math.pi * p)
        row["trunk_angle"] = -(evaluate(tilt, p) - tilt_mean)
        d3 = {
            "pelvis_tx": 1.2 * t,
            "pelvis_ty": 1.10 + 0.01 * math.cos(4 * math.pi * p),
            "pelvis_tilt": row["trunk_angle"],
        }
        for side, shift in (("right", 0.0), ("left", 0.5)):
            q = p + shift
            angles = {
                "hip": evaluate(hip, q),
                "knee": -evaluate(knee, q),
                "ankle": evaluate(ankle, q),
                "shoulder": -15.0 * math.cos(2 * math.pi * q),
                "elbow": 20.0 + 8.0 * math.cos(2 * math.pi * q),
            }
            for joint, angle in angles.items():
                row[f"{side}_{joint}_z"] = angle
                d3[f"{side}_{joint}_x"] = angle
        planar.append((t, row))
        three.append((t, d3))
    write(os.path.join(out, "seed_planar", "walk.mot"), planar_columns, planar)
    write(os.path.join(out, "seed_3d", "walk.mot"), columns_3d, three)


if __name__ == "__main__":
    main()

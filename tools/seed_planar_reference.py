#!/usr/bin/env python3
"""A synthetic walking trial for the seed's planar model (gaitgen/data/seed_planar.toml).

Writes gaitgen/tests/fixtures/seed_planar/walk.mot: an OpenSim coordinates file (inDegrees=yes;
the base's translations in metres), one column per DOF of the model, 100 Hz over one gait cycle
of 1.1 s, the reference of `gaitgen track gaitgen/data/seed_planar.toml --reference ...`.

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

Usage: tools/seed_planar_reference.py [SCHWARTZ2008_JSON] [OUTPUT]
"""

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DATA = os.path.join(ROOT, "..", "shared", "data", "normative", "Schwartz2008.json")
OUT = os.path.join(ROOT, "gaitgen", "tests", "fixtures", "seed_planar", "walk.mot")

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


def main():
    data = sys.argv[1] if len(sys.argv) > 1 else DATA
    out = sys.argv[2] if len(sys.argv) > 2 else OUT
    free = json.load(open(data))["Schwartz2008"]["Free"]
    hip = fourier(free["HipAngles"]["X"])
    knee = fourier(free["KneeAngles"]["X"])
    ankle = fourier(free["AnkleAngles"]["X"])
    tilt = fourier(free["PelvisAngles"]["X"])
    tilt_mean = tilt[0]
    columns = [
        "hip_tx", "hip_ty", "trunk_angle", "neck_z",
        "right_shoulder_z", "right_elbow_z", "left_shoulder_z", "left_elbow_z",
        "right_hip_z", "right_knee_z", "right_ankle_z",
        "left_hip_z", "left_knee_z", "left_ankle_z",
    ]
    rows = int(round(PERIOD * RATE)) + 1
    lines = []
    for r in range(rows):
        t = r / RATE
        p = t / PERIOD
        row = {}
        row["hip_tx"] = 1.2 * t
        row["hip_ty"] = 0.92 + 0.01 * math.cos(4 * math.pi * p)
        row["trunk_angle"] = -(evaluate(tilt, p) - tilt_mean)
        row["neck_z"] = 0.0
        for side, shift in (("right", 0.0), ("left", 0.5)):
            q = p + shift
            h = evaluate(hip, q)
            row[f"{side}_hip_z"] = h
            row[f"{side}_knee_z"] = -evaluate(knee, q)
            row[f"{side}_ankle_z"] = evaluate(ankle, q)
            row[f"{side}_shoulder_z"] = -15.0 * math.cos(2 * math.pi * q)
            row[f"{side}_elbow_z"] = 20.0 + 8.0 * math.cos(2 * math.pi * q)
        lines.append("\t".join([f"{t:.2f}"] + [repr(row[c]) for c in columns]))
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        f.write("walk\nversion=1\n")
        f.write(f"nRows={rows}\nnColumns={len(columns) + 1}\ninDegrees=yes\nendheader\n")
        f.write("\t".join(["time"] + columns) + "\n")
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

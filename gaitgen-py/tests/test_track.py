"""`gaitgen.track`: the run `gaitgen track` makes, to the bit, and its errors."""

import csv

import numpy as np
import pytest

import gaitgen
from conftest import run


def test_track_equals_the_command(gaitgen_cli, tmp_path):
    got = gaitgen.track(controller="ctc", step=0.01, duration=0.3)
    out = tmp_path / "track"
    done = run([gaitgen_cli, "track", "--controller", "ctc", "--step", "0.01", "--duration", "0.3", "-o", out])
    assert done.returncode == 0, done.stderr
    with open(out / "tracking.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(got["time"]) == 31
    assert got["failure"] is None
    dofs = got["dofs"]
    moved = [name for name in dofs if name in rows[0]]
    assert len(moved) >= 24
    for i, row in enumerate(rows):
        assert float(row["time"]) == got["time"][i]
        for name in moved:
            d = dofs.index(name)
            assert float(row[name]) == got["q"][i, d]
            assert float(row[f"{name}.reference"]) == got["q_ref"][i, d]
            assert float(row[f"tau.{name}"]) == got["tau"][i, d]
    # Computed torque control follows the reference closely (the README's figures at 10 ms).
    assert got["errors"]["angle"] < 1e-3
    assert np.abs(got["q"] - got["q_ref"]).max() < 1e-2


def test_track_errors(root):
    with pytest.raises(gaitgen.GaitgenError, match=r"controller = 'lqr': give `ff`"):
        gaitgen.track(controller="lqr")
    with pytest.raises(gaitgen.GaitgenError, match=r"step must be a positive finite number, not -0.001"):
        gaitgen.track(step=-1e-3)
    with pytest.raises(gaitgen.GaitgenError, match=r"method = 'leapfrog'"):
        gaitgen.track(method="leapfrog")
    # A model without a floating phase has no forward dynamics to track with.
    with pytest.raises(gaitgen.GaitgenError, match=r"floating"):
        gaitgen.track(gaitgen.Model.from_spec(root / "tests/models/pendulum.toml"))


def _tracking_csv(path):
    with open(path / "tracking.csv") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("reactions", [None, "base"])
def test_joints_actuated_equals_the_command(gaitgen_cli, tmp_path, reactions):
    # The section 6.2 swap with the push, the reactions at the feet (default) and on the base:
    # the binding's run is the command's, to the bit, the external loads' generalised forces
    # included.
    outputs = "joints,-lumbosacral_x,pelvis_ty"
    kw = {} if reactions is None else {"reactions": reactions}
    got = gaitgen.track(actuation="joints", outputs=outputs, perturbation=(0, 1, 0), duration=0.02, **kw)
    out = tmp_path / "track"
    cmd = [gaitgen_cli, "track", "--actuation", "joints", "--outputs", outputs, "--perturbation", "0,1,0"]
    cmd += ["--duration", "0.02", "-o", out] + ([] if reactions is None else ["--reactions", reactions])
    done = run(cmd)
    assert done.returncode == 0, done.stderr
    where = "on the base" if reactions == "base" else "at the feet"
    assert f"the reactions {where}" in done.stdout
    rows = _tracking_csv(out)
    assert len(rows) == len(got["time"]) == 21
    assert got["failure"] is None
    dofs = got["dofs"]
    for i, row in enumerate(rows):
        for name in dofs:
            if name not in row:
                continue
            d = dofs.index(name)
            assert float(row[name]) == got["q"][i, d]
            assert float(row[f"tau.{name}"]) == got["tau"][i, d]
            assert float(row[f"ext.{name}"]) == got["external"][i, d]
    # The base is never actuated; the push is in the external loads on top of the reactions.
    for name in ["pelvis_tx", "pelvis_ty", "pelvis_tz", "pelvis_tilt", "pelvis_list", "pelvis_rotation"]:
        assert not got["tau"][:, dofs.index(name)].any()
    ty = dofs.index("pelvis_ty")
    push = got["external"][:, ty] - got["tau_ref"][:, ty]
    # At the feet the loads' total force is the reference's to a few hundredths of a newton
    # (interpolated between samples).
    assert np.abs(push - 1.0).max() < (5e-2 if reactions is None else 1e-9)


def test_weights_and_outputs_as_lists_are_the_texts():
    # Every coordinate an output (the least squares), the weights as a list and as the
    # command's text: the same run.
    model = gaitgen.track(actuation="joints", duration=0.001)
    moved = [n for n in model["dofs"] if n != "rollover"]
    weights = [2.0 if n.startswith("pelvis") else 1.0 for n in moved]
    text = "1," + ",".join(f"{n}=2" for n in moved if n.startswith("pelvis"))
    a = gaitgen.track(actuation="joints", outputs=moved, weights=weights, duration=0.005)
    b = gaitgen.track(actuation="joints", outputs="all", weights=text, duration=0.005)
    assert a["failure"] is None
    assert np.array_equal(a["q"], b["q"]) and np.array_equal(a["tau"], b["tau"])


def test_joints_actuated_errors():
    with pytest.raises(gaitgen.GaitgenError, match=r"actuation = 'pelvis'"):
        gaitgen.track(actuation="pelvis")
    with pytest.raises(gaitgen.GaitgenError, match=r"reactions applies to actuation = 'joints' only"):
        gaitgen.track(reactions="base")
    with pytest.raises(gaitgen.GaitgenError, match=r"give controller = 'ctc'"):
        gaitgen.track(actuation="joints", controller="pd")
    with pytest.raises(gaitgen.GaitgenError, match=r"reactions = 'hands': give `feet`"):
        gaitgen.track(actuation="joints", reactions="hands")
    with pytest.raises(gaitgen.GaitgenError, match=r"give three finite numbers"):
        gaitgen.track(actuation="joints", perturbation=(0, float("nan"), 0))
    with pytest.raises(gaitgen.GaitgenError, match=r"the model has no DOF `nonesuch`"):
        gaitgen.track(actuation="joints", outputs=["nonesuch"])


def test_a_trial_with_its_measured_reactions_equals_the_command(gaitgen_cli, root, tmp_path):
    # The imported gait23 trial with its ground reactions at the feet (the distributed shares
    # of gaitgen id), joints actuated: the binding's run is the command's, to the bit.
    spec = root / "tests/opensim/specs/gait23.toml"
    trial, grf = root / "tests/opensim/trial/coordinates.mot", root / "tests/opensim/trial/grf.mot"
    model = gaitgen.Model.from_spec(spec)
    got = gaitgen.track(model, reference=trial, grf=grf, actuation="joints", duration=0.02)
    out = tmp_path / "track"
    cmd = [gaitgen_cli, "track", spec, "--reference", trial, "--grf", grf, "--actuation", "joints"]
    done = run(cmd + ["--duration", "0.02", "-o", out])
    assert done.returncode == 0, done.stderr
    assert "the reactions at the feet" in done.stdout
    rows = _tracking_csv(out)
    assert len(rows) == len(got["time"]) == 21
    assert got["failure"] is None
    dofs = got["dofs"]
    moved = [name for name in dofs if name in rows[0]]
    assert len(moved) >= 17
    for i, row in enumerate(rows):
        for name in moved:
            d = dofs.index(name)
            assert float(row[name]) == got["q"][i, d]
            assert float(row[f"tau.{name}"]) == got["tau"][i, d]
            assert float(row[f"ext.{name}"]) == got["external"][i, d]
    # The feet carry the reactions: their generalised forces are not zero.
    assert np.abs(got["external"]).max() > 10.0
    with pytest.raises(gaitgen.GaitgenError, match=r"grf gives a trial's ground reactions"):
        gaitgen.track(grf=grf)
    with pytest.raises(gaitgen.GaitgenError, match=r"loads names the force sets of a grf file"):
        gaitgen.track(model, reference=trial, loads=grf)


def test_an_orthosis_as_bodies_equals_the_command(gaitgen_cli, root, tmp_path):
    # The shipped KAFO as bodies of their own, fully actuated: the binding's run is the
    # command's, to the bit, the orthoses' DOFs, the device's torques and the cuffs included.
    kafo = root / "gaitgen/data/kafo_bodies.toml"
    got = gaitgen.track(orthosis=kafo, duration=0.02)
    out = tmp_path / "track"
    done = run([gaitgen_cli, "track", "--orthosis", kafo, "--duration", "0.02", "-o", out])
    assert done.returncode == 0, done.stderr
    rows = _tracking_csv(out)
    assert len(rows) == len(got["time"]) == 21
    assert got["failure"] is None
    dofs = got["dofs"]
    assert dofs[-4:] == ["right_kafo_ankle", "left_kafo_ankle", "right_kafo_knee", "left_kafo_knee"]
    assert got["springs"] == ["right_knee_cuff", "right_hip_cuff", "left_knee_cuff", "left_hip_cuff"]
    assert got["interaction"].shape == (21, 4, 2)
    for i, row in enumerate(rows):
        for name in dofs:
            if name not in row:
                continue
            d = dofs.index(name)
            assert float(row[name]) == got["q"][i, d]
            assert float(row[f"tau.{name}"]) == got["tau"][i, d]
            if f"device.{name}" in row:
                assert float(row[f"device.{name}"]) == got["device"][i, d]
        for k, spring in enumerate(got["springs"]):
            assert float(row[f"spring.{spring}.misalignment"]) == got["interaction"][i, k, 0]
            assert float(row[f"spring.{spring}.force"]) == got["interaction"][i, k, 1]
    # The orthoses are left free.
    assert not got["tau"][:, -4:].any()
    with pytest.raises(gaitgen.GaitgenError, match=r"a device's bodies are left to their own dynamics"):
        gaitgen.track(orthosis=kafo, controller="ff")


def test_contact_models_equal_the_command(gaitgen_cli, tmp_path):
    # The planar foot fitted by a small swarm, the joints actuated: the same fit and run as
    # the command's.
    got = gaitgen.track(actuation="joints", contact="planar", fit_swarm=(6, 3), duration=0.01)
    out = tmp_path / "track"
    cmd = [gaitgen_cli, "track", "--actuation", "joints", "--contact", "planar", "--fit-swarm", "6,3"]
    done = run(cmd + ["--duration", "0.01", "-o", out])
    assert done.returncode == 0, done.stderr
    assert got["note"] is not None and got["note"] in done.stdout
    rows = _tracking_csv(out)
    assert len(rows) == len(got["time"]) == 11
    dofs = got["dofs"]
    for i, row in enumerate(rows):
        for name in dofs:
            if name in row:
                assert float(row[name]) == got["q"][i, dofs.index(name)]
    with pytest.raises(gaitgen.GaitgenError, match=r"sole applies to contact = 'planar' only"):
        gaitgen.track(actuation="joints", sole=[0.0, 0.0])

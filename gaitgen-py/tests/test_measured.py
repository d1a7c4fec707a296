"""`gaitgen.id`: a measured trial (OpenSim's gait23 model imported, its trial files) gives
the files `gaitgen id` writes, byte for byte, arrays equal to them, and OpenSim's
InverseDynamicsTool's generalised forces."""

import numpy as np
import pytest

import gaitgen
from conftest import run


def storage(text):
    """An OpenSim storage's column names and values."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader") + 1
    names = lines[start].split("\t")
    values = np.array([[float(x) for x in line.split("\t")] for line in lines[start + 1 :] if line.strip()])
    return names, values


@pytest.fixture(scope="module")
def gait23(gaitgen_cli, root, tmp_path_factory):
    spec = tmp_path_factory.mktemp("gait23") / "gait23.toml"
    done = run([gaitgen_cli, "import", root / "tests/opensim/models/gait23.osim", "-o", spec])
    assert done.returncode == 0, done.stderr
    return spec


def trial(root, name):
    return root / "tests/opensim/trial" / name


def test_id_equals_the_command_and_opensim(gaitgen_cli, root, gait23, tmp_path):
    files = dict(
        coordinates=trial(root, "coordinates.mot"),
        grf=trial(root, "grf.mot"),
        loads=trial(root, "grf_loads.xml"),
    )
    model = gaitgen.Model.from_spec(gait23)
    got = gaitgen.id(model, cutoff=None, **files)
    out = tmp_path / "id"
    done = run(
        [gaitgen_cli, "id", gait23, "--coordinates", files["coordinates"], "--grf", files["grf"],
         "--loads", files["loads"], "--cutoff", "none", "-o", out]
    )
    assert done.returncode == 0, done.stderr
    for name, text in got["files"].items():
        assert (out / name).read_text() == text, name
    assert done.stdout.startswith(got["summary"])

    names, values = storage(got["files"]["inverse_dynamics.sto"])
    assert names[1:] == got["tau_columns"]
    np.testing.assert_array_equal(values[:, 0], got["time"])
    np.testing.assert_array_equal(values[:, 1:], got["tau"])
    frames, joints = len(got["time"]), len(got["joints"])
    assert got["joint_force"].shape == got["joint_moment"].shape == (frames, joints, 3)
    assert got["residuals"].shape == (frames, 6) and len(got["residual_columns"]) == 6

    # OpenSim's InverseDynamicsTool on the same model and trial (tools/opensim/make_trial.py).
    names_os, opensim = storage(trial(root, "id_tool.sto").read_text())
    np.testing.assert_allclose(opensim[:, 0], got["time"], rtol=0, atol=1e-12)
    for k, name in enumerate(got["tau_columns"]):
        want = opensim[:, names_os.index(name)]
        scale = np.maximum(1.0, np.abs(opensim[:, 1:]).max(axis=1))
        assert np.max(np.abs(got["tau"][:, k] - want) / scale) < 1e-8, name


def test_id_errors_name_the_problem(root, gait23, tmp_path):
    model = gaitgen.Model.from_spec(gait23)
    coordinates = trial(root, "coordinates.mot")
    with pytest.raises(gaitgen.GaitgenError, match=r"cannot read .*missing\.mot"):
        gaitgen.id(model, tmp_path / "missing.mot")
    with pytest.raises(gaitgen.GaitgenError, match=r"cutoff = -3: give a frequency in Hz above 0"):
        gaitgen.id(model, coordinates, cutoff=-3.0)
    with pytest.raises(gaitgen.GaitgenError, match=r"method = 'shared': give 'measured' or 'distributed'"):
        gaitgen.id(model, coordinates, method="shared")
    with pytest.raises(gaitgen.GaitgenError, match=r"has no phase of kind `floating`|floating"):
        gaitgen.id(gaitgen.Model.from_spec(root / "tests/models/pendulum.toml"), coordinates)

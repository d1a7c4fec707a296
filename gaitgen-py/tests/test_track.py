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


def test_track_errors():
    with pytest.raises(gaitgen.GaitgenError, match=r"controller = 'lqr': give 'ff'"):
        gaitgen.track(controller="lqr")
    with pytest.raises(gaitgen.GaitgenError, match=r"step must be a positive finite number, not -0.001"):
        gaitgen.track(step=-1e-3)
    with pytest.raises(gaitgen.GaitgenError, match=r"method = 'leapfrog'"):
        gaitgen.track(method="leapfrog")
    with pytest.raises(gaitgen.GaitgenError, match=r"floating"):
        gaitgen.track(gaitgen.Model.default())

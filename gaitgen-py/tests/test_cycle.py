"""Cycles: `evaluate_cycle` against `gaitgen cycle` and against `inverse` on its own states,
the reverse pass against finite differences and across the two engines, and `fit_cycle`."""

import csv
import re

import numpy as np
import pytest

import gaitgen
from conftest import run
from test_inverse import _renamed_default, flat


def cycle_csv(gaitgen_cli, spec, samples, tmp_path):
    out = tmp_path / "cycle"
    done = run([gaitgen_cli, "cycle", spec, "-o", out, "--samples", samples])
    assert done.returncode == 0, done.stderr
    with open(out / "cycle.csv") as f:
        rows = list(csv.DictReader(f))
    return rows


def test_evaluation_equals_gaitgen_cycle_on_the_reference(gaitgen_cli, tmp_path):
    spec = tmp_path / "renamed.toml"
    spec.write_text(_renamed_default())
    model = gaitgen.Model.from_spec(spec)
    assert not model.generated
    got = model.evaluate_cycle(samples=60)
    rows = cycle_csv(gaitgen_cli, spec, 60, tmp_path)
    assert len(rows) == 60
    values = flat(got)
    for i, row in enumerate(rows):
        assert float(row["time"]) == got["time"][i]
        assert row["phase"] == model.phases[got["phase"][i]]
        for k, d in enumerate(model.dofs):
            if f"q.{d}" not in row:  # the floating base's, idle in a cycle: not in the CSV
                assert d.startswith("pelvis_") and got["q"][i, k] == 0.0
                continue
            assert float(row[f"q.{d}"]) == got["q"][i, k]
            assert float(row[f"qdd.{d}"]) == got["qdd"][i, k]
        kept = [j for j, c in enumerate(model.outputs) if c in row]
        assert len(kept) == len(model.outputs) - 6
        want = [float(row[model.outputs[j]]) for j in kept]
        np.testing.assert_array_equal(values[i][kept], want)


def test_the_generated_evaluation_is_inverse_on_its_states_and_close_to_the_reference():
    model = gaitgen.Model.default()
    got = model.evaluate_cycle(samples=100)
    assert got["q"].shape == (100, 31) and got["phase"].dtype == np.int64
    for p, phase in enumerate(model.phases):
        at = got["phase"] == p
        if phase == "floating":  # no cycle runs through the floating phase
            assert not at.any()
            continue
        assert at.any()
        again = model.inverse(phase, np.ascontiguousarray(got["q"][at]), np.ascontiguousarray(got["qd"][at]), np.ascontiguousarray(got["qdd"][at]), sta=np.ascontiguousarray(got["sta"][at]))
        np.testing.assert_array_equal(flat(again), flat(got)[at])
    reference = gaitgen.Model.from_toml(_renamed_default()).evaluate_cycle(samples=100)
    scale = np.abs(flat(reference)).max()
    assert np.abs(flat(got) - flat(reference)).max() < 1e-11 * scale
    norms = [t["norms"] for t in got["transitions"]]
    assert all(n.shape == (4,) for n in norms)
    # The default cycle is consistent at heel strike to the tolerances it was refitted to.
    assert max(n[0] for n in norms) < 1e-3


def with_coefficient(text, dof, which, k, delta):
    """The cycle text with coefficient `which` (a0, a or b; index k) of `dof` changed."""
    line = re.search(rf"^{dof} = \{{.*$", text, re.M).group(0)
    if which == "a0":
        old = re.search(r"a0 = ([-0-9.e]+)", line).group(1)
        new = line.replace(f"a0 = {old}", f"a0 = {float(old) + delta!r}", 1)
    else:
        values = re.search(rf"\b{which} = \[([^\]]*)\]", line).group(1)
        items = [float(v) for v in values.split(",")]
        items[k] += delta
        new = line.replace(f"{which} = [{values}]", f"{which} = [{', '.join(repr(v) for v in items)}]", 1)
    return text.replace(line, new, 1)


@pytest.mark.parametrize("coefficient", [("right_knee_x", "a0", 0), ("right_hip_x", "b", 1), ("right_foot", "a", 0)])
def test_the_gradient_is_the_finite_difference(coefficient):
    model = gaitgen.Model.default()
    text = gaitgen.Cycle.default().to_toml()
    column = model.outputs.index("tau.right_knee_x")
    samples = 40

    def objective(cycle):
        tau = model.evaluate_cycle(cycle, samples)["tau"][:, model.dofs.index("right_knee_x")]
        return 0.5 * float(np.sum(tau**2)), tau

    _, tau = objective(gaitgen.Cycle.from_toml(text))
    bar = np.zeros((samples, len(model.outputs)))
    bar[:, column] = tau
    grad = model.cycle_gradient(gaitgen.Cycle.from_toml(text), samples, loads_bar=bar)
    dof, which, k = coefficient
    stem = f"ground.{dof}" if dof.endswith("foot") else dof
    name = f"{stem}.a0" if which == "a0" else f"{stem}.{which}{k + 1}"
    analytic = grad["gradient"][grad["names"].index(name)]
    h = 1e-6
    up = objective(gaitgen.Cycle.from_toml(with_coefficient(text, dof, which, k, h)))[0]
    down = objective(gaitgen.Cycle.from_toml(with_coefficient(text, dof, which, k, -h)))[0]
    numeric = (up - down) / (2 * h)
    assert abs(analytic - numeric) <= 1e-6 * max(1.0, abs(numeric)), (analytic, numeric)
    assert abs(analytic) > 1.0  # a coefficient the objective depends on


def test_the_tapes_and_the_generated_reverse_pass_agree():
    generated = gaitgen.Model.default()
    interpreted = gaitgen.Model.from_toml(_renamed_default())
    samples = 30
    rng = np.random.default_rng(5)
    bar = rng.normal(size=(samples, len(generated.outputs)))
    q_bar = rng.normal(size=(samples, len(generated.dofs)))
    a = generated.cycle_gradient(None, samples, loads_bar=bar, q_bar=q_bar)
    b = interpreted.cycle_gradient(None, samples, loads_bar=bar, q_bar=q_bar)
    assert a["names"] == b["names"]
    assert len(a["names"]) == len(a["gradient"]) > 100
    scale = np.abs(a["gradient"]).max()
    assert np.abs(a["gradient"] - b["gradient"]).max() < 1e-9 * scale


def test_fit_cycle_recovers_the_series_it_samples():
    model = gaitgen.Model.default()
    samples = 200
    got = model.evaluate_cycle(samples=samples)
    # A cycle moves neither the rollover nor the floating base (idle in the stance phases).
    base = {d["name"] for d in model.describe()["dofs"] if d.get("floating")}
    columns = {
        d: np.ascontiguousarray(got["q"][:, k])
        for k, d in enumerate(model.dofs)
        if d != "rollover" and d not in base
    }
    cycle, report = gaitgen.fit_cycle(model, got["time"], columns, order=5, period=1.1)
    assert isinstance(cycle, gaitgen.Cycle) and cycle.period == 1.1
    assert max(report["rms"][d] for d in columns) < 1e-12
    again = model.evaluate_cycle(cycle, samples)
    moved = [k for k, d in enumerate(model.dofs) if d in columns]
    assert np.abs(again["q"][:, moved] - got["q"][:, moved]).max() < 1e-12


def test_cycle_errors():
    model = gaitgen.Model.default()
    with pytest.raises(gaitgen.GaitgenError, match=r"samples = 1: give 2 to 100000"):
        model.evaluate_cycle(samples=1)
    with pytest.raises(gaitgen.GaitgenError, match=r"bad\.toml:1:"):
        gaitgen.Cycle.from_toml("period = -1\n", "bad.toml")
    legs = gaitgen.Model.from_spec(gaitgen_root() / "tests/models/pendulum.toml")
    with pytest.raises(gaitgen.GaitgenError, match=r"default_cycle\.toml"):
        legs.evaluate_cycle()
    with pytest.raises(gaitgen.GaitgenError, match=r"`loads_bar` has 3 rows for 10 samples"):
        model.cycle_gradient(None, 10, loads_bar=np.zeros((3, len(model.outputs))))


def gaitgen_root():
    from conftest import ROOT

    return ROOT

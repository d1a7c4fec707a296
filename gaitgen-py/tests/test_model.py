"""`Model`: loading (file, text, the default), what it describes, and the command line's
located messages as exceptions."""

import json

import pytest

import gaitgen
from conftest import run


def describe_cli(gaitgen_cli, spec, *extra):
    done = run([gaitgen_cli, "describe", spec, "--json", *extra])
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("spec", ["generated-model/skeleton.toml", "tests/models/general_legs.toml", "tests/models/floating_leg.toml"])
def test_describe_is_the_commands_json(gaitgen_cli, root, spec):
    model = gaitgen.Model.from_spec(root / spec)
    described = model.describe()
    assert described == describe_cli(gaitgen_cli, root / spec)
    assert model.dofs == [d["name"] for d in described["dofs"]]
    assert model.phases == [p["name"] for p in described["phases"]]
    assert model.segments == [s["name"] for s in described["segments"]]
    assert model.joints == [s["joint"]["name"] for s in described["segments"] if s["joint"]]
    assert model.feet == [f["segment"] for f in described["rollover"]["feet"]]
    assert model.total_mass == pytest.approx(described["total_mass"], rel=1e-15)
    assert model.name == described["name"]


def test_the_shipped_skeleton_is_the_generated_model(root):
    default = gaitgen.Model.default()
    from_file = gaitgen.Model.from_spec(root / "generated-model/skeleton.toml")
    assert default.generated and from_file.generated
    assert default.describe() == from_file.describe()
    text = (root / "tests/models/general_legs.toml").read_text()
    assert gaitgen.Model.from_toml(text, "legs.toml").describe() == gaitgen.Model.from_spec(
        root / "tests/models/general_legs.toml"
    ).describe()


def test_rescaling_is_the_commands(gaitgen_cli, root):
    spec = root / "generated-model/skeleton.toml"
    model = gaitgen.Model.from_spec(spec, mass=82.0, height=1.8)
    assert not model.generated
    assert model.total_mass == pytest.approx(82.0, rel=1e-12)
    assert model.describe() == describe_cli(gaitgen_cli, spec, "--mass", "82", "--height", "1.8")
    with pytest.raises(gaitgen.GaitgenError, match=r"mass and height need the spec's `\[body\]`"):
        gaitgen.Model.from_spec(root / "tests/models/pendulum.toml", mass=80.0)


def test_a_bad_spec_raises_the_commands_located_message(gaitgen_cli, root, tmp_path):
    text = (root / "tests/models/general_legs.toml").read_text()
    bad = text.replace("mass = ", "mass = -", 1)
    assert bad != text
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    with pytest.raises(gaitgen.GaitgenError) as error:
        gaitgen.Model.from_spec(path)
    message = str(error.value)
    assert f"{path}:" in message and "mass" in message
    done = run([gaitgen_cli, "check", path])
    assert done.returncode != 0
    assert message in done.stderr
    with pytest.raises(gaitgen.GaitgenError) as from_text:
        gaitgen.Model.from_toml(bad, str(path))
    assert str(from_text.value) == message


def test_a_missing_file_says_so(tmp_path):
    with pytest.raises(gaitgen.GaitgenError, match=r"cannot read .*nowhere\.toml"):
        gaitgen.Model.from_spec(tmp_path / "nowhere.toml")


def test_repr_and_version():
    model = gaitgen.Model.default()
    assert repr(model).startswith("gaitgen.Model('salehi2017' from the default model: 13 segments, 31 DOFs")
    assert gaitgen.__version__.count(".") == 2
    assert issubclass(gaitgen.GaitgenError, ValueError)

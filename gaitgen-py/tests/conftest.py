"""Fixtures of the Python tests: the repository's files, and the Rust programs the Python
results are held against (`gaitgen` and the generated model's `eval`), built with cargo."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cargo_binary(package: str, binary: str) -> pathlib.Path:
    """The path of `binary` of `package`: in the folder `GAITGEN_TEST_BIN_DIR` names, as it is
    there (CI points it at what `cargo test --workspace` built: building one package alone
    would unify its dependencies' features differently and rebuild them), or else built now
    with cargo (in the profile `GAITGEN_TEST_PROFILE`, dev by default)."""
    given = os.environ.get("GAITGEN_TEST_BIN_DIR")
    if given:
        path = pathlib.Path(given) / binary
        assert path.is_file(), f"GAITGEN_TEST_BIN_DIR has no {binary}: {path}"
        return path
    profile = os.environ.get("GAITGEN_TEST_PROFILE", "dev")
    subprocess.run(
        ["cargo", "build", "-q", "--locked", "--profile", profile, "-p", package, "--bin", binary],
        cwd=ROOT,
        check=True,
    )
    meta = subprocess.run(
        ["cargo", "metadata", "-q", "--format-version", "1", "--no-deps"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    target = pathlib.Path(json.loads(meta.stdout)["target_directory"])
    return target / ("debug" if profile == "dev" else profile) / binary


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def gaitgen_cli() -> pathlib.Path:
    return cargo_binary("gaitgen", "gaitgen")


@pytest.fixture(scope="session")
def eval_cli() -> pathlib.Path:
    return cargo_binary("generated-model", "eval")


def run(cmd, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def read_csv(path) -> tuple[list[str], list[list[float]]]:
    """A CSV of numbers: the header and the rows, each cell read back to the same float."""
    lines = pathlib.Path(path).read_text().splitlines()
    header = lines[0].split(",")
    rows = [[float(x) if x else float("nan") for x in line.split(",")] for line in lines[1:]]
    return header, rows


def write_csv(path, header: list[str], rows) -> None:
    """Writes numbers in the shortest form that reads back to the same float (repr)."""
    text = ",".join(header) + "\n"
    text += "".join(",".join(repr(float(x)) for x in row) + "\n" for row in rows)
    pathlib.Path(path).write_text(text)

"""Whatever the arguments, the package raises a clear error, never a Rust panic: random
shapes, dtypes, values and objects for every argument of every function (a fixed seed, so
a failure repeats)."""

import numpy as np
import pytest

import gaitgen

RNG = np.random.default_rng(2026)


def junk(n=25):
    """One random argument: arrays of odd shapes, dtypes and values, or other objects."""
    choice = RNG.integers(0, 16)
    shapes = [(), (0,), (n,), (3, n), (n, 3), (2, 3, n), (0, n), (1, 6), (4, 13, 6), (13, 6)]
    shape = shapes[RNG.integers(0, len(shapes))]
    values = [0.0, np.nan, np.inf, -np.inf, 1e308, -1e-308, 5e6, 0.5]
    if choice < 6:
        a = RNG.normal(size=shape) * 10.0 ** RNG.integers(-3, 8)
        if a.size and RNG.random() < 0.5:
            a.flat[RNG.integers(0, a.size)] = values[RNG.integers(0, len(values))]
        return a
    return [
        None,
        "right_single_stance",
        -1,
        10**30,
        3.5,
        [1.0, 2.0],
        {"tau": np.zeros(3)},
        np.zeros((3, n), dtype=np.int32),
        np.zeros((6, n)).T,
        object(),
    ][choice - 6]


ALLOWED = (gaitgen.GaitgenError, TypeError, ValueError, OverflowError)


def call(f, *args, **kwargs):
    try:
        f(*args, **kwargs)
    except ALLOWED:
        pass
    except BaseException as e:  # a pyo3 PanicException derives from BaseException
        pytest.fail(f"{type(e).__name__}: {e} from {f.__name__}{args!r} {kwargs!r}")


@pytest.mark.parametrize("round", range(300))
def test_inverse_never_panics(round):
    model = gaitgen.Model.default()
    phase = [0, 1, 2, 3, 4, -1, "left_single_stance", "x", None, 2.5][RNG.integers(0, 10)]
    q, qd, qdd = junk(), junk(), junk()
    kwargs = {}
    if RNG.random() < 0.5:
        kwargs["sta"] = junk() if RNG.random() < 0.5 else float(RNG.normal())
    if RNG.random() < 0.3:
        kwargs["external"] = junk()
    if RNG.random() < 0.2:
        kwargs["out"] = junk() if RNG.random() < 0.5 else {"tau": junk()}
    call(model.inverse, phase, q, qd, qdd, **kwargs)


@pytest.mark.parametrize("round", range(60))
def test_the_other_functions_never_panic(round, tmp_path):
    model = gaitgen.Model.default()
    samples = [0, 1, 2, 3, 7, -5, 10**9, 2.5, None][RNG.integers(0, 9)]
    call(model.evaluate_cycle, None, samples)
    call(model.cycle_gradient, None, 8, loads_bar=junk(), q_bar=junk())
    call(gaitgen.fit_cycle, model, junk(), {"right_knee_x": junk(), "nope": junk()})
    text = ["", "period = 1.1", "[dofs]\nx = 1", "\x00\xff", "period = -1e308\nsymmetric = 3"][RNG.integers(0, 5)]
    call(gaitgen.Cycle.from_toml, text)
    call(gaitgen.Model.from_toml, text)
    bad = tmp_path / "trial.mot"
    bad.write_bytes(RNG.bytes(int(RNG.integers(0, 400))))
    call(gaitgen.id, model, bad)
    call(
        gaitgen.track,
        None,
        None,
        ["ctc", "pd", "ff", "x"][RNG.integers(0, 4)],
        cp=float(RNG.choice([1e3, -1.0, np.nan, 1e300])),
        step=float(RNG.choice([1e-2, 0.0, -1.0, np.inf, 10.0, 1e-12])),
        duration=float(RNG.choice([0.02, -1.0, np.nan])),
    )

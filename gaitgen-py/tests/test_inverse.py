"""`Model.inverse`: the same numbers as the Rust programs on the same states, to the bit
(the generated code's `eval` for the default model, `gaitgen inverse` for any other), the
shapes and dtypes it promises, and a clear error for every kind of bad array."""

import threading
import time

import numpy as np
import pytest

import gaitgen
from conftest import read_csv, run, write_csv


def random_states(model, rows, seed=0):
    rng = np.random.default_rng(seed)
    n = len(model.dofs)
    q = rng.uniform(-0.5, 0.5, (rows, n))
    qd = rng.uniform(-2.0, 2.0, (rows, n))
    qdd = rng.uniform(-10.0, 10.0, (rows, n))
    sta = rng.uniform(0.0, 1.0, rows)
    return q, qd, qdd, sta


def flat(out):
    """The dict's arrays as the flat output columns (`Model.outputs`), row by row."""
    rows = out["tau"].shape[0]
    keys = ["tau", "joint_force", "joint_moment", "grf", "grm", "cop", "free_moment"]
    return np.concatenate([out[k].reshape(rows, -1) for k in keys], axis=1)


def through_cli(program, model_args, model, phase, q, qd, qdd, sta, tmp_path, extra=None):
    """The outputs of `program` (eval or gaitgen inverse) on the same states."""
    header = [f"{k}.{d}" for k in ("q", "qd", "qdd") for d in model.dofs] + ["sta"]
    rows = np.concatenate([q, qd, qdd, sta[:, None]], axis=1)
    if extra is not None:
        header += extra[0]
        rows = np.concatenate([rows, extra[1]], axis=1)
    write_csv(tmp_path / "in.csv", header, rows)
    out = tmp_path / "out.csv"
    done = run(
        [program, *model_args, "--phase", phase, "--input", tmp_path / "in.csv", "--output", out]
    )
    assert done.returncode == 0, done.stderr
    names, values = read_csv(out)
    columns = [names.index(c) for c in model.outputs]
    return np.array(values)[:, columns]


def test_the_default_model_runs_the_generated_code_and_equals_eval(eval_cli, tmp_path):
    model = gaitgen.Model.default()
    assert model.generated
    assert len(model.dofs) == 31 and len(model.phases) == 5  # the floating pelvis and phase
    for k, phase in enumerate(model.phases):
        q, qd, qdd, sta = random_states(model, 41, seed=k)
        got = flat(model.inverse(phase, q, qd, qdd, sta=sta))
        want = through_cli(eval_cli, [], model, phase, q, qd, qdd, sta, tmp_path)
        assert got.shape == want.shape
        np.testing.assert_array_equal(got, want)


def test_another_model_runs_the_reference_and_equals_gaitgen_inverse(
    gaitgen_cli, root, tmp_path
):
    spec = root / "tests/models/general_legs.toml"
    model = gaitgen.Model.from_spec(spec)
    assert not model.generated
    for k, phase in enumerate(model.phases):
        q, qd, qdd, sta = random_states(model, 17, seed=10 + k)
        got = flat(model.inverse(phase, q, qd, qdd, sta=sta))
        want = through_cli(gaitgen_cli, ["inverse", spec], model, phase, q, qd, qdd, sta, tmp_path)
        np.testing.assert_array_equal(got, want)


def test_external_wrenches_equal_the_commands_external_columns(gaitgen_cli, root, tmp_path):
    spec = root / "tests/models/floating_leg.toml"
    model = gaitgen.Model.from_spec(spec)
    segments = model.segments
    rows = 9
    q, qd, qdd, sta = random_states(model, rows, seed=3)
    rng = np.random.default_rng(4)
    external = np.zeros((rows, len(segments), 6))
    loaded = segments[-1]
    external[:, -1, :] = rng.uniform(-300, 300, (rows, 6))
    # The command takes a force at a point and a free torque: at the ground origin, the
    # torque is the moment about it.
    names = [f"ext.{loaded}.{kind}.{a}" for kind in ("force", "point", "torque") for a in "xyz"]
    cells = np.concatenate([external[:, -1, :3], np.zeros((rows, 3)), external[:, -1, 3:]], axis=1)
    for phase in model.phases:
        got = flat(model.inverse(phase, q, qd, qdd, sta=sta, external=external))
        want = through_cli(
            gaitgen_cli, ["inverse", spec], model, phase, q, qd, qdd, sta, tmp_path, (names, cells)
        )
        np.testing.assert_array_equal(got, want)
        without = flat(model.inverse(phase, q, qd, qdd, sta=sta))
        assert np.abs(got - without).max() > 1.0  # the loads act


def test_shapes_dtypes_and_one_state():
    model = gaitgen.Model.default()
    n, joints, feet = len(model.dofs), len(model.joints), len(model.feet)
    q, qd, qdd, _ = random_states(model, 6)
    out = model.inverse("right_single_stance", q, qd, qdd)
    shapes = {
        "tau": (6, n),
        "joint_force": (6, joints, 3),
        "joint_moment": (6, joints, 3),
        "grf": (6, feet, 3),
        "grm": (6, feet, 3),
        "cop": (6, feet, 2),
        "free_moment": (6, feet),
    }
    assert {k: v.shape for k, v in out.items()} == shapes
    assert all(v.dtype == np.float64 and v.flags.c_contiguous for v in out.values())
    assert flat(out).shape[1] == len(model.outputs)
    one = model.inverse(1, q[2], qd[2], qdd[2])
    for key, value in one.items():
        assert value.shape == shapes[key][1:]
        np.testing.assert_array_equal(value, out[key][2])
    # A number for `sta` is the same as one per row, and for one state a 0-d array too.
    many = model.inverse(0, q, qd, qdd, sta=np.full(6, 0.3))
    np.testing.assert_array_equal(model.inverse(0, q, qd, qdd, sta=0.3)["tau"], many["tau"])
    np.testing.assert_array_equal(model.inverse(0, q[1], qd[1], qdd[1], sta=np.array(0.3))["tau"], many["tau"][1])
    # The phase by index is the phase by name.
    np.testing.assert_array_equal(model.inverse(1, q, qd, qdd)["tau"], out["tau"])


def test_out_takes_the_results_of_the_call_in_the_arrays_of_an_earlier_one():
    model = gaitgen.Model.default()
    q, qd, qdd, _ = random_states(model, 70)
    first = model.inverse(1, q, qd, qdd)
    kept = {k: v for k, v in first.items()}
    q2, qd2, qdd2, _ = random_states(model, 70, seed=9)
    again = model.inverse(1, q2, qd2, qdd2, out=first)
    assert again is first and all(again[k] is kept[k] for k in kept)
    np.testing.assert_array_equal(flat(again), flat(model.inverse(1, q2, qd2, qdd2)))
    with pytest.raises(gaitgen.GaitgenError, match=r"`out\['tau'\]` has shape \(70, 31\)"):
        model.inverse(1, q2[:5], qd2[:5], qdd2[:5], out=first)
    with pytest.raises(gaitgen.GaitgenError, match=r"`out` has no `joint_force`"):
        model.inverse(1, q2, qd2, qdd2, out={"tau": first["tau"]})
    aliased = dict(first, tau=q2)
    with pytest.raises(gaitgen.GaitgenError, match=r"`out\['tau'\]` cannot be written"):
        model.inverse(1, q2, qd2, qdd2, out=aliased)
    frozen = dict(first, grf=first["grf"].copy())
    frozen["grf"].flags.writeable = False
    with pytest.raises(gaitgen.GaitgenError, match=r"`out\['grf'\]` cannot be written"):
        model.inverse(1, q2, qd2, qdd2, out=frozen)


def test_the_inputs_are_left_alone():
    model = gaitgen.Model.default()
    q, qd, qdd, sta = random_states(model, 5)
    copies = [a.copy() for a in (q, qd, qdd, sta)]
    model.inverse("right_double_stance", q, qd, qdd, sta=sta)
    for a, b in zip((q, qd, qdd, sta), copies):
        np.testing.assert_array_equal(a, b)


def bad_cases():
    n = 31
    good = np.zeros((4, n))
    nan = good.copy()
    nan[2, 17] = np.nan
    big = good.copy()
    big[1, 0] = 2e6
    wide = np.zeros((n, 8)).T  # (8, 31) but not C-contiguous
    return [
        ("list", dict(q=good.tolist()), TypeError, "`q` must be a NumPy float64 array of shape (N, 31) or (31,), not list"),
        ("float32", dict(q=good.astype(np.float32)), TypeError, "`q` has dtype float32"),
        ("int", dict(qd=good.astype(int)), TypeError, "`qd` has dtype int64"),
        ("shape", dict(q=np.zeros((4, 24))), gaitgen.GaitgenError, "`q` has shape (4, 24); the model needs (N, 31) or (31,)"),
        ("3-d", dict(qdd=np.zeros((2, 2, 31))), gaitgen.GaitgenError, "`qdd` has shape (2, 2, 31)"),
        ("nan", dict(q=nan), gaitgen.GaitgenError, "`q[2, 17]` (right_ankle_x) is NaN; every input must be finite"),
        ("bound", dict(q=big), gaitgen.GaitgenError, "`q[1, 0]` (rollover) is 2000000; give |q| <= 1e6 rad"),
        ("strided", dict(q=wide, qd=np.zeros((8, n)), qdd=np.zeros((8, n))), gaitgen.GaitgenError, "`q` is not C-contiguous"),
        ("rows", dict(qd=np.zeros((3, n))), gaitgen.GaitgenError, "`qd` has 3 rows and `q` 4"),
        ("phase", dict(phase="flying"), gaitgen.GaitgenError, "no phase `flying`; the phases are: right_double_stance, right_single_stance"),
        ("index", dict(phase=7), gaitgen.GaitgenError, "phase 7: give a phase name or an index below 5"),
        ("sta missing", dict(phase="left_double_stance"), gaitgen.GaitgenError, "phase `left_double_stance` is a double stance: give `sta`"),
        ("sta range", dict(phase="left_double_stance", sta=1.5), gaitgen.GaitgenError, "`sta` is 1.5 (row 0); it must lie within [0, 1]"),
        ("sta rows", dict(phase="left_double_stance", sta=np.zeros(3)), gaitgen.GaitgenError, "`sta` has 3 values for 4 rows"),
        ("external", dict(external=np.zeros((4, 13, 3))), gaitgen.GaitgenError, "`external` has shape (4, 13, 3); the model needs (N, 13, 6) or (13, 6)"),
    ]


@pytest.mark.parametrize("case", bad_cases(), ids=lambda c: c[0])
def test_bad_arrays_give_clear_errors(case):
    _, change, kind, message = case
    model = gaitgen.Model.default()
    args = dict(phase="right_single_stance", q=np.zeros((4, 31)), qd=np.zeros((4, 31)), qdd=np.zeros((4, 31)))
    args.update(change)
    with pytest.raises(kind) as error:
        model.inverse(**args)
    assert message in str(error.value)
    assert isinstance(error.value, gaitgen.GaitgenError) == (kind is gaitgen.GaitgenError)


def test_a_bad_state_value_is_reported_as_if_checked_first():
    # On the generated code's path the states' values are checked a block of states at a
    # time as the solver reaches it: the error is still the first bad value of `q`, then of
    # `qd`, then of `qdd`, wherever it lies, and before what is wrong with later arguments.
    model = gaitgen.Model.default()
    dofs = model.dofs
    q, qd, qdd, _ = random_states(model, 100)
    late_q = q.copy()
    late_q[90, 4] = np.inf
    early_qd = qd.copy()
    early_qd[3, 1] = np.nan
    last_qdd = qdd.copy()
    last_qdd[99, 30] = 2e6
    wrong_out = model.inverse("right_single_stance", q[:7], qd[:7], qdd[:7])
    in_q = f"`q[90, 4]` ({dofs[4]}) is inf; every input must be finite"
    cases = [
        (dict(q=late_q), in_q),
        (dict(q=late_q, qd=early_qd, qdd=last_qdd), in_q),
        (dict(qd=early_qd, qdd=last_qdd), f"`qd[3, 1]` ({dofs[1]}) is NaN; every input must be finite"),
        (dict(qdd=last_qdd), f"`qdd[99, 30]` ({dofs[30]}) is 2000000; give |qdd| <= 1e6 rad/s^2"),
        (dict(q=late_q, qd=np.zeros((99, 31))), in_q),
        (dict(q=late_q, qdd=np.zeros((100, 30))), in_q),
        (dict(q=late_q, sta=np.zeros(3)), in_q),
        (dict(q=late_q, external=np.zeros((100, 13, 3))), in_q),
        (dict(q=late_q, out=wrong_out), in_q),
        (dict(q=late_q[90]), f"`q[4]` ({dofs[4]}) is inf; every input must be finite"),
    ]
    for change, message in cases:
        args = dict(phase="right_single_stance", q=q, qd=qd, qdd=qdd)
        args.update(change)
        if args["q"].ndim == 1:
            args.update(qd=qd[90], qdd=qdd[90])
        with pytest.raises(gaitgen.GaitgenError) as error:
            model.inverse(**args)
        assert message in str(error.value), (sorted(change), str(error.value))


def test_the_gil_is_released_while_it_runs():
    # A long call (the interpreted reference over many states) in a thread, while this
    # thread counts in a Python loop. Holding the GIL, the call would stop the loop for its
    # whole length (the loop could run only until the call takes the GIL, one switch interval
    # of 5 ms); released, the loop runs all along, at its own rate.
    model = gaitgen.Model.from_toml(_renamed_default(), "renamed.toml")
    assert not model.generated
    # As many states as make a call of about half a second (a debug build is slower).
    q, qd, qdd, _ = random_states(model, 500)
    started = time.perf_counter()
    model.inverse(1, q, qd, qdd)
    rows = max(500, int(500 * 0.5 / (time.perf_counter() - started)))
    q, qd, qdd, _ = random_states(model, rows)
    started = time.perf_counter()
    model.inverse(1, q, qd, qdd)
    length = time.perf_counter() - started
    ticks, started = 0, time.perf_counter()
    while time.perf_counter() - started < 0.2:
        ticks += 1
    rate = ticks / (time.perf_counter() - started)

    ticks, done = 0, threading.Event()

    def work():
        model.inverse(1, q, qd, qdd)
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    while not done.is_set():
        time.perf_counter()
        ticks += 1
    thread.join()
    assert length > 0.05, "the call is too short to tell"
    # A quarter of the free rate over the call, against one switch interval's worth held.
    assert ticks > 0.25 * rate * length > 5 * rate * 0.005, (ticks, rate, length)


def _renamed_default():
    """The default skeleton under another name: not the generated model, so the reference
    solver runs it."""
    from conftest import ROOT

    text = (ROOT / "generated-model/skeleton.toml").read_text()
    return text.replace('name = "salehi2017"', 'name = "salehi2017_renamed"', 1)

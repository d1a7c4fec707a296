"""The per-call overhead of the Python package: 10 000 states of right single stance through
`gaitgen.Model.default().inverse`, against the same states through the generated code from
Rust (`batch_10000/loads_many` of benches/batch.rs), measured in one run.

    python gaitgen-py/bench_overhead.py      # from the repository, with the wheel installed

Prints the medians and the ratios (target: Python within 10 % of Rust).
"""

import json
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import gaitgen

ROOT = pathlib.Path(__file__).resolve().parents[1]
BATCH = 10_000


def states():
    """Row i is the bench's `state(0.37 + 1e-4 i)`, over the default model's DOFs."""
    seed = 0.37 + 1e-4 * np.arange(BATCH)[:, None]
    k = np.arange(len(gaitgen.Model.default().dofs))[None, :]
    wave = lambda shift, a: np.ascontiguousarray(a * np.sin((k + shift + 1.0) * seed))
    return wave(0, 0.6), wave(7, 3.0), wave(13, 20.0)


def rust_median() -> float:
    subprocess.run(
        ["cargo", "bench", "--locked", "--bench", "batch"],
        cwd=ROOT,
        check=True,
        stdout=subprocess.DEVNULL,
    )
    meta = subprocess.run(
        ["cargo", "metadata", "-q", "--format-version", "1", "--no-deps"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    target = pathlib.Path(json.loads(meta.stdout)["target_directory"])
    estimates = target / "criterion/batch_10000/loads_many/new/estimates.json"
    return json.loads(estimates.read_text())["median"]["point_estimate"] * 1e-9


def python_median(reuse: bool, runs: int = 100, warm_up: float = 3.0) -> float:
    """The median time of one call: with new output arrays each time, or writing into the
    arrays of the call before (`out=`, as the Rust side reuses its buffer). Calls for
    `warm_up` seconds first, as criterion warms the Rust side up for 3 s: on the shared
    machine a fresh process's first seconds run up to twice as slow."""
    model = gaitgen.Model.default()
    q, qd, qdd = states()
    out = model.inverse("right_single_stance", q, qd, qdd)
    until = time.perf_counter() + warm_up
    while time.perf_counter() < until:
        model.inverse("right_single_stance", q, qd, qdd, out=out if reuse else None)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        model.inverse("right_single_stance", q, qd, qdd, out=out if reuse else None)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(rounds: int = 3) -> int:
    # Rounds of Rust then Python, one after the other: a shared machine's speed drifts
    # between minutes, so each ratio compares neighbours, and the median ratio is reported.
    per = lambda t: f"{t * 1e3:.3f} ms ({t / BATCH * 1e9:.0f} ns/state)"
    print("10 000 states, right single stance, generated code (f64x4), medians:")
    ratios = ([], [])
    for r in range(rounds):
        rust = rust_median()
        reused = python_median(reuse=True)
        fresh = python_median(reuse=False)
        ratios[0].append(reused / rust)
        ratios[1].append(fresh / rust)
        print(f"round {r + 1}: Rust (criterion) {per(rust)}")
        print(f"  Python, out= the last call's arrays: {per(reused)}, ratio {reused / rust:.3f}")
        print(f"  Python, new output arrays:           {per(fresh)}, ratio {fresh / rust:.3f}")
    print(f"median ratio: out= {statistics.median(ratios[0]):.3f}, new arrays {statistics.median(ratios[1]):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The per-call overhead of the Python package: 10 000 states of right single stance through
`gaitgen.Model.default().inverse`, against the same states through the generated code from
Rust (`batch_10000/loads_many` of benches/batch.rs), measured in one run.

    python gaitgen-py/bench_overhead.py      # from the repository, with the wheel installed

Prints both medians and their ratio (target: Python within 10 % of Rust).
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
    """Row i is the bench's `state(0.37 + 1e-4 i)`."""
    seed = 0.37 + 1e-4 * np.arange(BATCH)[:, None]
    k = np.arange(25)[None, :]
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


def python_median(runs: int = 60) -> float:
    model = gaitgen.Model.default()
    q, qd, qdd = states()
    model.inverse("right_single_stance", q, qd, qdd)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        model.inverse("right_single_stance", q, qd, qdd)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    rust = rust_median()
    python = python_median()
    print(f"10 000 states, right single stance, generated code (f64x4):")
    print(f"  Rust   (criterion median): {rust * 1e3:.3f} ms ({rust / BATCH * 1e9:.0f} ns/state)")
    print(f"  Python (median of 60):     {python * 1e3:.3f} ms ({python / BATCH * 1e9:.0f} ns/state)")
    print(f"  Python / Rust: {python / rust:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""gaitgen from Python: models, inverse dynamics on NumPy arrays, gait cycles and their
gradients, measured trials and forward tracking, at the speed of the Rust code they run.

    import numpy as np
    import gaitgen

    model = gaitgen.Model.default()          # the seed paper's 25 DOFs + a floating pelvis, generated code
    q = np.zeros((1000, len(model.dofs)))
    out = model.inverse("right_single_stance", q, q, q)
    out["tau"].shape                         # (1000, 31)

Every function raises :class:`GaitgenError` (a ``ValueError``) with the message the
``gaitgen`` command gives for the same input, or ``TypeError`` for an argument of the wrong
type. Long calls release the GIL, so threads run them in parallel.
"""

import functools
import os

from ._native import Cycle, GaitgenError, Model, __version__, fit_cycle, id, track

__all__ = ["Cycle", "GaitgenError", "Model", "__version__", "fit_cycle", "id", "id_file", "track"]


@functools.lru_cache(maxsize=8)
def _model(spec: str, mass, height) -> Model:
    return Model.from_spec(spec, mass=mass, height=height)


def id_file(spec, coordinates, grf=None, *, mass=None, height=None, **options):
    """`gaitgen.id` on the model of a spec file, for distributed runs: a plain function of
    paths and numbers that any worker can call (the package installed there), such as
    ``client.map(gaitgen.id_file, specs, trials, grfs, cutoff=6.0)`` with Dask. Each process
    loads a spec once and keeps it. Returns what `gaitgen.id` returns."""
    model = _model(os.fspath(spec), mass, height)
    return id(model, coordinates, grf=grf, **options)

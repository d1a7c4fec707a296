"""gaitgen from Python: models, inverse dynamics on NumPy arrays, gait cycles and their
gradients, and measured trials, at the speed of the Rust code they run.

    import numpy as np
    import gaitgen

    model = gaitgen.Model.default()          # the seed paper's 25-DOF model, generated code
    q = np.zeros((1000, len(model.dofs)))
    out = model.inverse("right_single_stance", q, q, q)
    out["tau"].shape                         # (1000, 25)

Every function raises :class:`GaitgenError` (a ``ValueError``) with the message the
``gaitgen`` command gives for the same input, or ``TypeError`` for an argument of the wrong
type. Long calls release the GIL, so threads run them in parallel.
"""

from ._native import Cycle, GaitgenError, Model, __version__, fit_cycle, id

__all__ = ["Cycle", "GaitgenError", "Model", "__version__", "fit_cycle", "id"]

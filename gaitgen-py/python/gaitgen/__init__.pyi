from os import PathLike
from typing import Any

from ._native import Cycle as Cycle
from ._native import GaitgenError as GaitgenError
from ._native import Model as Model
from ._native import Trial as Trial
from ._native import __version__ as __version__
from ._native import fit_cycle as fit_cycle
from ._native import id as id
from ._native import track as track

def id_file(
    spec: str | PathLike[str],
    coordinates: str | PathLike[str],
    grf: str | PathLike[str] | None = None,
    *,
    mass: float | None = None,
    height: float | None = None,
    **options: Any,
) -> Trial: ...

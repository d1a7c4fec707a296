"""Type stubs of gaitgen's native module (gaitgen-py/src)."""

from os import PathLike
from collections.abc import Sequence
from typing import Any, TypedDict

import numpy as np
from numpy.typing import NDArray

__version__: str

Array = NDArray[np.float64]

class GaitgenError(ValueError):
    """An input gaitgen refuses; the message says what and where."""

class Loads(TypedDict):
    tau: Array
    """(N, DOFs) generalised forces."""
    joint_force: Array
    """(N, joints, 3): the parent's force on the segment at its origin, in its frame."""
    joint_moment: Array
    """(N, joints, 3)."""
    grf: Array
    """(N, feet, 3) ground reaction force, ground frame."""
    grm: Array
    """(N, feet, 3) ground reaction moment about the ground origin."""
    cop: Array
    """(N, feet, 2) centre of pressure (zero for an unloaded foot)."""
    free_moment: Array
    """(N, feet) vertical moment about the centre of pressure."""

class Transition(TypedDict):
    time: float
    fraction: float
    from_phase: int
    to_phase: int
    step: Array
    orientation: Array
    velocity: Array
    angular_velocity: Array
    norms: Array

class CycleResults(Loads):
    time: Array
    phase: NDArray[np.int64]
    sta: Array
    q: Array
    qd: Array
    qdd: Array
    clearance: Array
    transitions: list[Transition]

class CycleGradient(TypedDict):
    names: list[str]
    """The cycle file's free coefficients: `right_hip_x.a0`, `ground.right_foot.b2`, ..."""
    gradient: Array

class Trial(TypedDict, total=False):
    time: Array
    tau: Array
    tau_columns: list[str]
    joint_force: Array
    joint_moment: Array
    joints: list[str]
    residuals: Array
    residual_columns: list[str]
    residual_rms: Array
    summary: str
    files: dict[str, str]

class Model:
    """A validated skeleton spec and the inverse dynamics of its phases."""

    @staticmethod
    def from_spec(
        path: str | PathLike[str], mass: float | None = None, height: float | None = None
    ) -> Model: ...
    @staticmethod
    def from_toml(
        text: str,
        origin: str = "<string>",
        mass: float | None = None,
        height: float | None = None,
    ) -> Model: ...
    @staticmethod
    def default() -> Model: ...
    def describe(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def dofs(self) -> list[str]: ...
    @property
    def phases(self) -> list[str]: ...
    @property
    def segments(self) -> list[str]: ...
    @property
    def joints(self) -> list[str]: ...
    @property
    def feet(self) -> list[str]: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def generated(self) -> bool: ...
    def inverse(
        self,
        phase: str | int,
        q: Array,
        qd: Array,
        qdd: Array,
        sta: float | Array | None = None,
        external: Array | None = None,
        out: Loads | None = None,
    ) -> Loads: ...
    def evaluate_cycle(self, cycle: Cycle | None = None, samples: int = 100) -> CycleResults: ...
    def cycle_gradient(
        self,
        cycle: Cycle | None = None,
        samples: int = 100,
        loads_bar: Array | None = None,
        q_bar: Array | None = None,
        qd_bar: Array | None = None,
        qdd_bar: Array | None = None,
    ) -> CycleGradient: ...

class Cycle:
    """A gait cycle: Fourier series per DOF and foot ground angle, period and events."""

    @staticmethod
    def from_file(path: str | PathLike[str]) -> Cycle: ...
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> Cycle: ...
    @staticmethod
    def default() -> Cycle: ...
    def to_toml(self) -> str: ...
    @property
    def period(self) -> float: ...
    @property
    def symmetric(self) -> bool: ...
    @property
    def dofs(self) -> list[str]: ...
    @property
    def coefficient_count(self) -> int: ...

def fit_cycle(
    model: Model,
    time: Array,
    columns: dict[str, Array],
    order: int = 5,
    symmetric: bool = False,
    period: float | None = None,
) -> tuple[Cycle, dict[str, Any]]: ...
def id(
    model: Model,
    coordinates: str | PathLike[str],
    grf: str | PathLike[str] | None = None,
    loads: str | PathLike[str] | None = None,
    coordinate_map: str | PathLike[str] | None = None,
    phase: str | None = None,
    cutoff: float | None = 6.0,
    start: float | None = None,
    end: float | None = None,
    frame: str | None = None,
    method: str = "measured",
) -> Trial: ...

class TrackErrors(TypedDict):
    translation: float
    angle: float
    force: float
    moment: float
    torque: float

class TrackRun(TypedDict, total=False):
    time: Array
    q: Array
    qd: Array
    q_ref: Array
    tau: Array
    tau_ref: Array
    external: Array
    device: Array
    errors: TrackErrors
    failure: str | None
    dofs: list[str]
    note: str | None
    # With a device's springs only.
    springs: list[str]
    interaction: Array

def track(
    model: Model | None = None,
    reference: Cycle | str | PathLike[str] | None = None,
    controller: str = "ctc",
    cp: float = 1e3,
    kp: float = 350.0,
    kd: float = 1.0,
    step: float = 1e-3,
    method: str = "trapezoidal",
    duration: float | None = None,
    samples: int = 100,
    cutoff: float | None = 6.0,
    actuation: str = "full",
    outputs: Sequence[str] | str | None = None,
    weights: Sequence[float] | str | None = None,
    perturbation: tuple[float, float, float] | None = None,
    reactions: str | None = None,
    grf: str | PathLike[str] | None = None,
    loads: str | PathLike[str] | None = None,
    contact: str | None = None,
    sole: Sequence[float] | None = None,
    given_spheres: bool = False,
    fit_swarm: tuple[int, int] | None = None,
    reaction_gain: float | None = None,
    reaction_weights: tuple[float, float, float] | None = None,
    orthosis: str | PathLike[str] | None = None,
) -> TrackRun: ...

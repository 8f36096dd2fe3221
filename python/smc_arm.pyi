"""smc_arm: robust tracking control of robot manipulators (Rust, with NumPy in and out).

Every array is float64, SI units, radians (metres for prismatic joints); vectors have one entry
per joint, matrices are joints x joints, recorded series are samples x joints.
"""

from os import PathLike
from typing import Any, Mapping, Protocol, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

class Error(ValueError):
    """An error of smc_arm: the file, key, value and what was expected."""

class Model:
    """A manipulator's rigid-body model."""

    @staticmethod
    def from_urdf(
        path: str | PathLike[str],
        lock: Mapping[str, float] | None = None,
        balance_inertia: bool = False,
        density: float | None = None,
        mass: float | None = None,
    ) -> Model: ...
    @staticmethod
    def crs_a465() -> Model: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def mimic_joints(self) -> list[tuple[str, str, float, float]]:
        """(name, follows, multiplier, offset) of every joint with a URDF <mimic>."""
    @property
    def damping(self) -> Vector: ...
    @property
    def effort(self) -> Vector: ...
    def mass_matrix(self, q: ArrayLike) -> Matrix:
        """H(q)."""
    def rnea(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> Vector:
        """H(q) ddq + C(q, dq) dq + g(q)."""
    def gravity(self, q: ArrayLike) -> Vector:
        """g(q)."""
    def bias(self, q: ArrayLike, dq: ArrayLike) -> Vector:
        """C(q, dq) dq + g(q)."""
    def coriolis(self, q: ArrayLike, dq: ArrayLike) -> Matrix:
        """C(q, dq) from the Christoffel symbols of H."""
    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> Vector:
        """ddq solving H ddq + C dq + D dq + g = tau."""

class PythonController(Protocol):
    """What `Scenario.run` accepts as a controller written in Python."""

    name: str
    def compute(
        self,
        t: float,
        q: Vector,
        dq: Vector,
        q_ref: Vector,
        dq_ref: Vector,
        ddq_ref: Vector,
    ) -> ArrayLike: ...

class Run:
    """One controller's run."""

    @property
    def controller(self) -> str: ...
    @property
    def status(self) -> str:
        """"complete", "diverged" or "interrupted"."""
    @property
    def reason(self) -> str | None: ...
    @property
    def t(self) -> Vector: ...
    @property
    def q(self) -> Matrix: ...
    @property
    def dq(self) -> Matrix: ...
    @property
    def q_ref(self) -> Matrix: ...
    @property
    def dq_ref(self) -> Matrix: ...
    @property
    def e(self) -> Matrix: ...
    @property
    def tau(self) -> Matrix: ...
    @property
    def tau_p(self) -> Matrix: ...
    @property
    def s(self) -> Matrix: ...
    @property
    def tau_band(self) -> dict[str, Matrix]:
        """min, max and mean of the torque over the control samples each recorded one stands for."""
    @property
    def s_band(self) -> dict[str, Matrix]:
        """min, max and mean of s between recorded samples, as tau_band."""
    @property
    def e_band(self) -> dict[str, Matrix]:
        """min, max and mean of e between recorded samples, as tau_band."""
    @property
    def metrics(self) -> dict[str, Any]:
        """The keys of `paper_table --json`: rmse_deg, max_abs_e_after_deg, rms_tau, ..."""
    @property
    def wall_s(self) -> float: ...

class Scenario:
    """A study: model, reference, perturbation, initial state, settings, controllers."""

    @staticmethod
    def load(path: str | PathLike[str]) -> Scenario: ...
    @staticmethod
    def paper() -> Scenario: ...
    @staticmethod
    def starter(
        urdf: str | PathLike[str],
        lock: Mapping[str, float] | None = None,
        control_rate: float = 2000.0,
        duration: float = 6.0,
    ) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def controllers(self) -> list[str]: ...
    @property
    def model(self) -> Model: ...
    duration: float
    control_rate: float
    def run(
        self,
        plant: str = "analytic",
        controllers: Sequence[str | Mapping[str, Any] | PythonController] | None = None,
    ) -> list[Run]: ...

def laws() -> list[str]:
    """The registered laws' names."""

def sweep(
    path: str | PathLike[str],
    out: str | PathLike[str] | None = None,
    threads: int | None = None,
) -> Any:
    """A sweep's rows as a pyarrow.Table."""

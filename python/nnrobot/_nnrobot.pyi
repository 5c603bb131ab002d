"""Type stubs of the native module ``nnrobot._nnrobot`` (Rust, PyO3)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Vector = Union[npt.NDArray[np.floating[Any]], npt.NDArray[np.integer[Any]], Sequence[float]]
"""A 1-D array-like of real numbers (float64 is read in place; others are converted)."""

_ScenarioArg = Union[str, "os.PathLike[str]", "Scenario"]
"""A built-in scenario name, a scenario TOML file, or a Scenario."""

_Set = Optional[Mapping[str, Any]]
"""``{dotted.path: value}`` overrides, as ``sim run --set path=value``."""

class ScenarioError(ValueError):
    """A scenario, a study, a ``set`` override or a run's options were refused."""

class ModelError(ValueError):
    """A robot model was refused, or its inverse kinematics refused a point."""

def scenarios() -> List[str]:
    """The names of the built-in scenarios, ``paper`` first."""

def controllers() -> List[str]:
    """The names the ``controller`` argument takes."""

def show(
    scenario: _ScenarioArg,
    *,
    controller: Optional[str] = None,
    duration: Optional[float] = None,
    set: _Set = None,
) -> str:
    """The scenario as resolved TOML (``sim show``), validated."""

def run_raw(
    scenario: _ScenarioArg,
    *,
    controller: Optional[str] = None,
    duration: Optional[float] = None,
    set: _Set = None,
    out: Optional[str] = None,
    allow_large: bool = False,
) -> Dict[str, Any]:
    """The native half of ``nnrobot.run``: a dict of the run's arrays and texts."""

def sweep(
    file: Union[str, "os.PathLike[str]"],
    *,
    cases: Optional[int] = None,
    shard: Union[str, Tuple[int, int], None] = None,
    jobs: Optional[int] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
) -> Dict[str, np.ndarray]:
    """Run a Monte Carlo study; one array per column of its ``cases.csv``."""

class Scenario:
    """A scenario resolved and validated, with its edits applied."""

    def __init__(
        self,
        scenario: _ScenarioArg,
        *,
        controller: Optional[str] = None,
        duration: Optional[float] = None,
        set: _Set = None,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def toml(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def axis_names(self) -> List[str]: ...
    @property
    def controller_names(self) -> List[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def q0(self) -> npt.NDArray[np.float64]: ...
    @property
    def qd0(self) -> npt.NDArray[np.float64]: ...
    @property
    def ts(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def log_every(self) -> int: ...
    @property
    def window_start_k(self) -> int: ...
    @property
    def substeps(self) -> int: ...
    @property
    def integrator(self) -> str: ...
    @property
    def runner(self) -> str: ...
    @property
    def divergence_limit(self) -> float: ...
    @property
    def torque_limit(self) -> Optional[npt.NDArray[np.float64]]: ...
    def controller(self) -> "Controller":
        """A fresh controller of this scenario."""
    def reference(self) -> "Reference":
        """This scenario's reference."""
    def robot(self) -> "Robot":
        """The plant's robot at the start of the run."""

class Controller:
    """A scenario's controller, stepped one sample at a time as the sampled loop steps it."""

    @staticmethod
    def from_scenario(
        scenario: _ScenarioArg,
        *,
        controller: Optional[str] = None,
        duration: Optional[float] = None,
        set: _Set = None,
    ) -> "Controller": ...
    @property
    def dof(self) -> int: ...
    @property
    def ts(self) -> float: ...
    @property
    def state_len(self) -> int: ...
    @property
    def names(self) -> List[str]: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    def reset(self) -> None: ...
    def step(
        self,
        t: float,
        q: _Vector,
        qd: _Vector,
        q_d: _Vector,
        qd_d: _Vector,
        qdd_d: _Vector,
    ) -> npt.NDArray[np.float64]:
        """The torque u_k of one sample, then the adaptive update over ts."""
    def set_state(self, state: _Vector) -> None: ...
    def summary(self) -> List[Dict[str, Any]]:
        """``[{"name", "eps_hat", "weight_norm"}]`` per sub-controller."""

class Reference:
    """A scenario's reference: (q_d, qd_d, qdd_d, p_d) at time t."""

    @staticmethod
    def from_scenario(
        scenario: _ScenarioArg,
        *,
        controller: Optional[str] = None,
        duration: Optional[float] = None,
        set: _Set = None,
    ) -> "Reference": ...
    @property
    def dof(self) -> int: ...
    @property
    def task_dim(self) -> int: ...
    @property
    def axis_names(self) -> List[str]: ...
    def sample(
        self, t: float
    ) -> Tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
    ]: ...

class Robot:
    """A robot model: joints, dynamics and kinematics."""

    @staticmethod
    def cylindrical(
        *,
        m_r: float = 1.0,
        m_b: float = 2.0,
        l: float = 0.5,
        r_b: float = 0.1,
        g: float = 9.8,
        min_radius: float = 0.1,
        reach_max: float = 1.0,
    ) -> "Robot": ...
    @staticmethod
    def two_link(
        *,
        m1: float = 1.0,
        m2: float = 1.0,
        l1: float = 0.5,
        l2: float = 0.5,
        g: float = 9.8,
        mass_model: str = "uniform_rod",
        min_abs_sin_q2: float = 1e-3,
        elbow: str = "down",
    ) -> "Robot": ...
    @staticmethod
    def from_urdf(
        path: Union[str, "os.PathLike[str]"], tool: Optional[str] = None, *, g: Optional[float] = None
    ) -> "Robot": ...
    @staticmethod
    def from_urdf_string(xml: str, tool: Optional[str] = None, *, g: Optional[float] = None) -> "Robot": ...
    @staticmethod
    def bundled(name: str, tool: Optional[str] = None, *, g: Optional[float] = None) -> "Robot": ...
    @staticmethod
    def bundled_names() -> List[str]: ...
    @staticmethod
    def from_scenario(
        scenario: _ScenarioArg,
        *,
        controller: Optional[str] = None,
        duration: Optional[float] = None,
        set: _Set = None,
    ) -> "Robot": ...
    @property
    def description(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def task_dim(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def joint_kinds(self) -> List[str]: ...
    @property
    def axis_names(self) -> List[str]: ...
    def mass_matrix(self, q: _Vector) -> npt.NDArray[np.float64]: ...
    def coriolis_matrix(self, q: _Vector, qd: _Vector) -> npt.NDArray[np.float64]: ...
    def h(self, q: _Vector, qd: _Vector) -> npt.NDArray[np.float64]: ...
    def gravity(self, q: _Vector) -> npt.NDArray[np.float64]: ...
    def inverse_dynamics(self, q: _Vector, qd: _Vector, qdd: _Vector) -> npt.NDArray[np.float64]: ...
    def forward_dynamics(self, q: _Vector, qd: _Vector, u: _Vector) -> npt.NDArray[np.float64]: ...
    def kinetic_energy(self, q: _Vector, qd: _Vector) -> float: ...
    def potential_energy(self, q: _Vector) -> float: ...
    def mass_bounds(self) -> Tuple[float, float]: ...
    def fk(self, q: _Vector) -> npt.NDArray[np.float64]: ...
    def jacobian(self, q: _Vector) -> npt.NDArray[np.float64]: ...
    def ik(self, p: _Vector, *, q_near: Optional[_Vector] = None) -> npt.NDArray[np.float64]: ...
    def ik_with_rates(
        self, p: _Vector, pd: _Vector, pdd: _Vector, *, q_near: Optional[_Vector] = None
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

"""Neural-network adaptive control of robot manipulators, from Python.

The ``nnrobot`` simulator (a Rust workspace) as a Python package:

- :func:`scenarios`, :func:`controllers`, :func:`show`: the built-in
  scenarios, the controller names, a scenario as resolved TOML (``sim show``);
- :func:`run`: one run (``sim run``), its status, its metrics (the content of
  ``summary.json``) and its logged samples as NumPy arrays (:class:`Run`),
  optionally with the CLI's output folder;
- :class:`Scenario`, :class:`Controller`, :class:`Reference`,
  :class:`Robot`: a validated scenario, its controller stepped one sample at
  a time exactly as the simulator steps it, its reference, and the robot
  models (dynamics, kinematics), to write a loop in Python;
- :func:`sweep`: a Monte Carlo study (``sim sweep``) as the columns of its
  ``cases.csv``.

Refusals are :class:`ScenarioError` and :class:`ModelError` (both
``ValueError``), with the Rust message, which names the field, parameter,
link or joint. Vector arguments are 1-D arrays of the expected length:
float64 arrays are read in place (any strides), integer and float32 arrays,
lists and tuples are converted; another shape, a dtype that is not real
numbers (bool, complex, object, str) or a NaN is a ``ValueError`` naming
the argument and the expected shape.

Example::

    import nnrobot
    r = nnrobot.run("paper", duration=10.0)
    print(r.status, r.metrics["metrics"]["joint_rms"])
    r.plot()
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _nnrobot
from ._nnrobot import (
    Controller,
    ModelError,
    Reference,
    Robot,
    Scenario,
    ScenarioError,
    __version__,
    controllers,
    scenarios,
    show,
    sweep,
)

if TYPE_CHECKING:  # pragma: no cover
    import matplotlib.figure
    import pandas

__all__ = [
    "Controller",
    "ModelError",
    "Reference",
    "Robot",
    "Run",
    "Scenario",
    "ScenarioError",
    "__version__",
    "controllers",
    "run",
    "scenarios",
    "show",
    "sweep",
]

ScenarioLike = Union[str, "os.PathLike[str]", Scenario]
"""A built-in scenario name, a scenario TOML file, or a :class:`Scenario`."""


class Run:
    """The result of :func:`run`: how the run ended, its metrics and its
    logged samples.

    The arrays hold the rows of the CLI's ``timeseries.csv``: every
    ``sim.log_every``-th sample (``k % log_every == 0``) and the last one,
    whose values are all finite (so after a divergence, the rows up to it).
    All are float64; ``N`` is the number of rows.

    Attributes:
        status: ``"completed"``, ``"diverged"`` or ``"interrupted"``.
        metrics: the content of the CLI's ``summary.json`` for this run (a
            dict: ``scenario``, ``description``, ``crate_version``,
            ``status``, ``diverged``, ``wall_time_s``, the name lists,
            ``timeseries_rows``, ``files``, and ``metrics`` with every
            metric); ``files`` is empty for a run without ``out``.
        name: the scenario's name.
        out: the output folder written, or None.
        t: the sample times ``t_k = k Ts`` (s), shape ``(N,)``.
        q, qd: the joint positions and velocities, ``(N, dof)``.
        q_d, qd_d: the reference positions and velocities, ``(N, dof)``.
        u: the torque held over each sample, ``(N, dof)``.
        p, p_d: the task-space position and the desired one, ``(N, task_dim)``.
        eps_hat, weight_norm: each adaptive sub-controller's sliding gain
            estimate and ``|Theta_hat|_F`` that produced ``u`` (before the
            update), ``(N, n_subcontrollers)``.
        joint_names, axis_names, controller_names: the names that index the
            columns of the arrays above (and the metrics' vectors).
    """

    status: str
    metrics: Dict[str, Any]
    name: str
    out: Optional[Path]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    u: np.ndarray
    p: np.ndarray
    p_d: np.ndarray
    eps_hat: np.ndarray
    weight_norm: np.ndarray
    joint_names: List[str]
    axis_names: List[str]
    controller_names: List[str]

    def __init__(self, raw: Mapping[str, Any]) -> None:
        """Wrap the dict that the native ``run_raw`` returns."""
        self.status = raw["status"]
        self.metrics = json.loads(raw["summary_json"])
        self.name = self.metrics["scenario"]
        self.out = None if raw["out"] is None else Path(raw["out"])
        for key in ("t", "q", "qd", "q_d", "qd_d", "u", "p", "p_d", "eps_hat", "weight_norm"):
            setattr(self, key, raw[key])
        self.joint_names = list(raw["joint_names"])
        self.axis_names = list(raw["axis_names"])
        self.controller_names = list(raw["controller_names"])

    def __len__(self) -> int:
        """The number of logged rows ``N``."""
        return len(self.t)

    def __repr__(self) -> str:
        return (
            f"Run({self.name!r}: {self.status}, {len(self)} rows, "
            f"t_end = {self.metrics['metrics']['t_end']} s)"
        )

    def columns(self) -> Dict[str, np.ndarray]:
        """The columns of ``timeseries.csv``, by name and in its order:
        ``t``, ``q_<joint>``, ``qd_<joint>``, ``q_d_<joint>``,
        ``qd_d_<joint>``, ``<axis>``, ``<axis>_d``, ``e_<joint>``
        (``q - q_d``), ``e_p_<axis>`` (``p - p_d``), ``u_<joint>``,
        ``eps_hat_<controller>``, ``theta_norm_<controller>``."""
        cols: Dict[str, np.ndarray] = {"t": self.t}

        def add(prefix: str, names: List[str], suffix: str, data: np.ndarray) -> None:
            for i, n in enumerate(names):
                cols[f"{prefix}{n}{suffix}"] = data[:, i]

        add("q_", self.joint_names, "", self.q)
        add("qd_", self.joint_names, "", self.qd)
        add("q_d_", self.joint_names, "", self.q_d)
        add("qd_d_", self.joint_names, "", self.qd_d)
        add("", self.axis_names, "", self.p)
        add("", self.axis_names, "_d", self.p_d)
        add("e_", self.joint_names, "", self.q - self.q_d)
        add("e_p_", self.axis_names, "", self.p - self.p_d)
        add("u_", self.joint_names, "", self.u)
        add("eps_hat_", self.controller_names, "", self.eps_hat)
        add("theta_norm_", self.controller_names, "", self.weight_norm)
        return cols

    def to_pandas(self) -> "pandas.DataFrame":
        """The logged rows as a pandas DataFrame with the columns of
        ``timeseries.csv`` (see :meth:`columns`). Raises ImportError when
        pandas is not installed."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError(
                "Run.to_pandas() needs pandas, which is not installed: "
                "pip install pandas (or pip install 'nnrobot[pandas]')"
            ) from e
        return pd.DataFrame(self.columns())

    def plot(self) -> "matplotlib.figure.Figure":
        """A figure of the run (matplotlib): the joint positions against the
        reference, the task-space path against the desired one, the
        torques, and the adaptation (``eps_hat`` and ``|Theta_hat|_F``).
        Returns the figure (``fig.savefig(...)`` to write it). Raises
        ImportError when matplotlib is not installed."""
        try:
            import matplotlib.pyplot as plt
        except ImportError as e:
            raise ImportError(
                "Run.plot() needs matplotlib, which is not installed: "
                "pip install matplotlib (or pip install 'nnrobot[plot]')"
            ) from e
        fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
        ax = axes[0][0]
        for i, n in enumerate(self.joint_names):
            (line,) = ax.plot(self.t, self.q[:, i], label=n)
            ax.plot(self.t, self.q_d[:, i], "--", color=line.get_color(), linewidth=0.8)
        ax.set(title="joints (dashed: reference)", xlabel="t (s)")
        ax.legend(loc="best", fontsize="small")
        ax = axes[0][1]
        if self.p.shape[1] >= 2:
            ax.plot(self.p[:, 0], self.p[:, 1], label="actual")
            ax.plot(self.p_d[:, 0], self.p_d[:, 1], "--", label="desired")
            ax.set(
                title="task-space path",
                xlabel=f"{self.axis_names[0]} (m)",
                ylabel=f"{self.axis_names[1]} (m)",
            )
            ax.set_aspect("equal", adjustable="datalim")
            ax.legend(loc="best", fontsize="small")
        else:
            ax.set_axis_off()
        ax = axes[1][0]
        for i, n in enumerate(self.joint_names):
            ax.plot(self.t, self.u[:, i], label=f"u_{n}")
        ax.set(title="torques", xlabel="t (s)")
        ax.legend(loc="best", fontsize="small")
        ax = axes[1][1]
        if self.controller_names:
            for i, n in enumerate(self.controller_names):
                ax.plot(self.t, self.eps_hat[:, i], label=f"eps_hat {n}")
                ax.plot(self.t, self.weight_norm[:, i], "--", label=f"|Theta|_F {n}")
            ax.set(title="adaptation", xlabel="t (s)")
            ax.legend(loc="best", fontsize="small")
        else:
            ax.set_axis_off()
        fig.suptitle(f"{self.name}: {self.status}")
        return fig


def run(
    scenario: ScenarioLike,
    *,
    controller: Optional[str] = None,
    duration: Optional[float] = None,
    set: Optional[Mapping[str, Any]] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    allow_large: bool = False,
) -> Run:
    """Run a scenario, as ``sim run`` does, and return its :class:`Run`.

    Args:
        scenario: a built-in name (:func:`scenarios`), a scenario TOML file,
            or a :class:`Scenario`.
        controller: replace the controller by a named one
            (:func:`controllers`: ``nn``, ``nn-plain``, ``pd``, ``pd-smc``,
            ``pd-g``, ``ct``, ``ct-mass20``).
        duration: replace the run length (s); a whole number of samples.
        set: ``{dotted.path: value}`` overrides, as ``--set path=value``
            (``{"sim.ts": 5e-5, "controller.nn1.k[0]": 50}``), applied in
            order after ``controller`` and ``duration``; values are written
            as TOML literals (bool, int, float, str, lists of them).
        out: also write the CLI's output folder there (``timeseries.csv``,
            ``summary.json``, ``scenario.toml``, the figures,
            ``index.html``), from the same run as the arrays.
        allow_large: with ``out``, run even above the CLI's limits (10^10
            samples, 10 GB of output). Without ``out`` a run whose logged
            samples would take more than 8 GiB of memory is refused.

    The loop runs with the GIL released. Ctrl-C stops it at the next sample:
    the run then ends with ``status == "interrupted"`` and holds (and has
    written) everything up to there (a Ctrl-C that comes once the last
    sample has run is raised as KeyboardInterrupt).

    Raises:
        ScenarioError: the scenario, an edit or an option is refused (the
            message names the field).
        ModelError: the robot model or its kinematics refuse the scenario.
        OSError: the output folder cannot be written.
    """
    raw = _nnrobot.run_raw(
        scenario,
        controller=controller,
        duration=duration,
        set=set,
        out=None if out is None else os.fspath(out),
        allow_large=allow_large,
    )
    return Run(raw)

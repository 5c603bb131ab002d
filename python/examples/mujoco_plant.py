"""The project's controller driving a MuJoCo model, beside ``nnrobot.run``.

The paper's controller (``nnrobot.Controller`` of the scenario ``paper``)
drives ``python/models/cylindrical.xml`` for the scenario's 60 s: at each
sample ``k`` it reads MuJoCo's ``qpos`` and ``qvel``, takes the reference at
``t_k = k Ts``, computes the torque (and the adaptive update), holds it in
``ctrl`` over one ``mj_step`` (RK4, ``dt = Ts``: a zero-order hold), and
accumulates the project's metrics (``crates/sim/src/metrics.rs``), the tool
point from a MuJoCo site. It then prints them beside
``nnrobot.run(scenario).metrics``, which integrates robot-model's equations
with the project's own RK4: the two agree to round-off (``docs/mujoco.md``).

    python python/examples/mujoco_plant.py                 # the paper, 60 s
    python python/examples/mujoco_plant.py --duration 10
    python python/examples/mujoco_plant.py --scenario ur5e-joint --duration 10

Needs ``nnrobot`` (``pip install ./python``), ``mujoco`` and ``numpy``.
Importable: ``simulate`` runs any supported scenario and returns its metrics,
``compare`` the table of both.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

try:
    import tomllib  # Python >= 3.11
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mujoco_models  # noqa: E402

import nnrobot  # noqa: E402

#: The per-joint, per-axis and per-sub-controller metrics of ``summary.json``
#: that a MuJoCo run computes, in its order.
METRICS = (
    "joint_rms",
    "joint_max_abs",
    "joint_rms_window",
    "joint_max_abs_window",
    "task_rms",
    "task_max_abs",
    "task_rms_window",
    "task_max_abs_window",
    "max_abs_u",
    "effort",
    "chattering",
    "chattering_window",
    "eps_hat_final",
    "weight_norm_final",
    "q_final",
    "qd_final",
)


def mujoco_robot(scenario: nnrobot.Scenario, *, check_states: int = 20) -> mujoco_models.MjRobot:
    """The MuJoCo model of ``scenario``'s plant, or ValueError saying why there is none.

    The plant must be a bare robot (no friction, disturbance, payload, mass
    scale, torque limit or measurement noise), the loop the sampled one with
    RK4, and the robot one of the models here, which is checked on its
    dynamics: MuJoCo's gravity is set to the scenario's ``g``, then at
    ``check_states`` seeded states MuJoCo's M and bias force must be the
    scenario robot's (``Scenario.robot()``) to 1e-12 relative, so a scenario
    that changes a mass or a length is refused.
    """
    doc = tomllib.loads(scenario.toml)
    robot = doc.get("robot", {})
    if doc.get("plant") or doc.get("noise"):
        raise ValueError(
            f"{scenario.name}: the MuJoCo models have no plant effects or noise "
            f"(plant = {doc.get('plant')}, noise = {doc.get('noise')})"
        )
    sim = doc.get("sim", {})
    if sim.get("runner", "sampled") != "sampled" or sim.get("integrator", "rk4") != "rk4":
        raise ValueError(f"{scenario.name}: only the sampled loop with RK4 is MuJoCo's mj_step")
    if robot.get("kind") == "cylindrical":
        r = mujoco_models.load_cylindrical()
    elif robot.get("kind") == "urdf" and robot.get("model") == "ur5e" and robot.get("tool", "tool0") == "tool0":
        r = mujoco_models.load_ur5e()
    else:
        raise ValueError(f"{scenario.name}: no MuJoCo model of the robot {robot}")
    if list(r.joints) != list(scenario.joint_names):
        raise ValueError(f"{scenario.name}: joints {scenario.joint_names}, model {r.joints}")
    if "g" in robot:  # gravity along -z, m/s^2: the scenario's, whatever the file says
        r.model.opt.gravity[:] = [0.0, 0.0, -float(robot["g"])]
    plant = scenario.robot()
    rng = np.random.default_rng(0)
    for _ in range(check_states):
        q = np.asarray(scenario.q0) + rng.uniform(-0.3, 0.3, r.dof)
        qd = rng.standard_normal(r.dof)
        mj = mujoco_models.evaluate(r, q, qd, np.zeros(r.dof), np.zeros(r.dof))
        bias = np.asarray(plant.h(q, qd)) + np.asarray(plant.gravity(q))
        for what, a, b in (("M", mj["M"], plant.mass_matrix(q)), ("h + G", mj["bias"], bias)):
            if mujoco_models.rel_diff(a, b) > 1e-12:
                raise ValueError(
                    f"{scenario.name}: no MuJoCo model of this robot ({what} differs by "
                    f"{mujoco_models.rel_diff(a, b):.1e} relative from {robot})"
                )
    # The plant's RK4 takes `substeps` steps of Ts / substeps per sample.
    r.model.opt.timestep = scenario.ts / scenario.substeps
    return r


def simulate(
    scenario="paper",
    *,
    controller: str | None = None,
    duration: float | None = None,
    robot: mujoco_models.MjRobot | None = None,
    progress: bool = False,
) -> dict:
    """``scenario``'s controller on its MuJoCo model for the scenario's run.

    Returns the metrics, named and shaped as ``nnrobot.run(...).metrics``
    (``METRICS``, plus ``samples``, ``n_samples``, ``ts``, ``t_end``,
    ``window_start_k``, ``window_samples`` and ``wall_time_s``, the loop's).
    """
    sc = nnrobot.Scenario(scenario, controller=controller, duration=duration)
    robot = robot or mujoco_robot(sc)
    ctrl = sc.controller()
    ref = sc.reference()
    m = robot.model
    d = mujoco.MjData(m)
    robot.set_state(d, sc.q0, sc.qd0)
    # Initial time 0, as in the project's loop (mj_step advances d.time; the
    # reference and the controller get t_k = k Ts, never an accumulated sum).
    d.time = 0.0
    ts, n, w0 = sc.ts, int(sc.n_samples), int(sc.window_start_k)
    substeps = int(sc.substeps)
    dof = robot.dof
    site = d.site(robot.tool).xpos  # a view: valid after mj_kinematics
    qa, da = robot.qpos_adr, robot.dof_adr
    task_dim = len(sc.axis_names)

    e = np.empty((n, dof))
    u_all = np.empty((n, dof))
    ep = np.empty((n, task_dim))
    step_ctrl, sample_ref = ctrl.step, ref.sample
    kinematics, step = mujoco.mj_kinematics, mujoco.mj_step
    report = max(n // 20, 1)
    nefc = 0  # the most constraint rows MuJoCo had (joint limits): must stay 0
    t0 = time.perf_counter()
    for k in range(n):
        t = k * ts
        q = d.qpos[qa]
        qd = d.qvel[da]
        q_d, qd_d, qdd_d, p_d = sample_ref(t)
        u = step_ctrl(t, q, qd, q_d, qd_d, qdd_d)
        # The tool point at t_k: after mj_step, MuJoCo's positions are those
        # of its last RK4 stage, so recompute them from qpos.
        kinematics(m, d)
        e[k] = q - q_d
        u_all[k] = u
        ep[k] = site - p_d
        d.ctrl[:] = u
        for _ in range(substeps):
            step(m, d)
        if d.nefc:
            nefc = max(nefc, d.nefc)
        if progress and k % report == 0:
            print(f"\r  {k * ts:7.2f} s", end="", file=sys.stderr, flush=True)
    wall = time.perf_counter() - t0
    if progress:
        print(f"\r  {n * ts:7.2f} s in {wall:.1f} s", file=sys.stderr)
    if nefc:
        raise RuntimeError(f"{sc.name}: MuJoCo's joint limits became active ({nefc} rows)")

    out = metrics(e, u_all, ep, ts, w0)
    summ = ctrl.summary()
    out.update(
        eps_hat_final=[s["eps_hat"] for s in summ],
        weight_norm_final=[s["weight_norm"] for s in summ],
        q_final=list(robot.q(d)),
        qd_final=list(robot.qd(d)),
        samples=n,
        n_samples=n,
        ts=ts,
        t_end=n * ts,
        window_start_k=w0,
        window_samples=n - w0,
        wall_time_s=wall,
    )
    return out


def metrics(e: np.ndarray, u: np.ndarray, ep: np.ndarray, ts: float, w0: int) -> dict:
    """``crates/sim/src/metrics.rs`` over the samples' joint errors ``e``
    (``N x dof``), torques ``u`` and task errors ``ep`` (``N x task_dim``),
    with the window ``k >= w0``."""
    n = len(e)
    du = np.abs(np.diff(u, axis=0))  # row j is |u_{j+1} - u_j|
    dw = du[max(w0, 1) - 1 :]  # the differences into samples k >= max(w0, 1)

    def rms(x):
        return np.sqrt(np.mean(x * x, axis=0)) if len(x) else np.zeros(x.shape[1])

    def amax(x):
        return np.max(np.abs(x), axis=0) if len(x) else np.zeros(x.shape[1])

    def mean(x):
        return np.mean(x, axis=0) if len(x) else np.zeros(x.shape[1])

    res = {
        "joint_rms": rms(e),
        "joint_max_abs": amax(e),
        "joint_rms_window": rms(e[w0:]),
        "joint_max_abs_window": amax(e[w0:]),
        "task_rms": rms(ep),
        "task_max_abs": amax(ep),
        "task_rms_window": rms(ep[w0:]),
        "task_max_abs_window": amax(ep[w0:]),
        "max_abs_u": amax(u),
        "effort": np.sum(u * u, axis=0) * ts,
        "chattering": mean(du) if n > 1 else np.zeros(u.shape[1]),
        "chattering_window": mean(dw),
    }
    return {k: [float(x) for x in v] for k, v in res.items()}


def rel_diff(a, b) -> float:
    """The largest ``|a_i - b_i| / |b_i|`` (``|a_i - b_i|`` where ``b_i = 0``)."""
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    if a.shape != b.shape:
        return float("inf")
    if a.size == 0:
        return 0.0
    den = np.where(b == 0.0, 1.0, np.abs(b))
    return float(np.max(np.abs(a - b) / den))


def project_metrics(scenario="paper", *, controller=None, duration=None) -> dict:
    """``nnrobot.run(...).metrics``: the project's own run (robot-model, its RK4)."""
    run = nnrobot.run(scenario, controller=controller, duration=duration)
    summary = run.metrics  # summary.json: {"status": ..., "metrics": {...}, ...}
    if summary.get("status") != "completed":
        raise RuntimeError(f"nnrobot.run({scenario!r}) did not complete: {summary.get('status')}")
    return dict(summary["metrics"])


def compare(mine: dict, theirs: dict) -> list:
    """Rows ``(name, mujoco, project, largest relative difference)`` of ``METRICS``."""
    return [(k, mine[k], theirs[k], rel_diff(mine[k], theirs[k])) for k in METRICS]


def print_table(rows, *, file=None) -> None:
    """``compare``'s rows, each metric's values from both runs under its difference."""
    file = file or sys.stdout

    def fmt(v):
        return "[" + ", ".join(f"{x:.10e}" for x in v) + "]"

    w = max(len(r[0]) for r in rows)
    for name, a, b, rd in rows:
        print(f"{name:<{w}}  rel. diff {rd:.2e}", file=file)
        print(f"{'':<{w}}    MuJoCo   {fmt(a)}", file=file)
        print(f"{'':<{w}}    nnrobot  {fmt(b)}", file=file)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description="The project's controller driving a MuJoCo model, its metrics beside nnrobot.run's."
    )
    p.add_argument("--scenario", default="paper", help="a built-in scenario (default: paper)")
    p.add_argument("--controller", default=None, help="a named controller instead of the scenario's")
    p.add_argument("--duration", type=float, default=None, help="run length, s (default: the scenario's)")
    p.add_argument("--tolerance", type=float, default=1e-9, help="largest relative difference accepted")
    args = p.parse_args(argv)

    print(f"MuJoCo {mujoco.__version__}, scenario {args.scenario}", file=sys.stderr)
    mine = simulate(args.scenario, controller=args.controller, duration=args.duration, progress=True)
    theirs = project_metrics(args.scenario, controller=args.controller, duration=args.duration)
    rows = compare(mine, theirs)
    print_table(rows)
    worst = max(r[3] for r in rows)
    print(
        f"\n{mine['n_samples']} samples, MuJoCo loop {mine['wall_time_s']:.1f} s; "
        f"largest relative difference {worst:.2e} (tolerance {args.tolerance:.0e})"
    )
    return 0 if worst <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())

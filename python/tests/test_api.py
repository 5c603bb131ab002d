"""The package's surface: every name of nnrobot.__all__ exists and has a
docstring; the type stubs (_nnrobot.pyi) name exactly the native module's
public functions, classes and their members; py.typed ships; scenarios()
and show() are `sim list` and `sim show` (with the same edits); `set`
values are written as TOML literals that read back exactly; a Scenario's
timing, initial state and names; a Controller's state, reset, set_state and
summary; Controller.step costs microseconds (a loose bound: the measured
figure is in the report, not asserted)."""

import ast
import inspect
import math
import timeit
import tomllib
from pathlib import Path

import numpy as np
import pytest

import nnrobot
from nnrobot import _nnrobot
from conftest import run_sim

PKG = Path(nnrobot.__file__).parent


def test_all_names_exist_and_are_documented():
    assert sorted(nnrobot.__all__) == sorted(set(nnrobot.__all__))
    for name in nnrobot.__all__:
        obj = getattr(nnrobot, name)
        if name != "__version__":
            assert inspect.getdoc(obj), name
    assert nnrobot.__version__ == _nnrobot.__version__


def test_every_public_member_is_documented():
    for cls in (nnrobot.Scenario, nnrobot.Controller, nnrobot.Reference, nnrobot.Robot, nnrobot.Run):
        for name, member in vars(cls).items():
            if name.startswith("_"):
                continue
            assert inspect.getdoc(member), f"{cls.__name__}.{name}"


def stub_names():
    tree = ast.parse((PKG / "_nnrobot.pyi").read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        elif isinstance(node, ast.Assign):
            top.update(t.id for t in node.targets if isinstance(t, ast.Name))
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")
            }
    return {n for n in top if not n.startswith("_") or n == "__version__"}, members


def test_stubs_match_the_native_module():
    top, members = stub_names()
    native = {n for n in dir(_nnrobot) if not n.startswith("_") or n == "__version__"}
    assert top == native
    for cls, names in members.items():
        actual = {n for n in dir(getattr(_nnrobot, cls)) if not n.startswith("_")}
        if issubclass(getattr(_nnrobot, cls), BaseException):
            actual -= set(dir(BaseException))
        assert names == actual, cls
    assert (PKG / "py.typed").is_file()


def test_scenarios_are_sim_list(sim_binary, tmp_path):
    listed = run_sim(sim_binary, "list", cwd=tmp_path).stdout.splitlines()
    assert nnrobot.scenarios() == [line.split()[0] for line in listed]
    assert nnrobot.scenarios()[0] == "paper"
    assert nnrobot.controllers() == ["nn", "nn-plain", "pd", "pd-smc", "pd-g", "ct", "ct-mass20"]


def test_show_is_sim_show(sim_binary, tmp_path):
    assert nnrobot.show("paper") == run_sim(sim_binary, "show", "paper", cwd=tmp_path).stdout
    edited = nnrobot.show("paper", duration=2.0, set={"sim.ts": 5e-5, "controller.nn1.k[0]": 50})
    cli = run_sim(
        sim_binary, "show", "paper", "--duration", "2",
        "--set", "sim.ts=5e-5", "--set", "controller.nn1.k[0]=50", cwd=tmp_path,
    ).stdout
    assert edited == cli
    pd = nnrobot.show("paper", controller="pd-smc")
    assert pd == run_sim(sim_binary, "show", "paper", "--controller", "pd-smc", cwd=tmp_path).stdout


def test_set_values_are_toml_literals():
    third = 1.0 / 3.0
    doc = tomllib.loads(
        nnrobot.show(
            "paper-friction",
            set={
                "plant.friction.viscous": [third, 0.1 + 0.2, 2],
                "plant.friction.coulomb": np.array([1e-300, 5e-324, 1e16]),
                "sim.log_every": np.int64(50),
                "sim.integrator": "euler",
                "sim.allow_unstable_sampling": True,
                "description": 'quotes " and \\ and \u00e9',
                "sim.window": np.float64(0.5),
            },
        )
    )
    f = doc["plant"]["friction"]
    assert f["viscous"] == [third, 0.1 + 0.2, 2.0]
    assert f["coulomb"] == [1e-300, 5e-324, 1e16]
    assert doc["sim"]["log_every"] == 50 and doc["sim"]["integrator"] == "euler"
    assert doc["sim"]["allow_unstable_sampling"] is True and doc["sim"]["window"] == 0.5
    assert doc["description"] == 'quotes " and \\ and \u00e9'


def test_scenario_attributes():
    s = nnrobot.Scenario("paper")
    assert (s.name, s.dof, s.n_samples, s.ts, s.duration) == ("paper", 3, 600_000, 1e-4, 60.0)
    assert (s.log_every, s.window_start_k, s.substeps) == (100, 500_000, 1)
    assert (s.integrator, s.runner, s.divergence_limit, s.torque_limit) == ("rk4", "sampled", 1e6, None)
    assert np.array_equal(s.q0, [0.3, 0.7, 0.1]) and np.array_equal(s.qd0, [0.0, 0.0, 0.0])
    assert s.joint_names == ["gamma", "psi", "z"] and s.axis_names == ["x", "y", "z"]
    assert s.controller_names == ["nn1", "nn2"]
    assert s.toml == nnrobot.show("paper") and s.description
    short = nnrobot.Scenario(s, duration=1.0)
    assert (short.n_samples, short.window_start_k) == (10_000, 0)
    sat = nnrobot.Scenario("paper-saturation")
    assert sat.torque_limit is not None and sat.torque_limit.shape == (3,)
    assert "paper" in repr(s)


def test_controller_state_reset_and_summary():
    c = nnrobot.Controller.from_scenario("paper")
    assert (c.dof, c.ts, c.state_len, c.names) == (3, 1e-4, 222, ["nn1", "nn2"])
    s0 = c.state
    assert s0.shape == (222,) and np.all(s0 == 0.0)
    ref = nnrobot.Reference.from_scenario("paper")
    assert (ref.dof, ref.task_dim, ref.axis_names) == (3, 3, ["x", "y", "z"])
    q_d, qd_d, qdd_d, p_d = ref.sample(0.0)
    q = np.array([0.3, 0.7, 0.1])
    u = c.step(0.0, q, np.zeros(3), q_d, qd_d, qdd_d)
    assert u.shape == (3,) and np.isfinite(u).all()
    s1 = c.state
    assert not np.array_equal(s1, s0)
    s1[:] = 7.0  # a copy: the controller's state is untouched
    assert not np.array_equal(c.state, s1)
    summary = c.summary()
    assert [d["name"] for d in summary] == ["nn1", "nn2"]
    assert all(set(d) == {"name", "eps_hat", "weight_norm"} for d in summary)
    saved = c.state
    c.reset()
    assert np.array_equal(c.state, s0)
    # The same sample from the same state gives the same torque.
    assert np.array_equal(c.step(0.0, q, np.zeros(3), q_d, qd_d, qdd_d), u)
    c.set_state(saved)
    assert np.array_equal(c.state, saved)
    # A model-based controller has no adaptive state.
    ct = nnrobot.Controller.from_scenario("paper", controller="ct")
    assert (ct.state_len, ct.summary(), ct.names) == (0, [], [])
    assert "Controller" in repr(c) and "Reference" in repr(ref)


def test_reference_of_a_joint_space_scenario_maps_q_d():
    ref = nnrobot.Reference.from_scenario("ur5e-joint")
    robot = nnrobot.Robot.from_scenario("ur5e-joint")
    q_d, _, _, p_d = ref.sample(0.3)
    assert np.array_equal(p_d, robot.fk(q_d))


def test_step_costs_microseconds():
    s = nnrobot.Scenario("paper")
    c = s.controller()
    q_d, qd_d, qdd_d, _ = s.reference().sample(0.0)
    q, qd = s.q0, s.qd0
    n = 20_000
    per_call = min(timeit.repeat(lambda: c.step(0.0, q, qd, q_d, qd_d, qdd_d), number=n, repeat=3)) / n
    print(f"\nController.step: {per_call * 1e6:.2f} us per call")
    # Loose (a loaded machine): the measured cost is about 1 us.
    assert per_call < 20e-6
    assert math.isfinite(per_call)

"""Every refusal is a Python exception that names what is wrong, never a
panic or a crash: an unknown scenario, controller or set path, refused
values (naming the field), set values that have no TOML literal, missing
files (scenario, URDF, study), refused robot parameters and points, and
vector arguments of the wrong shape, dtype or with NaN (naming the argument
and the expected shape); integer arrays and lists are accepted by
conversion, float64 arrays with any strides are read in place."""

import os

import numpy as np
import pytest

import nnrobot
from nnrobot import ModelError, ScenarioError


@pytest.fixture(scope="module")
def paper():
    return nnrobot.Scenario("paper")


@pytest.fixture()
def ctrl(paper):
    return paper.controller()


@pytest.fixture(scope="module")
def sample(paper):
    q_d, qd_d, qdd_d, _ = paper.reference().sample(0.0)
    return paper.q0, paper.qd0, q_d, qd_d, qdd_d


def test_the_exceptions_are_value_errors():
    assert issubclass(ScenarioError, ValueError) and issubclass(ModelError, ValueError)
    assert ScenarioError.__module__ == ModelError.__module__ == "nnrobot"


# --- scenarios, controllers, overrides --------------------------------------


def test_unknown_scenario():
    with pytest.raises(ScenarioError, match=r"unknown scenario `nope`.*known: paper"):
        nnrobot.run("nope")
    for f in (nnrobot.show, nnrobot.Scenario, nnrobot.Controller.from_scenario,
              nnrobot.Reference.from_scenario, nnrobot.Robot.from_scenario):
        with pytest.raises(ScenarioError, match="unknown scenario"):
            f("nope")


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read scenario file"):
        nnrobot.Scenario(tmp_path / "missing.toml")
    with pytest.raises(ScenarioError, match="cannot read scenario file"):
        nnrobot.run(str(tmp_path / "missing.toml"))


def test_invalid_scenario_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[sim]\nts = 'fast'\n")
    with pytest.raises(ScenarioError, match=r"(?s)invalid scenario TOML.*line 2.*ts = 'fast'"):
        nnrobot.run(f)
    f.write_text("[sim]\nbogus = 1\n")
    with pytest.raises(ScenarioError, match="bogus"):
        nnrobot.Scenario(f)


def test_scenario_of_the_wrong_type():
    with pytest.raises(TypeError, match="scenario: expected a built-in name or a path"):
        nnrobot.run(42)


def test_unknown_controller():
    with pytest.raises(ScenarioError, match=r"unknown controller `mpc`.*nn, nn-plain"):
        nnrobot.run("paper", controller="mpc")
    with pytest.raises(ScenarioError, match="unknown controller"):
        nnrobot.Controller.from_scenario("paper", controller="mpc")


def test_unknown_set_path():
    with pytest.raises(ScenarioError, match="tss"):
        nnrobot.run("paper", set={"sim.tss": 1e-4})
    with pytest.raises(ScenarioError, match="nn9"):
        nnrobot.show("paper", set={"controller.nn9.k[0]": 1.0})
    with pytest.raises(ScenarioError, match="index 7 is out of range"):
        nnrobot.show("paper", set={"controller.nn1.k[7]": 1.0})
    with pytest.raises(ScenarioError, match="is not a key"):
        nnrobot.show("paper", set={"sim..ts": 1.0})


@pytest.mark.parametrize(
    "set_, field",
    [
        ({"sim.ts": -1e-4}, "sim.ts"),
        ({"sim.ts": float("nan")}, "sim.ts"),
        ({"sim.ts": float("inf")}, "sim.ts"),
        ({"controller.nn1.k[0]": 0.0}, "controller.nn1.k[0]"),
        ({"robot.m_r": -1.0}, "robot.m_r"),
        ({"sim.duration": 1.00005}, "sim.duration"),
        ({"q0": [0.3, 0.7]}, "q0"),
        ({"sim.ts": "fast"}, "ts"),
        ({"sim.log_every": 0}, "sim.log_every"),
    ],
)
def test_refused_values_name_the_field(set_, field):
    with pytest.raises(ScenarioError, match=field.replace("[", r"\[").replace("]", r"\]")):
        nnrobot.Scenario("paper", set=set_)


def test_refused_duration_names_the_field():
    with pytest.raises(ScenarioError, match="sim.duration"):
        nnrobot.run("paper", duration=-1.0)
    with pytest.raises(ScenarioError, match="sim.duration"):
        nnrobot.run("paper", duration=0.00015)


@pytest.mark.parametrize(
    "set_, message",
    [
        ({"sim.ts": None}, r'set\["sim.ts"\]: cannot write a value of type NoneType'),
        ({"sim.ts": object()}, "cannot write a value of type object"),
        ({"sim.ts": 2**70}, "outside TOML's range"),
        ({"q0": [0.3, None, 0.1]}, r'set\["q0"\]\[1\]: cannot write a value of type NoneType'),
        ({1: 2.0}, "a key must be a dotted path"),
        ({"sim.ts=1": 2.0}, "contains `=`"),
    ],
)
def test_set_values_without_a_literal(set_, message):
    with pytest.raises(ScenarioError, match=message):
        nnrobot.show("paper", set=set_)


def test_set_must_be_a_dict():
    with pytest.raises(ScenarioError, match="set: expected a dict"):
        nnrobot.show("paper", set=["sim.ts=1e-4"])


# --- output folders, studies -------------------------------------------------


def test_an_output_folder_that_cannot_be_made(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(OSError, match="file"):
        nnrobot.run("paper", duration=0.01, out=blocker / "paper")


def test_a_run_above_the_limits_needs_allow_large(tmp_path):
    with pytest.raises(ScenarioError, match="above the limits.*allow_large=True"):
        nnrobot.run("paper", duration=2e6, out=tmp_path / "big")


def test_a_run_whose_arrays_would_not_fit_in_memory():
    with pytest.raises(ScenarioError, match="would take .* GB of memory"):
        nnrobot.run("paper", duration=1e8, set={"sim.log_every": 1})


def test_sweep_refusals(tmp_path, repo_root):
    study = repo_root / "crates" / "sim" / "scenarios" / "paper-sweep.toml"
    with pytest.raises(ScenarioError, match="cannot read study file"):
        nnrobot.sweep(tmp_path / "missing.toml")
    with pytest.raises(ScenarioError, match="shard"):
        nnrobot.sweep(study, shard="5/2")
    with pytest.raises(ScenarioError, match="shard"):
        nnrobot.sweep(study, shard="two")
    with pytest.raises(ScenarioError, match="shard"):
        nnrobot.sweep(study, shard=(0, 0))
    with pytest.raises(TypeError, match="shard"):
        nnrobot.sweep(study, shard=1.5)
    with pytest.raises(ValueError, match="jobs: must be at least 1"):
        nnrobot.sweep(study, jobs=0)
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nbase = "paper"\ncases = 2\nseed = 1\n[[vary]]\npath = "sim.tss"\ndist = "uniform"\nlo = 0\nhi = 1\n')
    with pytest.raises(ScenarioError, match="tss"):
        nnrobot.sweep(bad)


# --- robots ------------------------------------------------------------------


def test_urdf_file_that_does_not_exist(tmp_path):
    with pytest.raises(ModelError, match="cannot read URDF file.*missing.urdf"):
        nnrobot.Robot.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ModelError, match="cannot read URDF file"):
        nnrobot.Robot.from_urdf(os.fspath(tmp_path / "missing.urdf"), "tool0")


def test_refused_urdf():
    with pytest.raises(ModelError, match="not well-formed XML"):
        nnrobot.Robot.from_urdf_string("<robot")
    with pytest.raises(ModelError, match=r'"nope".*does not exist'):
        nnrobot.Robot.bundled("ur5e", "nope")
    with pytest.raises(ModelError, match=r"no bundled URDF model.*ur5e"):
        nnrobot.Robot.bundled("ur3")
    with pytest.raises(ModelError, match="g must be finite"):
        nnrobot.Robot.bundled("ur5e", g=float("nan"))


@pytest.mark.parametrize(
    "kwargs, field",
    [({"m_r": -1.0}, "m_r"), ({"l": 0.0}, "l"), ({"g": float("inf")}, "g"), ({"r_b": -0.1}, "r_b")],
)
def test_refused_cylinder_parameters(kwargs, field):
    with pytest.raises(ModelError, match=field):
        nnrobot.Robot.cylindrical(**kwargs)


def test_refused_two_link_parameters():
    with pytest.raises(ModelError, match="m2"):
        nnrobot.Robot.two_link(m2=0.0)
    with pytest.raises(ModelError, match="mass_model"):
        nnrobot.Robot.two_link(mass_model="rod")
    with pytest.raises(ModelError, match="elbow"):
        nnrobot.Robot.two_link(elbow="left")
    with pytest.raises(ModelError, match="min_abs_sin_q2"):
        nnrobot.Robot.two_link(min_abs_sin_q2=1.5)
    with pytest.raises(TypeError):
        nnrobot.Robot.two_link(mass=1.0)


def test_unreachable_points():
    with pytest.raises(ModelError, match="closer to the axis"):
        nnrobot.Robot.cylindrical().ik([0.01, 0.0, 0.5])
    with pytest.raises(ModelError, match="outside the workspace"):
        nnrobot.Robot.two_link().ik([2.0, 0.0])
    with pytest.raises(ModelError, match="did not converge"):
        nnrobot.Robot.bundled("ur5e").ik([5.0, 0.0, 0.0])


# --- vector arguments --------------------------------------------------------


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros(4), r"q_d: expected shape \(3,\), got shape \(4,\)"),
        (np.zeros((1, 3)), r"q_d: expected shape \(3,\), got shape \(1, 3\)"),
        (np.zeros((3, 3)), r"q_d: expected shape \(3,\), got shape \(3, 3\)"),
        (np.float64(1.0), r"q_d: expected shape \(3,\), got shape \(\)"),
        ([0.0, 0.0], r"q_d: expected shape \(3,\), got shape \(2,\)"),
        (np.array([0.0, np.nan, 0.0]), r"q_d: entry \[1\] is NaN; expected finite numbers, shape \(3,\)"),
        (np.array([0.0, 0.0, np.inf]), r"q_d: entry \[2\] is inf"),
        (np.zeros(3, dtype=complex), r"q_d: expected real numbers \(float64, shape \(3,\)\), got dtype complex128"),
        (np.zeros(3, dtype=bool), "got dtype bool"),
        (np.array(["a", "b", "c"]), "got dtype <U1"),
        (np.array([1.0, "x", None], dtype=object), "got dtype object"),
        (["a", "b", "c"], "got dtype <U1"),
        ("abc", r"expected shape \(3,\)"),
        (None, r"q_d: expected .*shape \(3,\)"),
    ],
)
def test_step_refuses_bad_vectors(ctrl, sample, bad, message):
    q, qd, _, qd_d, qdd_d = sample
    state = ctrl.state
    with pytest.raises(ValueError, match=message):
        ctrl.step(0.0, q, qd, bad, qd_d, qdd_d)
    # A refused step changes nothing.
    assert np.array_equal(ctrl.state, state)


def test_every_argument_is_named(ctrl, sample):
    names = ["q", "qd", "q_d", "qd_d", "qdd_d"]
    for i, name in enumerate(names):
        args = list(sample)
        args[i] = np.full(3, np.nan)
        with pytest.raises(ValueError, match=rf"^{name}: entry \[0\] is NaN"):
            ctrl.step(0.0, *args)
    with pytest.raises(ValueError, match="^t: is NaN"):
        ctrl.step(float("nan"), *sample)
    with pytest.raises(TypeError):
        ctrl.step("now", *sample)


def test_step_converts_integer_arrays_and_lists_and_reads_strides(paper, sample):
    q, qd, q_d, qd_d, qdd_d = sample
    qi = np.array([0, 1, 0])
    u_float = paper.controller().step(0.0, qi.astype(float), qd, q_d, qd_d, qdd_d)
    u_int = paper.controller().step(0.0, qi, qd, q_d, qd_d, qdd_d)
    u_i32 = paper.controller().step(0.0, qi.astype(np.int32), qd, q_d, qd_d, qdd_d)
    u_list = paper.controller().step(0.0, [0, 1, 0], list(qd), tuple(q_d), qd_d, qdd_d)
    u_f32 = paper.controller().step(0.0, qi.astype(np.float32), qd, q_d, qd_d, qdd_d)
    for u in (u_int, u_i32, u_list, u_f32):
        assert np.array_equal(u, u_float)
    # Strided float64 views (every other entry, a column) are read as they are.
    wide = np.zeros(6)
    wide[::2] = q_d
    col = np.zeros((3, 2))
    col[:, 1] = qd_d
    reversed_ = qdd_d[::-1].copy()[::-1]
    assert not wide[::2].flags["C_CONTIGUOUS"] and not col[:, 1].flags["C_CONTIGUOUS"]
    u_strided = paper.controller().step(0.0, q, qd, wide[::2], col[:, 1], reversed_)
    u_plain = paper.controller().step(0.0, q, qd, q_d, qd_d, qdd_d)
    assert np.array_equal(u_strided, u_plain)


def test_set_state_checks_its_length(ctrl):
    n = ctrl.state_len
    with pytest.raises(ValueError, match=rf"state: expected shape \({n},\), got shape \({n - 1},\)"):
        ctrl.set_state(np.zeros(n - 1))
    bad = np.zeros(n)
    bad[5] = np.nan
    with pytest.raises(ValueError, match=r"state: entry \[5\] is NaN"):
        ctrl.set_state(bad)


def test_robot_methods_name_their_arguments():
    r = nnrobot.Robot.cylindrical()
    with pytest.raises(ValueError, match=r"^qd: expected shape \(3,\), got shape \(2,\)"):
        r.h([0.2, 0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match=r"^u: entry \[2\] is NaN"):
        r.forward_dynamics([0.2, 0.0, 0.0], [0.0] * 3, [0.0, 0.0, np.nan])
    with pytest.raises(ValueError, match=r"^qdd: expected shape \(3,\)"):
        r.inverse_dynamics([0.2, 0.0, 0.0], [0.0] * 3, np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r"^p: expected shape \(3,\)"):
        r.ik([0.2, 0.0])
    with pytest.raises(ValueError, match=r"^pd: expected shape \(3,\)"):
        r.ik_with_rates([0.2, 0.0, 0.1], [0.0], [0.0] * 3)
    with pytest.raises(ValueError, match=r"^q_near: expected shape \(6,\)"):
        nnrobot.Robot.bundled("ur5e").ik([0.3, 0.2, 0.4], q_near=[0.0] * 3)
    with pytest.raises(ValueError, match=r"^t: is inf"):
        nnrobot.Reference.from_scenario("paper").sample(float("inf"))

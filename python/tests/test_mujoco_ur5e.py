"""The project's controller driving MuJoCo's own import of the bundled UR5e URDF.

``mujoco_models.load_ur5e`` compiles ``crates/robot-model/urdf/ur5e.urdf`` with
MuJoCo's URDF parser (MjSpec) and adds what a URDF cannot say (RK4 at Ts, a
motor of gear 1 per joint, a site at tool0); ``nnrobot.Controller`` of
``ur5e-joint`` then drives it for 10 s (100,000 samples, about 4 s here).

What must agree, and to what:

- every metric of ``nnrobot.run("ur5e-joint", duration=10).metrics`` to 1e-9
  relative (measured: 3e-14 at most). robot-model's UR5e and MuJoCo's import
  have the same M, h and G to round-off (test_mujoco_models.py), and both
  loops use the classical RK4 with the torque held.

That holds because MuJoCo's URDF conventions change nothing on this file,
which the test checks one by one rather than assumes:

- fixed joints fused (``fusestatic``, the URDF default): base_link and tool0
  are massless, so fusing moves no mass; the tool point is a site at tool0's
  origin;
- ``<limit lower upper>`` makes limited hinges (+-2 pi): the run stays well
  inside, and the loop fails if a limit constraint ever becomes active;
- ``<limit effort>`` becomes each joint's actuator force range (150, 150, 150,
  28, 28, 28 N m): the controller's largest torques stay below it (checked),
  so MuJoCo never clamps;
- ``velocity`` is ignored; there is no ``<dynamics>`` (damping, friction),
  so no damping, friction loss or armature; MuJoCo's default gravity 9.81
  is the scenario's g;
- inertia: no balancing is needed (the cylinders satisfy the triangle
  inequality); MuJoCo before 3.14 drops the inertial origin's rpy, which
  the loader repairs (``MjRobot.repaired``).

A negative control shows the check has teeth: the same loop with an armature
of 0.01 kg m^2, or gravity 9.8, leaves the 1e-9 band by orders of magnitude.
"""

import sys
import tomllib
from pathlib import Path

import pytest

mujoco = pytest.importorskip("mujoco")
np = pytest.importorskip("numpy")

import nnrobot  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import mujoco_models  # noqa: E402
import mujoco_plant  # noqa: E402

TOL = 1e-9
SCENARIO, DURATION = "ur5e-joint", 10.0
EFFORT = np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])


@pytest.fixture(scope="module")
def ur5e():
    mine = mujoco_plant.simulate(SCENARIO, duration=DURATION)
    theirs = mujoco_plant.project_metrics(SCENARIO, duration=DURATION)
    rows = mujoco_plant.compare(mine, theirs)
    print(f"\n{SCENARIO}, {DURATION:g} s: MuJoCo {mujoco.__version__}, loop {mine['wall_time_s']:.1f} s")
    mujoco_plant.print_table(rows)
    return mine, theirs, rows


def test_import_conventions_are_inert_on_this_urdf():
    sc = nnrobot.Scenario(SCENARIO, duration=DURATION)
    r = mujoco_plant.mujoco_robot(sc)
    m = r.model
    assert m.opt.timestep == sc.ts and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert list(r.joints) == list(sc.joint_names)
    # Gravity: MuJoCo's default, as the URDF import leaves it, is the scenario's.
    g = tomllib.loads(sc.toml)["robot"]["g"]
    assert list(mujoco_models.load_ur5e().model.opt.gravity) == [0.0, 0.0, -g] == [0.0, 0.0, -9.81]
    assert list(m.opt.gravity) == [0.0, 0.0, -g]
    # No <dynamics>, so nothing passive; no armature.
    assert not m.dof_damping.any() and not m.dof_frictionloss.any() and not m.dof_armature.any()
    assert not m.jnt_stiffness.any()
    # Motors of gear 1, unlimited; the joints' force ranges are the efforts.
    assert (m.actuator_gear[:, 0] == 1).all() and not m.actuator_ctrllimited.any()
    np.testing.assert_array_equal(m.jnt_actfrcrange[:, 1], EFFORT)
    # The massless fixed links fused: the total mass is the URDF's.
    assert sum(m.body_mass) == pytest.approx(3.761 + 8.058 + 2.846 + 1.37 + 1.3 + 0.365, rel=1e-15)
    # The reference stays inside the +-2 pi limits with a wide margin.
    ref = sc.reference()
    qmax = max(np.max(np.abs(ref.sample(k * 0.01)[0])) for k in range(int(DURATION / 0.01)))
    assert qmax < 2 * np.pi - 3.0


def test_metrics_agree_with_nnrobot_run(ur5e):
    mine, theirs, rows = ur5e
    for k in ("samples", "n_samples", "window_start_k", "window_samples"):
        assert mine[k] == theirs[k], k
    bad = [(name, rd) for name, _, _, rd in rows if not rd <= TOL]
    assert not bad, f"metrics beyond {TOL:.0e} relative: {bad}"


def test_effort_limits_never_clamp(ur5e):
    mine, _, _ = ur5e
    assert (np.array(mine["max_abs_u"]) < EFFORT).all(), mine["max_abs_u"]


@pytest.mark.parametrize(
    "change",
    ["armature", "gravity"],
)
def test_a_changed_model_does_not_agree(change):
    # Negative control over 1 s: the comparison sees a small model change.
    sc = nnrobot.Scenario(SCENARIO, duration=1.0)
    r = mujoco_plant.mujoco_robot(sc)
    if change == "armature":
        r.model.dof_armature[:] = 0.01
    else:
        r.model.opt.gravity[2] = -9.8
    mine = mujoco_plant.simulate(sc, robot=r)
    theirs = mujoco_plant.project_metrics(SCENARIO, duration=1.0)
    worst = max(rd for *_, rd in mujoco_plant.compare(mine, theirs))
    print(f"\n{change}: largest relative difference {worst:.2e}")
    assert worst > 1e3 * TOL


def test_loader_reports_no_repair_on_current_mujoco():
    version = tuple(int(x) for x in mujoco.__version__.split(".")[:2])
    repaired = mujoco_models.load_ur5e().repaired
    assert repaired == (() if version >= (3, 14) else ("shoulder_link", "wrist_1_link", "wrist_2_link"))

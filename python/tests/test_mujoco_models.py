"""MuJoCo's rigid-body dynamics of the project's robots against robot-model's.

At seeded random states, MuJoCo's M (mj_fullM), bias force qfrc_bias (= h + G),
gravity, inverse dynamics (mj_inverse) and forward dynamics (qacc of the motors'
torque) against ``sim model <robot> --eval`` (robot-model through the ``sim``
binary, built if absent), in the project's joint order. Needs mujoco and numpy,
not the nnrobot package. The agreement is round-off: each quantity's largest
difference, relative to the largest entry of the same row, is printed
(``pytest -s``) and must stay below the bounds below.

Measured (mujoco 4.2.0, 3.17.0 and 3.3.7, numpy 2): cylinder M 6.7e-16, bias
4.2e-16, G exact, tau 6.8e-16, qdd 1.1e-15; UR5e M 2.6e-15, bias 5.6e-15,
G 2.0e-15, tau 3.7e-15, qdd 1.2e-13 (M's condition number).
"""

import sys
from pathlib import Path

import pytest

mujoco = pytest.importorskip("mujoco")
np = pytest.importorskip("numpy")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import mujoco_models as mm  # noqa: E402

# Round-off bounds: every quantity is a few operations on numbers of order one
# (M, h, G, tau); the forward dynamics solves with M, so its error is that of M
# times M's condition number (about 1e2 on these states).
BOUNDS = {"M": 1e-13, "bias": 1e-13, "G": 1e-13, "tau": 1e-13, "qdd_fd": 1e-11}


def _check(name, worst):
    print(f"\n{name}: largest relative difference MuJoCo vs sim model:")
    for k, v in worst.items():
        print(f"  {k:7s} {v:.3e}   (bound {BOUNDS[k]:.0e})")
    for k, v in worst.items():
        assert v < BOUNDS[k], f"{name} {k}: {v:.3e} >= {BOUNDS[k]:.0e}"


def test_cylindrical_model_structure():
    r = mm.load_cylindrical()
    m = r.model
    assert (m.nq, m.nv, m.nu) == (3, 3, 3)
    assert m.opt.timestep == 1e-4
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert list(m.opt.gravity) == [0.0, 0.0, -9.8]
    assert not m.jnt_limited.any()
    assert not m.dof_damping.any() and not m.dof_armature.any() and not m.dof_frictionloss.any()
    assert not m.geom_contype.any() and not m.geom_conaffinity.any()
    assert not m.actuator_ctrllimited.any() and not m.actuator_forcelimited.any()
    assert (m.actuator_gear[:, 0] == 1.0).all() and not m.actuator_gear[:, 1:].any()
    # The motors in the project's joint order.
    trn = [m.joint(int(m.actuator_trnid[i, 0])).name for i in range(m.nu)]
    assert trn == list(mm.CYLINDRICAL_JOINTS)
    # Masses: the base disc 2 kg, the arm rod 1 kg; total 3 kg.
    assert m.body("base").mass[0] == 2.0 and m.body("arm").mass[0] == 1.0


def test_cylindrical_dynamics_match_robot_model():
    rng = np.random.default_rng(20240601)
    # gamma on both sides of L/2 and beyond L, any psi and z; and the paper's
    # start and path.
    states = mm.random_states(rng, 300, [-0.2, -np.pi, -2.0], [0.8, np.pi, 2.0])
    states[0] = [0.3, 0.7, 0.1, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    states[1, :3] = [0.25, np.pi / 4, 0.0]
    _check("cylindrical", mm.compare("cylindrical", mm.load_cylindrical(), states))


def test_cylindrical_tool_site_is_forward_kinematics():
    r = mm.load_cylindrical()
    d = mujoco.MjData(r.model)
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform([0.05, -np.pi, -1.0], [0.6, np.pi, 1.0])
        r.set_state(d, q, np.zeros(3))
        mujoco.mj_kinematics(r.model, d)
        p = [q[0] * np.cos(q[1]), q[0] * np.sin(q[1]), q[2]]
        np.testing.assert_allclose(d.site(r.tool).xpos, p, rtol=0, atol=1e-15)


@pytest.mark.parametrize("fusestatic", [True, False])
def test_ur5e_dynamics_match_robot_model(fusestatic):
    rng = np.random.default_rng(20240602)
    states = mm.random_states(rng, 300, [-np.pi] * 6, [np.pi] * 6)
    robot = mm.load_ur5e(fusestatic=fusestatic)
    m = robot.model
    # MuJoCo's URDF conventions on this file (docs/mujoco.md).
    assert list(m.opt.gravity) == [0.0, 0.0, -9.81]
    assert not m.dof_damping.any() and not m.dof_armature.any() and not m.dof_frictionloss.any()
    assert m.jnt_limited.all()  # <limit lower upper>: limited hinges, +-2 pi
    np.testing.assert_allclose(m.jnt_range, [[-2 * np.pi, 2 * np.pi]] * 6)
    assert m.jnt_actfrclimited.all()  # <limit effort>: the actuator force range
    np.testing.assert_allclose(m.jnt_actfrcrange[:, 1], [150, 150, 150, 28, 28, 28])
    assert m.nbody == (7 if fusestatic else 9)  # base_link and tool0 fused, or kept
    # MuJoCo before 3.14.0 loses the rotation of a URDF inertial frame: the
    # three links whose <inertial><origin rpy> turns their cylinder (M off by
    # 0.6 % relative, tau by 0.8 %, qdd by 24 % on these states with 3.3.7)
    # are then repaired by the loader; from 3.14.0 on the import is right.
    version = tuple(int(x) for x in mujoco.__version__.split(".")[:2])
    rotated = ("shoulder_link", "wrist_1_link", "wrist_2_link")
    assert robot.repaired == (() if version >= (3, 14) else rotated)
    _check(
        f"ur5e (fusestatic={fusestatic})",
        mm.compare("ur5e", robot, states),
    )


def test_ur5e_tool_site_matches_robot_model_tool0():
    # The tool point at a few states: the site against the project's tool0,
    # through the forward kinematics of a pure-Python DH chain of the header
    # of ur5e.urdf (the sim tool prints no kinematics).
    robot = mm.load_ur5e()
    d = mujoco.MjData(robot.model)
    dh_d = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]
    dh_a = [0, -0.425, -0.3922, 0, 0, 0]
    dh_alpha = [np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0]
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        robot.set_state(d, q, np.zeros(6))
        mujoco.mj_kinematics(robot.model, d)
        T = np.eye(4)
        for th, dd, a, al in zip(q, dh_d, dh_a, dh_alpha):
            ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
            T = T @ np.array(
                [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, dd], [0, 0, 0, 1]]
            )
        np.testing.assert_allclose(d.site(robot.tool).xpos, T[:3, 3], rtol=0, atol=1e-14)

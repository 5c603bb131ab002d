"""nnrobot.Robot against closed forms and against itself: the cylinder's
and the two-link arm's M, h, G, C and forward kinematics against the
formulas of crates/robot-model (cylindrical.rs, two_link.rs); on every
robot (cylinder, two-link, bundled UR5e, a URDF file) inverse dynamics
inverts forward dynamics, C qd = h, M is symmetric with its eigenvalues
inside mass_bounds, G = dV/dq and J = df/dq by central differences, the
kinetic energy is 1/2 qd^T M qd, ik inverts fk (with rates: J qd = pd);
Robot.from_scenario is the scenario's robot."""

import math

import numpy as np
import pytest

import nnrobot

RNG = np.random.default_rng(20261221)


def robots():
    return {
        "cylindrical": nnrobot.Robot.cylindrical(),
        "two_link": nnrobot.Robot.two_link(),
        "two_link_point": nnrobot.Robot.two_link(mass_model="point_mass", m1=1.5, l2=0.7),
        "ur5e": nnrobot.Robot.bundled("ur5e"),
    }


def random_state(name, robot):
    n = robot.dof
    if name == "cylindrical":
        q = np.array([RNG.uniform(0.12, 0.6), RNG.uniform(-3, 3), RNG.uniform(-1, 1)])
    else:
        q = RNG.uniform(-2.5, 2.5, n)
    return q, RNG.uniform(-1, 1, n), RNG.uniform(-2, 2, n)


@pytest.fixture(params=list(robots()))
def case(request):
    return request.param, robots()[request.param]


def test_cylinder_closed_forms():
    m_r, m_b, l, r_b, g = 1.3, 2.1, 0.55, 0.12, 9.7
    r = nnrobot.Robot.cylindrical(m_r=m_r, m_b=m_b, l=l, r_b=r_b, g=g)
    assert r.joint_names == ["gamma", "psi", "z"]
    assert r.joint_kinds == ["prismatic", "revolute", "prismatic"]
    assert r.axis_names == ["x", "y", "z"]
    gamma, psi, z = 0.3, 0.7, 0.1
    q, qd = [gamma, psi, z], [0.2, -0.4, 0.3]
    inertia = m_b * r_b**2 / 2 + m_r * l**2 / 3 - m_r * l * gamma + m_r * gamma**2
    np.testing.assert_allclose(r.mass_matrix(q), np.diag([m_r, inertia, m_r]), rtol=1e-14)
    h = [(0.5 * m_r * l - m_r * gamma) * qd[1] ** 2, m_r * (2 * gamma - l) * qd[0] * qd[1], 0.0]
    np.testing.assert_allclose(r.h(q, qd), h, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(r.gravity(q), [0, 0, m_r * g], rtol=1e-15)
    half = 0.5 * m_r * (2 * gamma - l)
    c = [[0, -half * qd[1], 0], [half * qd[1], half * qd[0], 0], [0, 0, 0]]
    np.testing.assert_allclose(r.coriolis_matrix(q, qd), c, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(r.fk(q), [gamma * math.cos(psi), gamma * math.sin(psi), z], rtol=1e-15)
    assert r.potential_energy(q) == pytest.approx(m_r * g * z, rel=1e-15)
    lo, hi = r.mass_bounds()
    assert lo == pytest.approx(min(m_r, m_b * r_b**2 / 2 + m_r * l**2 / 12), rel=1e-15)
    assert hi >= inertia


def test_two_link_closed_forms():
    m1, m2, l1, l2, g = 1.2, 0.8, 0.6, 0.4, 9.8
    r = nnrobot.Robot.two_link(m1=m1, m2=m2, l1=l1, l2=l2, g=g)
    lc1, lc2, i1, i2 = l1 / 2, l2 / 2, m1 * l1**2 / 12, m2 * l2**2 / 12
    alpha = i1 + i2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2)
    beta = m2 * l1 * lc2
    delta = i2 + m2 * lc2**2
    q1, q2 = 0.4, -1.1
    c2, s2 = math.cos(q2), math.sin(q2)
    m = [[alpha + 2 * beta * c2, delta + beta * c2], [delta + beta * c2, delta]]
    np.testing.assert_allclose(r.mass_matrix([q1, q2]), m, rtol=1e-14)
    qd = [0.3, -0.7]
    c = [[-beta * s2 * qd[1], -beta * s2 * (qd[0] + qd[1])], [beta * s2 * qd[0], 0]]
    np.testing.assert_allclose(r.coriolis_matrix([q1, q2], qd), c, rtol=1e-14, atol=1e-15)
    gv = [g * ((m1 * lc1 + m2 * l1) * math.cos(q1) + m2 * lc2 * math.cos(q1 + q2)), g * m2 * lc2 * math.cos(q1 + q2)]
    np.testing.assert_allclose(r.gravity([q1, q2]), gv, rtol=1e-14)
    p = [l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l1 * math.sin(q1) + l2 * math.sin(q1 + q2)]
    np.testing.assert_allclose(r.fk([q1, q2]), p, rtol=1e-14)
    # The elbow branch: "down" has sin q2 > 0, "up" sin q2 < 0.
    assert math.sin(r.ik(p)[1]) > 0
    up = nnrobot.Robot.two_link(m1=m1, m2=m2, l1=l1, l2=l2, g=g, elbow="up")
    np.testing.assert_allclose(up.ik(p), [q1, q2], atol=1e-12)


def test_inverse_dynamics_inverts_forward_dynamics(case):
    name, r = case
    for _ in range(5):
        q, qd, u = random_state(name, r)
        qdd = r.forward_dynamics(q, qd, u)
        np.testing.assert_allclose(r.inverse_dynamics(q, qd, qdd), u, rtol=1e-10, atol=1e-10)
        m = r.mass_matrix(q)
        np.testing.assert_allclose(m @ qdd + r.h(q, qd) + r.gravity(q), u, rtol=1e-10, atol=1e-10)


def test_mass_matrix_coriolis_and_energy(case):
    name, r = case
    lo, hi = r.mass_bounds()
    for _ in range(5):
        q, qd, _ = random_state(name, r)
        m = r.mass_matrix(q)
        assert m.shape == (r.dof, r.dof)
        np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-14)
        eig = np.linalg.eigvalsh(m)
        assert lo * (1 - 1e-12) <= eig.min() and eig.max() <= hi * (1 + 1e-12)
        np.testing.assert_allclose(r.coriolis_matrix(q, qd) @ qd, r.h(q, qd), rtol=1e-10, atol=1e-12)
        assert r.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ m @ qd, rel=1e-12)


def test_gravity_is_the_gradient_of_the_potential(case):
    name, r = case
    q, _, _ = random_state(name, r)
    eps = 1e-6
    grad = []
    for i in range(r.dof):
        dq = np.zeros(r.dof)
        dq[i] = eps
        grad.append((r.potential_energy(q + dq) - r.potential_energy(q - dq)) / (2 * eps))
    np.testing.assert_allclose(r.gravity(q), grad, rtol=1e-6, atol=1e-7)


def test_jacobian_is_the_derivative_of_fk(case):
    name, r = case
    for _ in range(3):
        q, _, _ = random_state(name, r)
        j = r.jacobian(q)
        assert j.shape == (r.task_dim, r.dof)
        eps = 1e-6
        fd = np.column_stack(
            [(r.fk(q + eps * e) - r.fk(q - eps * e)) / (2 * eps) for e in np.eye(r.dof)]
        )
        np.testing.assert_allclose(j, fd, rtol=1e-6, atol=1e-8)


def test_ik_inverts_fk(case):
    name, r = case
    q, qd, _ = random_state(name, r)
    if name.startswith("two_link") and math.sin(q[1]) < 0:
        q[1] = -q[1]  # the "down" branch
    p = r.fk(q)
    start = q + 0.05 if name == "ur5e" else None
    q_ik = r.ik(p, q_near=start) if start is not None else r.ik(p)
    np.testing.assert_allclose(r.fk(q_ik), p, atol=1e-9)
    if name != "ur5e":  # closed forms: the same configuration
        q_ref = q.copy()
        if name == "cylindrical":
            q_ref[1] = math.atan2(math.sin(q[1]), math.cos(q[1]))
        np.testing.assert_allclose(q_ik, q_ref, atol=1e-10)
    pd = r.jacobian(q_ik) @ qd
    q2, qd2, qdd2 = r.ik_with_rates(p, pd, np.zeros(r.task_dim), q_near=start)
    np.testing.assert_allclose(r.jacobian(q2) @ qd2, pd, atol=1e-8)
    assert qdd2.shape == (r.dof,)


def test_urdf_file_and_bundled_models(tmp_path, repo_root):
    ur5e = nnrobot.Robot.bundled("ur5e")
    assert ur5e.dof == 6 and ur5e.task_dim == 3
    assert "ur5e" in nnrobot.Robot.bundled_names()
    f = tmp_path / "ur5e.urdf"
    f.write_text((repo_root / "crates" / "robot-model" / "urdf" / "ur5e.urdf").read_text())
    from_file = nnrobot.Robot.from_urdf(f, "tool0")
    q = np.linspace(-1, 1, 6)
    np.testing.assert_array_equal(from_file.mass_matrix(q), ur5e.mass_matrix(q))
    assert from_file.joint_names == ur5e.joint_names
    # Gravity: 9.81 by default, else as given.
    light = nnrobot.Robot.bundled("ur5e", g=0.0)
    assert np.all(light.gravity(q) == 0.0) and np.any(ur5e.gravity(q) != 0.0)
    # The bundled cylinder is the closed-form robot (joint order psi, z, gamma).
    cyl_urdf = nnrobot.Robot.bundled("cylindrical", g=9.8)
    cyl = nnrobot.Robot.cylindrical()
    gamma, psi, z = 0.3, 0.7, 0.1
    np.testing.assert_allclose(
        np.diag(cyl_urdf.mass_matrix([psi, z, gamma])),
        np.diag(cyl.mass_matrix([gamma, psi, z]))[[1, 2, 0]],
        rtol=1e-12,
    )


def test_from_scenario_is_the_scenarios_robot():
    r = nnrobot.Robot.from_scenario("paper")
    c = nnrobot.Robot.cylindrical()
    q, qd, u = [0.3, 0.7, 0.1], [0.1, 0.2, 0.3], [1.0, 2.0, 3.0]
    assert np.array_equal(r.forward_dynamics(q, qd, u), c.forward_dynamics(q, qd, u))
    heavy = nnrobot.Robot.from_scenario("paper", set={"robot.m_r": 2.0})
    assert heavy.mass_matrix(q)[0, 0] == 2.0
    assert nnrobot.Robot.from_scenario("ur5e-joint").dof == 6
    assert "UR5e" in repr(nnrobot.Robot.bundled("ur5e")) or "ur5e" in repr(nnrobot.Robot.bundled("ur5e"))

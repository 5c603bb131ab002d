"""The paper's controller driving the MuJoCo model of the cylindrical robot.

``python/examples/mujoco_plant.py`` runs ``nnrobot.Controller`` of the
scenario ``paper`` against ``python/models/cylindrical.xml`` for the whole
60 s (600,000 samples; 10 to 20 s here, most of it in mj_step),
with MuJoCo's RK4 at dt = Ts and the torque held in ``ctrl`` over the step.

What must agree, and to what:

- every metric of ``nnrobot.run("paper").metrics`` (joint and task RMS and
  max, whole run and last 10 s, max |u|, effort, chattering, final eps_hat
  and |Theta_hat|_F, final q and qd) to 1e-9 relative. Both loops integrate
  the same equations by the same classical RK4 scheme, so only round-off
  separates them: M and h differ in the last bits (test_mujoco_models.py),
  and MuJoCo forms the RK4 update as sum(B_j k_j) where the project forms
  h/6 (k1 + 2 k2 + 2 k3 + k4). Measured: 3.5e-13 at most (task max error of
  the last 10 s), most metrics 1e-16 to 1e-15;
- the reference values of docs/paper-scenario.md, from an independent
  implementation, to 1e-9 relative, as the project's own test does.
"""

import sys
from pathlib import Path

import pytest

pytest.importorskip("mujoco")
np = pytest.importorskip("numpy")

import nnrobot  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import mujoco_plant  # noqa: E402

TOL = 1e-9

# docs/paper-scenario.md, "Reference values" (controller nn, 60 s).
PAPER_REFERENCE = {
    ("joint_rms_window", 0): 2.4739581436e-05,
    ("joint_rms_window", 1): 1.9885175324e-06,
    ("joint_rms_window", 2): 2.2763719772e-03,
    ("joint_rms", 2): 5.9720970750e-03,
    ("chattering", 1): 1.8444174180e-02,
    ("eps_hat_final", 0): 2.0019533593e-02,
    ("weight_norm_final", 0): 1.6548970184e-03,
    ("eps_hat_final", 1): 1.2207234129e00,
    ("weight_norm_final", 1): 1.4422197425e00,
    ("q_final", 0): 0.282852796128,
    ("q_final", 1): 0.785400188429,
    ("q_final", 2): 1.297974116817,
}


@pytest.fixture(scope="module")
def paper():
    mine = mujoco_plant.simulate("paper")
    theirs = mujoco_plant.project_metrics("paper")
    rows = mujoco_plant.compare(mine, theirs)
    print(f"\npaper, 60 s: MuJoCo loop {mine['wall_time_s']:.1f} s")
    mujoco_plant.print_table(rows)
    return mine, theirs, rows


def test_run_covers_the_paper_run(paper):
    mine, theirs, _ = paper
    for k in ("samples", "n_samples", "window_start_k", "window_samples"):
        assert mine[k] == theirs[k], k
    assert mine["n_samples"] == 600_000 and mine["window_start_k"] == 500_000
    assert mine["t_end"] == pytest.approx(60.0, rel=0, abs=1e-9)


def test_metrics_agree_with_nnrobot_run(paper):
    _, _, rows = paper
    bad = [(name, rd) for name, _, _, rd in rows if not rd <= TOL]
    assert not bad, f"metrics beyond {TOL:.0e} relative: {bad}"


def test_mujoco_reproduces_the_paper_reference_values(paper):
    mine, _, _ = paper
    for (name, i), ref in PAPER_REFERENCE.items():
        assert abs(mine[name][i] - ref) <= TOL * abs(ref), (name, i, mine[name][i], ref)


def test_the_mujoco_model_is_the_plant_of_the_loop():
    # The loop drives the MJCF as written: RK4 at Ts, the motors in the
    # project's order, q0 at the right qpos addresses (psi first).
    sc = nnrobot.Scenario("paper")
    r = mujoco_plant.mujoco_robot(sc)
    assert r.model.opt.timestep == sc.ts == 1e-4
    assert list(r.qpos_adr) == [1, 0, 2]
    with pytest.raises(ValueError, match="plant effects"):
        mujoco_plant.mujoco_robot(nnrobot.Scenario("paper-friction"))
    with pytest.raises(ValueError, match="no MuJoCo model"):
        mujoco_plant.mujoco_robot(nnrobot.Scenario("paper", set={"robot.m_r": 1.5}))


def test_main_runs_as_a_script(capsys):
    assert mujoco_plant.main(["--duration", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "joint_rms" in out and "largest relative difference" in out

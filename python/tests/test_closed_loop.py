"""A closed loop written in Python reproduces nnrobot.run: the paper
scenario's Controller.step, Reference.sample and Robot.forward_dynamics
under a classical RK4 of one step of Ts per sample with the torque held,
and the metrics accumulated as crates/sim/src/metrics.rs documents, give
run("paper")'s metrics to 1e-9 relative (the same operations in the same
order; measured: all 52 values equal bit for bit).

The whole 60 s paper run (600,000 samples, about 12 s of Python loop
here), so that the final 10 s window is a window of its own.
"""

import math

import numpy as np

import nnrobot

TOL = 1e-9


def rk4_step(robot, x, u, h, dof):
    """One classical RK4 step of dx/dt = [qd, FD(q, qd, u)], in the order of
    crates/sim/src/integrate.rs (Rk4::stages)."""

    def f(y):
        return np.concatenate((y[dof:], robot.forward_dynamics(y[:dof], y[dof:], u)))

    half = 0.5 * h
    k1 = f(x)
    k2 = f(x + half * k1)
    k3 = f(x + half * k2)
    k4 = f(x + h * k3)
    sixth = h / 6.0
    return x + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def python_loop(sc):
    """The sampled loop of crates/sim/src/runner/sampled.rs with the metrics
    of crates/sim/src/metrics.rs, in Python."""
    ctrl, ref, robot = sc.controller(), sc.reference(), sc.robot()
    dof, ts, n, w0 = sc.dof, sc.ts, sc.n_samples, sc.window_start_k
    task = len(sc.axis_names)
    x = np.concatenate((sc.q0, sc.qd0))
    # Accumulators, per joint / axis: sum e^2 (run, window), max |e| (run,
    # window), sum u^2, max |u|, sum |du| (run, window), u_{k-1}.
    sq, sq_w, mx, mx_w = [0.0] * dof, [0.0] * dof, [0.0] * dof, [0.0] * dof
    u_sq, u_max, chat, chat_w, u_prev = [0.0] * dof, [0.0] * dof, [0.0] * dof, [0.0] * dof, [0.0] * dof
    psq, psq_w, pmx, pmx_w = [0.0] * task, [0.0] * task, [0.0] * task, [0.0] * task
    count = count_w = diffs = diffs_w = 0
    for k in range(n):
        t = k * ts
        q, qd = x[:dof], x[dof:]
        q_d, qd_d, qdd_d, p_d = ref.sample(t)
        u = ctrl.step(t, q, qd, q_d, qd_d, qdd_d)
        p = robot.fk(q)
        in_w, diff = k >= w0, count > 0
        ql, qdl, ul = q.tolist(), q_d.tolist(), u.tolist()
        for j in range(dof):
            e = ql[j] - qdl[j]
            e2 = e * e
            ea = abs(e)
            sq[j] += e2
            mx[j] = max(mx[j], ea)
            uj = ul[j]
            u_sq[j] += uj * uj
            u_max[j] = max(u_max[j], abs(uj))
            if in_w:
                sq_w[j] += e2
                mx_w[j] = max(mx_w[j], ea)
            if diff:
                du = abs(uj - u_prev[j])
                chat[j] += du
                if in_w:
                    chat_w[j] += du
            u_prev[j] = uj
        pl, pdl = p.tolist(), p_d.tolist()
        for a in range(task):
            e = pl[a] - pdl[a]
            e2 = e * e
            ea = abs(e)
            psq[a] += e2
            pmx[a] = max(pmx[a], ea)
            if in_w:
                psq_w[a] += e2
                pmx_w[a] = max(pmx_w[a], ea)
        if diff:
            diffs += 1
            if in_w:
                diffs_w += 1
        count += 1
        if in_w:
            count_w += 1
        x = rk4_step(robot, x, u, ts, dof)

    def rms(s, c):
        return math.sqrt(s / c) if c > 0 else 0.0

    def mean(s, c):
        return s / c if c > 0 else 0.0

    summary = ctrl.summary()
    return {
        "samples": count,
        "n_samples": n,
        "ts": ts,
        "t_end": n * ts,
        "window_start_k": w0,
        "window_samples": count_w,
        "joint_rms": [rms(s, count) for s in sq],
        "joint_max_abs": mx,
        "joint_rms_window": [rms(s, count_w) for s in sq_w],
        "joint_max_abs_window": mx_w,
        "task_rms": [rms(s, count) for s in psq],
        "task_max_abs": pmx,
        "task_rms_window": [rms(s, count_w) for s in psq_w],
        "task_max_abs_window": pmx_w,
        "max_abs_u": u_max,
        "effort": [s * ts for s in u_sq],
        "chattering": [mean(s, diffs) for s in chat],
        "chattering_window": [mean(s, diffs_w) for s in chat_w],
        "eps_hat_final": [s["eps_hat"] for s in summary],
        "weight_norm_final": [s["weight_norm"] for s in summary],
        "q_final": x[:dof].tolist(),
        "qd_final": x[dof:].tolist(),
    }


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def test_python_loop_reproduces_the_run():
    sc = nnrobot.Scenario("paper")
    # What the Python loop implements: the sampled loop, one RK4 step per
    # sample, no torque limit, no noise, no plant effect.
    assert (sc.runner, sc.integrator, sc.substeps, sc.torque_limit) == ("sampled", "rk4", 1, None)
    assert sc.window_start_k == 500_000 and sc.n_samples == 600_000
    mine = python_loop(sc)
    run = nnrobot.run(sc)
    assert run.status == "completed"
    theirs = run.metrics["metrics"]
    worst, equal, total = 0.0, 0, 0
    for key, value in mine.items():
        other = theirs[key]
        if isinstance(value, list):
            assert len(value) == len(other), key
            pairs = list(zip(value, other))
        else:
            pairs = [(value, other)]
        for i, (a, b) in enumerate(pairs):
            r = rel(a, b)
            assert r <= TOL, f"{key}[{i}]: python {a!r}, run {b!r} (relative {r:.3g})"
            worst = max(worst, r)
            equal += a == b
            total += 1
    print(f"\n{total} metric values, {equal} bit-identical, largest relative difference {worst:.3g}")

//! Test-only helpers shared by the `core_*` test targets: a PD probe
//! controller, a recorder that keeps every sample, the paper robot and the
//! usual run setup.
#![allow(dead_code)]

use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference};
use robot_model::{CylindricalParams, CylindricalRobot, Kinematics, RobotDynamics};
use sim::plant::Plant;
use sim::runner::{Setup, TaskSpace};
use sim::trajectory::Trajectory;
use sim::{Recorder, SampleRecord, SimError};

/// `plant` on `path` from `q0` at rest, with the robot's task space.
pub fn at_rest<'a, R, T>(plant: &'a Plant<R>, path: &'a T, q0: &'a [f64]) -> Setup<'a, R, T>
where
    R: RobotDynamics + Kinematics,
    T: Trajectory,
{
    const REST: [f64; 16] = [0.0; 16];
    Setup::new(plant, path, q0, &REST[..q0.len()])
        .with_task_space(TaskSpace::forward_kinematics(plant.robot()))
}

/// The paper's cylindrical robot (Table 1).
pub fn paper_robot() -> CylindricalRobot {
    CylindricalRobot::new(CylindricalParams::paper()).expect("paper parameters are valid")
}

/// The cylindrical robot with other gravity.
pub fn robot_with_g(g: f64) -> CylindricalRobot {
    CylindricalRobot::new(CylindricalParams {
        g,
        ..CylindricalParams::paper()
    })
    .expect("valid")
}

/// `u = -k e_f + bias`, `e_f = (qd - qd_d) + lambda (q - q_d)`, plus a probe
/// adaptive state of length 1 with rate `rate` (so after `k` Euler updates
/// it is `k Ts rate`); its summary reports the state as `eps_hat` and
/// `weight_norm = 2 state`.
#[derive(Debug, Clone)]
pub struct ProbePd {
    pub dof: usize,
    pub lambda: f64,
    pub k: f64,
    pub bias: Vec<f64>,
    pub rate: f64,
    /// Last time `evaluate` was called with.
    pub last_t: f64,
}

impl ProbePd {
    pub fn new(dof: usize, lambda: f64, k: f64) -> Self {
        Self {
            dof,
            lambda,
            k,
            bias: vec![0.0; dof],
            rate: 1.0,
            last_t: f64::NAN,
        }
    }
}

impl Controller for ProbePd {
    fn dof(&self) -> usize {
        self.dof
    }
    fn state_len(&self) -> usize {
        1
    }
    fn init_state(&self, out: &mut [f64]) {
        out[0] = 0.0;
    }
    fn evaluate(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        _state: &[f64],
        torque_out: &mut [f64],
        state_rate_out: &mut [f64],
    ) {
        self.last_t = t;
        for (i, u) in torque_out.iter_mut().enumerate().take(self.dof) {
            let e_f = (meas.qd[i] - reference.qd[i]) + self.lambda * (meas.q[i] - reference.q[i]);
            *u = -self.k * e_f + self.bias[i];
        }
        state_rate_out[0] = self.rate;
    }
    fn n_summaries(&self) -> usize {
        1
    }
    fn summarize(&self, state: &[f64], out: &mut [AdaptiveSummary]) {
        out[0] = AdaptiveSummary {
            eps_hat: state[0],
            weight_norm: 2.0 * state[0],
        };
    }
}

/// An owned copy of one [`SampleRecord`].
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub k: u64,
    pub n_samples: u64,
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub q_d: Vec<f64>,
    pub qd_d: Vec<f64>,
    pub p: Vec<f64>,
    pub p_d: Vec<f64>,
    pub u: Vec<f64>,
    pub summaries: Vec<AdaptiveSummary>,
}

/// Keeps every sample (allocates; not for the no-alloc test).
#[derive(Debug, Default)]
pub struct VecRecorder {
    pub rows: Vec<Row>,
}

impl Recorder for VecRecorder {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        self.rows.push(Row {
            k: s.k,
            n_samples: s.n_samples,
            t: s.t,
            q: s.q.to_vec(),
            qd: s.qd.to_vec(),
            q_d: s.q_d.to_vec(),
            qd_d: s.qd_d.to_vec(),
            p: s.p.to_vec(),
            p_d: s.p_d.to_vec(),
            u: s.u.to_vec(),
            summaries: s.summaries.to_vec(),
        });
        Ok(())
    }
}

/// Fails with an I/O error ("disk full") at sample `fail_at`; counts its calls.
#[derive(Debug)]
pub struct FailingRecorder {
    pub fail_at: u64,
    pub calls: u64,
}

impl FailingRecorder {
    pub fn at(fail_at: u64) -> Self {
        Self { fail_at, calls: 0 }
    }
}

impl Recorder for FailingRecorder {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        self.calls += 1;
        if s.k == self.fail_at {
            Err(std::io::Error::other("disk full").into())
        } else {
            Ok(())
        }
    }
}

/// `|a - b| <= rel |b| + abs`.
pub fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * b.abs() + abs
}

/// Passes every sample to `inner` and raises `flag` when it records sample `at`.
pub struct RaiseAt<'a, R> {
    pub inner: R,
    pub flag: &'a std::sync::atomic::AtomicBool,
    pub at: u64,
}

impl<R: Recorder> Recorder for RaiseAt<'_, R> {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        if s.k == self.at {
            self.flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        self.inner.record(s)
    }
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        self.inner.wants_summaries(k, n_samples)
    }
}

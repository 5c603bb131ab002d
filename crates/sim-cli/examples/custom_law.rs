//! A learning law of one's own in the paper's controller: the gradient law
//! with e-modification, normalized by `1 + |Y|^2` (so the step shrinks
//! where many Gaussians fire), against the paper's law on the paper run.
//!
//! `cargo run --release -p sim-cli --example custom_law`

use std::error::Error;

use adaptive_ctrl::paper::{self, PaperGains};
use adaptive_ctrl::{Controller, Decentralized, NetworkInput, NetworkSpec, NnAdaptive};
use rbf_net::faer::{MatMut, MatRef};
use rbf_net::{GradientLaw, LearningLaw, LearningRate, RbfError, SeparableGaussian};
use robot_model::{CylindricalParams, CylindricalRobot};
use sim::metrics::{Metrics, MetricsRecorder};
use sim::plant::Plant;
use sim::runner::{LoopConfig, Setup, TaskSpace, run_sampled};
use sim::trajectory::{TaskSpacePath, paper_path};

/// `Theta' = eta / (1 + |Y|^2) (Y e_f^T - delta |e_f| Theta)`.
struct NormalizedEMod {
    eta: f64,
    delta: f64,
}

impl LearningLaw for NormalizedEMod {
    fn weight_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        let gain = self.eta / (1.0 + y.iter().map(|v| v * v).sum::<f64>());
        let leak = self.delta * e_f.iter().map(|v| v * v).sum::<f64>().sqrt();
        for (j, &e) in e_f.iter().enumerate() {
            for (i, &yi) in y.iter().enumerate() {
                out[(i, j)] = gain * (yi * e - leak * weights[(i, j)]);
            }
        }
    }
    fn check_dims(&self, _n_basis: usize) -> Result<(), RbfError> {
        Ok(())
    }
}

/// The paper's controller with the law that `law` makes for each part.
fn with_law<L: LearningLaw>(
    law: impl Fn() -> Result<L, Box<dyn Error>>,
) -> Result<Decentralized<NnAdaptive<SeparableGaussian, L>>, Box<dyn Error>> {
    let gains = PaperGains::PAPER;
    let mut parts = Vec::new();
    for joints in [&paper::NN1_JOINTS[..], &paper::NN2_JOINTS[..]] {
        let network = NetworkSpec {
            basis: paper::basis(NetworkInput::Paper.n_inputs(joints.len()))?,
            law: law()?,
            input: NetworkInput::Paper,
            theta_init: 0.0,
        };
        parts.push(paper::part(joints, &gains, true, Some(network))?);
    }
    Ok(Decentralized::new(paper::DOF, parts)?)
}

/// Run `ctrl` on `setup` and return its metrics (last window: 10 s).
fn metrics<C: Controller>(
    setup: &Setup<'_, CylindricalRobot, TaskSpacePath<CylindricalRobot>>,
    ctrl: &mut C,
    cfg: &LoopConfig,
) -> Result<Metrics, Box<dyn Error>> {
    let mut m = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, 10.0);
    let outcome = run_sampled(setup, ctrl, cfg, &mut m)?;
    Ok(m.finish(&outcome))
}

fn main() -> Result<(), Box<dyn Error>> {
    let robot = CylindricalRobot::new(CylindricalParams::paper())?;
    let plant = Plant::ideal(robot.clone())?;
    let path = paper_path(robot.clone());
    let cfg = LoopConfig::paper();
    let setup = Setup::new(&plant, &path, &[0.3, 0.7, 0.1], &[0.0; 3])
        .with_task_space(TaskSpace::forward_kinematics(&robot));
    let emod = || {
        Ok(GradientLaw::e_modification(
            LearningRate::Scalar(0.109),
            0.01,
        )?)
    };
    let normalized = || {
        Ok(NormalizedEMod {
            eta: 5.0,
            delta: 0.01,
        })
    };
    let a = metrics(&setup, &mut with_law(emod)?, &cfg)?;
    let b = metrics(&setup, &mut with_law(normalized)?, &cfg)?;
    println!("RMS task error over the last 10 s (m):   x          y          z");
    for (name, m) in [
        ("paper e-modification", &a),
        ("normalized e-mod (eta = 5)", &b),
    ] {
        let e = &m.task_rms_window;
        println!("{name:<28} {:.3e}  {:.3e}  {:.3e}", e[0], e[1], e[2]);
        assert!(m.completed, "{name} did not complete");
    }
    Ok(())
}

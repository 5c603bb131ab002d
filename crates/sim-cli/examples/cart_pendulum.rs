//! A robot of one's own under the paper's controller: a pendulum on a cart,
//! written here from its Lagrangian, tracks a joint-space path.
//!
//! `cargo run --release -p sim-cli --example cart_pendulum` prints the
//! tracking metrics and writes the figures to `out/cart_pendulum/`.
//!
//! The robot: a cart of mass `M` on a rail (joint `x`, prismatic) carrying a
//! point mass `m` on a massless rod of length `l` (joint `theta`, revolute,
//! 0 hanging down). With `c = cos theta`, `s = sin theta`:
//!
//! ```text
//! M(q) = [[M + m, m l c], [m l c, m l^2]]
//! C    = [[0, -m l s thetad], [0, 0]]        (Christoffel: Mdot - 2C skew)
//! G    = [0, m g l s]                         (V = -m g l c)
//! ```

use std::error::Error;
use std::path::Path;

use adaptive_ctrl::paper::{PaperGains, nn_for};
use robot_model::faer::MatMut;
use robot_model::{Joint, RobotDynamics};
use sim::metrics::MetricsRecorder;
use sim::plant::Plant;
use sim::runner::{LoopConfig, Setup, TaskSpace, run_sampled};
use sim::trajectory::{JointSinusoids, SumOfSinusoids, Wave};
use sim_cli::output::figures::{FigureMeta, write_figures};
use sim_cli::output::timeseries::{Columns, SeriesRecorder};

/// A pendulum on a cart (SI units).
struct CartPendulum {
    /// Cart mass `M` (kg).
    cart: f64,
    /// Bob mass `m` (kg).
    bob: f64,
    /// Rod length `l` (m).
    l: f64,
    /// Gravity (m/s^2).
    g: f64,
}

static JOINTS: [Joint; 2] = [Joint::prismatic("x"), Joint::revolute("theta")];

impl RobotDynamics for CartPendulum {
    fn joints(&self) -> &[Joint] {
        &JOINTS
    }
    fn mass_matrix(&self, q: &[f64], mut out: MatMut<'_, f64>) {
        let mlc = self.bob * self.l * q[1].cos();
        out[(0, 0)] = self.cart + self.bob;
        out[(0, 1)] = mlc;
        out[(1, 0)] = mlc;
        out[(1, 1)] = self.bob * self.l * self.l;
    }
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        out[(0, 1)] = -self.bob * self.l * q[1].sin() * qd[1];
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        out[0] = 0.0;
        out[1] = self.bob * self.g * self.l * q[1].sin();
    }
    fn potential_energy(&self, q: &[f64]) -> f64 {
        -self.bob * self.g * self.l * q[1].cos()
    }
    /// `lambda_min >= det / trace >= M m l^2 / trace`, `lambda_max <= trace`.
    fn mass_bounds(&self) -> (f64, f64) {
        let trace = self.cart + self.bob + self.bob * self.l * self.l;
        (self.cart * self.bob * self.l * self.l / trace, trace)
    }
    /// The diagonal of `M` does not depend on `q`.
    fn mass_diagonal_lower_bounds(&self, out: &mut [f64]) {
        out[0] = self.cart + self.bob;
        out[1] = self.bob * self.l * self.l;
    }
}

/// Where the bob is: `[x + l s, -l c]`.
fn bob_position(r: &CartPendulum, q: &[f64], p: &mut [f64]) {
    p[0] = q[0] + r.l * q[1].sin();
    p[1] = -r.l * q[1].cos();
}

fn main() -> Result<(), Box<dyn Error>> {
    let robot = CartPendulum {
        cart: 1.0,
        bob: 0.2,
        l: 0.5,
        g: 9.81,
    };
    // The sampled-data bound: Ts K / lambda_min(M) < 2 (M is coupled, so
    // its smallest eigenvalue, not its diagonal, sets the limit). With
    // K = 100 and lambda_min >= 0.04 kg m^2, Ts must stay below 0.8 ms.
    let gains = PaperGains::PAPER;
    let ts = 1e-4;
    let ratio = ts * gains.k / robot.mass_bounds().0;
    println!("Ts K / lambda_min(M) <= {ratio:.2} (must be < 2)");
    assert!(ratio < 2.0);

    let plant = Plant::ideal(robot)?;
    // Cart: 0.2 m swings every 5 s; pendulum: 0.4 rad every 3 s, around hanging.
    let path = JointSinusoids::new(vec![
        SumOfSinusoids::single(0.0, 0.2, 5.0, Wave::Sin),
        SumOfSinusoids::single(0.0, 0.4, 3.0, Wave::Sin),
    ])?;
    // The paper's design on this robot: one sub-controller on both joints.
    let mut controller = nn_for(2, &[&[0, 1]], &gains)?;
    let cfg = LoopConfig {
        ts,
        n_samples: 200_000, // 20 s
        ..LoopConfig::paper()
    };
    let space = TaskSpace::new(vec!["x_bob", "y_bob"], bob_position);
    let meta = FigureMeta::new(
        "cart_pendulum",
        plant.robot().joints(),
        space.axis_names(),
        &["nn".to_string()],
        cfg.duration() - 5.0,
    );
    let setup = Setup::new(&plant, &path, &[0.0, 0.0], &[0.0, 0.0]).with_task_space(space);

    let columns = Columns::new(&["x", "theta"], &["x_bob", "y_bob"], &meta.controllers);
    let mut series = SeriesRecorder::new(columns, 100, 2_000);
    let mut metrics = MetricsRecorder::with_window(2, 2, cfg.n_samples, ts, 5.0);
    let outcome = run_sampled(
        &setup,
        &mut controller,
        &cfg,
        &mut (&mut metrics, &mut series),
    )?;
    let m = metrics.finish(&outcome);

    println!("completed: {}, t = {} s", m.completed, m.t_end);
    for (j, joint) in plant.robot().joints().iter().enumerate() {
        let unit = joint.position_unit();
        println!(
            "{:>6}: RMS error {:.3e} {unit} (last 5 s {:.3e}), max |u| {:.2} {}",
            joint.name(),
            m.joint_rms[j],
            m.joint_rms_window[j],
            m.max_abs_u[j],
            joint.effort_unit()
        );
    }
    println!(
        "bob: RMS position error {:.3e} m, {:.3e} m over the last 5 s",
        m.task_rms.iter().map(|e| e * e).sum::<f64>().sqrt(),
        m.task_rms_window.iter().map(|e| e * e).sum::<f64>().sqrt()
    );
    let dir = Path::new("out").join("cart_pendulum");
    std::fs::create_dir_all(&dir)?;
    for file in write_figures(&dir, &series, &meta)? {
        println!("wrote {}", file.display());
    }
    // The adaptive controller must have learnt: the last window tracks
    // better than the whole run.
    if !(m.completed && m.joint_rms_window[1] < m.joint_rms[1]) {
        return Err("the controller did not converge".into());
    }
    Ok(())
}

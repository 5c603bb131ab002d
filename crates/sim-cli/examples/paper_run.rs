//! The paper's 60 s run through the library: robot, path, controller, loop.
//! `cargo run --release -p sim-cli --example paper_run`
use adaptive_ctrl::paper::{PaperVariant, controller};
use robot_model::{CylindricalParams, CylindricalRobot};
use sim::metrics::MetricsRecorder;
use sim::plant::Plant;
use sim::runner::{LoopConfig, Setup, TaskSpace, run_sampled};
use sim::trajectory::paper_path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = CylindricalRobot::new(CylindricalParams::paper())?;
    let plant = Plant::ideal(robot.clone())?;
    let path = paper_path(robot.clone()); // the circle of eqs. 32-34
    let mut nn = controller(PaperVariant::Nn)?; // NN1 on gamma, psi; NN2 on z
    let cfg = LoopConfig::paper(); // Ts = 0.1 ms, RK4, 600,000 samples
    let setup = Setup::new(&plant, &path, &[0.3, 0.7, 0.1], &[0.0; 3])
        .with_task_space(TaskSpace::forward_kinematics(&robot));
    let mut metrics = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, 10.0);
    let outcome = run_sampled(&setup, &mut nn, &cfg, &mut metrics)?;
    let m = metrics.finish(&outcome);
    println!("q(60 s) = {:?}", outcome.q);
    for a in 0..3 {
        let (rms, last) = (m.task_rms[a], m.task_rms_window[a]);
        println!(
            "{}: RMS error {rms:.3e} m, last 10 s {last:.3e} m",
            ["x", "y", "z"][a]
        );
        assert!(last < rms, "the networks learn: the last 10 s track better");
    }
    println!(
        "eps_hat {:?}, |Theta_hat|_F {:?}",
        m.eps_hat_final, m.weight_norm_final
    );
    assert!(m.completed);
    Ok(())
}

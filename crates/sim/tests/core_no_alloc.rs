//! Law checked: after setup, one sample of the sampled-data loop (reference,
//! paper controller, RK4 plant step, metrics recorder) and one sample of the
//! continuous loop perform no heap allocation. A counting global allocator
//! (crate `alloc-count`, installed in this test target) counts allocations made by this thread while the
//! measured code runs; a deliberate allocation shows the counter works.

mod core_support;

use adaptive_ctrl::paper::{PaperVariant, controller};
use core_support::at_rest;
use robot_model::{CylindricalParams, CylindricalRobot};
use sim::metrics::MetricsRecorder;
use sim::plant::{Noise, Plant};
use sim::robot::AnyRobot;
use sim::runner::{ContinuousLoop, LoopConfig, SampledLoop, StepResult};
use sim::trajectory::{AnyTrajectory, paper_path};

use alloc_count::count_allocs;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn paper_setup() -> (Plant<AnyRobot>, AnyTrajectory) {
    let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let plant = Plant::ideal(AnyRobot::Cylindrical(robot.clone())).unwrap();
    (
        plant,
        AnyTrajectory::Task(paper_path(AnyRobot::Cylindrical(robot))),
    )
}

#[test]
fn the_counter_sees_a_deliberate_allocation() {
    let n = count_allocs(|| {
        let v: Vec<f64> = std::hint::black_box(vec![1.0; 16]);
        drop(v);
    });
    assert!(n >= 1, "counter is dead");
}

#[test]
fn one_sampled_step_does_not_allocate() {
    let (plant, path) = paper_setup();
    let mut ctrl = controller(PaperVariant::Nn).unwrap();
    let cfg = LoopConfig::paper();
    let noise = Noise {
        q_std: vec![1e-6; 3],
        qd_std: vec![1e-5; 3],
        seed: 3,
    };
    let mut rec = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, 10.0);
    let mut lp = SampledLoop::new(
        &at_rest(&plant, &path, &[0.3, 0.7, 0.1]).with_noise(Some(&noise)),
        &mut ctrl,
        &cfg,
    )
    .unwrap();
    // Warm-up outside the counted region.
    for _ in 0..10 {
        lp.step(&mut rec).unwrap();
    }
    let n = count_allocs(|| {
        for _ in 0..2_000 {
            assert_eq!(lp.step(&mut rec).unwrap(), StepResult::Sampled);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 2000 samples");
}

#[test]
fn one_continuous_step_does_not_allocate() {
    let (plant, path) = paper_setup();
    let mut ctrl = controller(PaperVariant::Nn).unwrap();
    let cfg = LoopConfig::paper();
    let mut rec = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, 10.0);
    let mut lp =
        ContinuousLoop::new(&at_rest(&plant, &path, &[0.3, 0.7, 0.1]), &mut ctrl, &cfg).unwrap();
    lp.step(&mut rec).unwrap();
    let n = count_allocs(|| {
        for _ in 0..500 {
            assert_eq!(lp.step(&mut rec).unwrap(), StepResult::Sampled);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 500 samples");
}

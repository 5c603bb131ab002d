//! Law checked: the two-thread sampled loop (`SampledLoop::run_pipelined`)
//! allocates only at its start, on either thread: a whole run of ten times
//! as many samples (and chunks) makes exactly as many allocations. The
//! counting global allocator (crate `alloc-count`) counts the whole process
//! here, so this target holds a single test; a deliberate allocation on
//! another thread shows that the counter sees other threads.

mod core_support;

use adaptive_ctrl::paper::{PaperVariant, controller};
use core_support::at_rest;
use robot_model::{CylindricalParams, CylindricalRobot};
use sim::metrics::MetricsRecorder;
use sim::plant::{Noise, Plant};
use sim::robot::AnyRobot;
use sim::runner::{LoopConfig, Pipeline, RunStatus, SampledLoop};
use sim::trajectory::{AnyTrajectory, paper_path};

use alloc_count::count_allocs_all_threads;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn a_pipelined_run_allocates_the_same_whatever_its_length() {
    // The counter sees another thread's allocation.
    let n = count_allocs_all_threads(|| {
        std::thread::scope(|s| {
            s.spawn(|| drop(std::hint::black_box(vec![1.0_f64; 16])));
        });
    });
    assert!(n >= 2, "counter misses other threads ({n})");

    let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let plant = Plant::ideal(AnyRobot::Cylindrical(robot.clone())).unwrap();
    let path = AnyTrajectory::Task(paper_path(AnyRobot::Cylindrical(robot)));
    let noise = Noise {
        q_std: vec![1e-6; 3],
        qd_std: vec![1e-5; 3],
        seed: 3,
    };
    let pipeline = Pipeline {
        chunk: 256,
        depth: 3,
    };
    // Everything a run needs built outside the count; the count covers the
    // loop's own setup (identical for both lengths) and every sample.
    let run = |n_samples: u64| {
        let cfg = LoopConfig {
            n_samples,
            ..LoopConfig::paper()
        };
        let mut ctrl = controller(PaperVariant::Nn).unwrap();
        let mut rec = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, 0.01);
        let mut status = None;
        let allocs = count_allocs_all_threads(|| {
            let lp = SampledLoop::new(
                &at_rest(&plant, &path, &[0.3, 0.7, 0.1]).with_noise(Some(&noise)),
                &mut ctrl,
                &cfg,
            )
            .unwrap();
            status = Some(lp.run_pipelined(&mut rec, &pipeline).unwrap().status);
        });
        assert_eq!(status, Some(RunStatus::Completed));
        allocs
    };
    // Warm-up: one-time initialisations of the process (kernel detection,
    // thread-locals) are not the loop's.
    run(2_000);
    let short = run(2_560);
    let long = run(25_600);
    assert!(short > 0, "the setup allocates: the count is live");
    assert_eq!(
        short, long,
        "{short} allocations for 10 chunks, {long} for 100: samples allocate"
    );
}

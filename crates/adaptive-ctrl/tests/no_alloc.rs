//! Law checked: the hot path does not allocate. `Controller::evaluate`,
//! `evaluate_and_step` (the fused sampled-data step), `project_state` and
//! `summarize` of the paper's decentralized controller
//! (run-time dispatched and statically typed, every variant) perform zero
//! heap allocations, counted by a global allocator that counts only on the
//! measuring thread while a flag is set. The counter is shown to work by a
//! deliberate allocation.

use adaptive_ctrl::paper::{self, PaperVariant};
use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference, Sample};

use alloc_count::count_allocs;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn run_steps<C: Controller>(ctrl: &mut C) -> u64 {
    let mut state = vec![0.0; ctrl.state_len()];
    ctrl.init_state(&mut state);
    let mut rate = vec![0.0; ctrl.state_len()];
    let mut u = [0.0; 3];
    let mut summaries = vec![AdaptiveSummary::default(); ctrl.n_summaries()];
    let q = [0.3, 0.7, 0.1];
    let qd = [0.01, -0.02, 0.0];
    let (rq, rqd, rqdd) = ([0.28, 0.78, 0.0], [0.05, 0.3, 0.03], [-0.1, 0.2, 0.0]);
    count_allocs(|| {
        for k in 0..100 {
            let t = k as f64 * 1e-4;
            ctrl.evaluate(
                t,
                Measurement { q: &q, qd: &qd },
                Reference {
                    q: &rq,
                    qd: &rqd,
                    qdd: &rqdd,
                },
                &state,
                &mut u,
                &mut rate,
            );
            for (s, r) in state.iter_mut().zip(&rate) {
                *s += 1e-4 * r;
            }
            ctrl.project_state(&mut state);
            ctrl.summarize(&state, &mut summaries);
            ctrl.evaluate_and_step(
                &Sample {
                    t,
                    ts: 1e-4,
                    meas: Measurement { q: &q, qd: &qd },
                    reference: Reference {
                        q: &rq,
                        qd: &rqd,
                        qdd: &rqdd,
                    },
                },
                &mut state,
                &mut u,
                &mut rate,
            );
        }
    })
}

#[test]
fn counter_detects_allocation() {
    let n = count_allocs(|| {
        let v = std::hint::black_box(vec![1.0f64; 16]);
        drop(v);
    });
    assert!(n >= 1, "the counting allocator saw no allocation");
}

#[test]
fn paper_controller_step_does_not_allocate() {
    for v in PaperVariant::ALL {
        let mut c = paper::controller(v).unwrap();
        assert_eq!(run_steps(&mut c), 0, "variant {v} allocated");
    }
}

#[test]
fn static_controller_step_does_not_allocate() {
    let mut c = paper::controller_static().unwrap();
    assert_eq!(run_steps(&mut c), 0);
}

#[test]
fn boxed_controller_step_does_not_allocate() {
    let mut c: Box<dyn Controller> = Box::new(paper::controller(PaperVariant::Nn).unwrap());
    assert_eq!(run_steps(&mut c), 0);
}

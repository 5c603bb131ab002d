//! Law checked: the hot path does not allocate. `Controller::evaluate`,
//! `evaluate_and_step` (the fused sampled-data step), `project_state` and
//! `summarize` of the paper's decentralized controller
//! (run-time dispatched and statically typed, every variant) perform zero
//! heap allocations, counted by a global allocator that counts only on the
//! measuring thread while a flag is set. The counter is shown to work by a
//! deliberate allocation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use adaptive_ctrl::paper::{self, PaperVariant};
use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference};

struct Counting;

thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the allocator may run during thread teardown.
    let _ = ACTIVE.try_with(|a| {
        if a.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Number of allocations made by `f` on this thread.
fn count_allocs(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    ACTIVE.with(|a| a.set(true));
    f();
    ACTIVE.with(|a| a.set(false));
    COUNT.with(|c| c.get())
}

fn run_steps<C: Controller>(ctrl: &mut C) -> usize {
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
                t,
                Measurement { q: &q, qd: &qd },
                Reference {
                    q: &rq,
                    qd: &rqd,
                    qdd: &rqdd,
                },
                1e-4,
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

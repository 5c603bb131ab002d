//! Law checked: once warmed up, the CSV time-series recorder writes a row
//! (and skips a non-logged sample) without heap allocation, and so does one
//! sample of the loop built from a scenario file (run-time chosen robot,
//! basis and law). A counting global allocator (this test target only)
//! counts allocations made by this thread while the measured code runs; a
//! deliberate allocation shows the counter works.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use adaptive_ctrl::AdaptiveSummary;
use sim::output::timeseries::{Columns, CsvRecorder};
use sim::record::NullRecorder;
use sim::registry;
use sim::runner::SampledLoop;
use sim::{Recorder, SampleRecord};

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn bump() {
    let _ = ON.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count_allocs(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    f();
    ON.with(|on| on.set(false));
    COUNT.with(|c| c.get())
}

#[test]
fn counter_sees_a_deliberate_allocation() {
    let n = count_allocs(|| {
        let v: Vec<u64> = Vec::with_capacity(16);
        std::hint::black_box(v);
    });
    assert!(n > 0);
}

#[test]
fn csv_row_does_not_allocate() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("io_no_alloc");
    std::fs::create_dir_all(&dir).unwrap();
    let names = vec!["nn1".to_string(), "nn2".to_string()];
    let columns = Columns::new(&["gamma", "psi", "z"], &["x", "y", "z"], &names);
    let mut csv = CsvRecorder::create(&dir.join("t.csv"), columns, 2).unwrap();
    let v = [0.123_456_789_012_345_6, -1.5e-7, 3.0];
    let summaries = [AdaptiveSummary::default(); 2];
    let rec = |k: u64| SampleRecord {
        k,
        n_samples: 1_000_000,
        t: k as f64 * 1e-4,
        q: &v,
        qd: &v,
        q_d: &v,
        qd_d: &v,
        p: &v,
        p_d: &v,
        u: &v,
        summaries: &summaries,
    };
    // Warm up: the line buffer reaches its size.
    for k in 0..10 {
        csv.record(&rec(k)).unwrap();
    }
    let n = count_allocs(|| {
        for k in 10..1010 {
            csv.record(&rec(k)).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 samples");
    assert_eq!(csv.rows(), 505);
    csv.commit().unwrap();
}

#[test]
fn scenario_built_sample_does_not_allocate() {
    for name in [
        "paper",
        "paper-robust",
        "paper-joint-basis",
        "paper-friction",
        "two-link-demo",
    ] {
        let mut built = registry::scenario(name).unwrap().build().unwrap();
        let mut lp = SampledLoop::new(
            &built.plant,
            &mut built.controller,
            &built.trajectory,
            built.noise.as_ref(),
            &built.q0,
            &built.qd0,
            &built.loop_cfg,
        )
        .unwrap();
        let mut null = NullRecorder;
        for _ in 0..10 {
            lp.step(&mut null).unwrap();
        }
        let n = count_allocs(|| {
            for _ in 0..100 {
                lp.step(&mut null).unwrap();
            }
        });
        assert_eq!(n, 0, "{name}: {n} allocations in 100 samples");
    }
}

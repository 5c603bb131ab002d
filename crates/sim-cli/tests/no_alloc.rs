//! Law checked: once warmed up, the CSV time-series recorder writes a row
//! (and skips a non-logged sample), and the progress counter counts it,
//! without heap allocation. A counting global allocator (crate `alloc-count`, installed in this test target)
//! counts allocations made by this thread while the measured code runs; a
//! deliberate allocation shows the counter works.

use std::path::Path;

use adaptive_ctrl::AdaptiveSummary;
use sim::{Recorder, SampleRecord};
use sim_cli::output::timeseries::{Columns, CsvRecorder};
use sim_cli::progress::ProgressCounter;

use alloc_count::count_allocs;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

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
    let csv = CsvRecorder::create(&dir.join("t.csv"), columns, 2).unwrap();
    let counter = ProgressCounter::default();
    let mut rec_pair = (csv, counter.clone());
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
        rec_pair.record(&rec(k)).unwrap();
    }
    let n = count_allocs(|| {
        for k in 10..1010 {
            rec_pair.record(&rec(k)).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 samples");
    let (csv, _) = rec_pair;
    assert_eq!((csv.rows(), counter.get()), (505, 1010));
    csv.commit().unwrap();
}

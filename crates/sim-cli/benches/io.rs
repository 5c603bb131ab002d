//! Speed of the I/O side: validating the paper scenario (including the
//! reference sampled over the whole run), one CSV row, the six figures of a
//! paper run, and `sim run paper` end to end with every output (target
//! <= 1 s).
//!
//! `cargo bench -p sim-cli --bench io -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::path::PathBuf;

use adaptive_ctrl::AdaptiveSummary;
use criterion::{Criterion, criterion_group, criterion_main};
use sim::{Recorder, SampleRecord, registry};
use sim_cli::output::figures::{FigureMeta, write_figures};
use sim_cli::output::timeseries::{Columns, CsvRecorder, SeriesRecorder};
use sim_cli::{RunOptions, run_scenario};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("sim-bench-io-{}", std::process::id()))
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn validate(c: &mut Criterion) {
    let s = registry::scenario("paper").unwrap();
    c.bench_function("io/build_paper_scenario", |b| {
        b.iter(|| black_box(s.build().unwrap()))
    });
}

fn csv_row(c: &mut Criterion) {
    let dir = tmp("csv");
    let names = vec!["nn1".to_string(), "nn2".to_string()];
    let columns = Columns::new(&["gamma", "psi", "z"], &["x", "y", "z"], &names);
    let mut csv = CsvRecorder::create(&dir.join("t.csv"), columns, 1).unwrap();
    let v = [0.282_852_796_128, 0.785_400_188_429, -1.297_974_116_817e-5];
    let summaries = [AdaptiveSummary {
        eps_hat: 1.2207234129,
        weight_norm: 1.4422197425,
    }; 2];
    let mut k = 0u64;
    c.bench_function("io/csv_row", |b| {
        b.iter(|| {
            let s = SampleRecord {
                k,
                n_samples: u64::MAX,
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
            k += 1;
            csv.record(black_box(&s)).unwrap();
        })
    });
}

fn figures(c: &mut Criterion) {
    // A paper-sized series (6,001 rows) of smooth synthetic data.
    let names = vec!["nn1".to_string(), "nn2".to_string()];
    let columns = Columns::new(&["gamma", "psi", "z"], &["x", "y", "z"], &names);
    let mut series = SeriesRecorder::new(columns, 1, 20_000);
    let n = 6001u64;
    for k in 0..n {
        let t = k as f64 * 0.01;
        let q = [
            0.2 + 0.1 * t.sin(),
            0.5 + 0.4 * t.cos(),
            1.3 * (t / 38.0).sin(),
        ];
        let p = [q[0] * q[1].cos(), q[0] * q[1].sin(), q[2]];
        let u = [0.1 * (3.0 * t).sin(), 0.02 * (5.0 * t).cos(), 9.8];
        let summaries = [AdaptiveSummary {
            eps_hat: t / 60.0,
            weight_norm: t / 50.0,
        }; 2];
        let s = SampleRecord {
            k,
            n_samples: n,
            t,
            q: &q,
            qd: &q,
            q_d: &q,
            qd_d: &q,
            p: &p,
            p_d: &p,
            u: &u,
            summaries: &summaries,
        };
        series.record(&s).unwrap();
    }
    let meta = FigureMeta {
        scenario: "bench".into(),
        joints: vec!["gamma".into(), "psi".into(), "z".into()],
        joint_units: vec!["m".into(), "rad".into(), "m".into()],
        torque_units: vec!["N".into(), "N m".into(), "N".into()],
        axes: vec!["x".into(), "y".into(), "z".into()],
        controllers: names,
        fig6_joints: vec![0, 1],
        window_start_t: 50.0,
    };
    let dir = tmp("figures");
    let mut g = c.benchmark_group("io");
    g.sample_size(10);
    g.bench_function("figures_paper_size", |b| {
        b.iter(|| write_figures(&dir, &series, &meta).unwrap())
    });
    g.finish();
}

fn end_to_end(c: &mut Criterion) {
    let s = registry::scenario("paper").unwrap();
    let opts = RunOptions {
        out_dir: Some(tmp("paper")),
        ..RunOptions::default()
    };
    let mut g = c.benchmark_group("io");
    g.sample_size(10);
    g.bench_function("run_paper_end_to_end", |b| {
        b.iter(|| run_scenario(&s, &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, validate, csv_row, figures, end_to_end);
criterion_main!(benches);

//! Throughput of `sim sweep`'s executor (`sim_cli::sweep::run_rows`): the
//! same small study, 8 cases of a 2-s paper run under `nn` with a drawn
//! mass error (160,000 samples in all), on a rayon pool of 1 thread
//! (`sweep/threads-1`) and of 2 threads (`sweep/threads-2`). The ratio of
//! the two is the speed-up from the second core; docs/sweeps.md
//! ("Throughput") has the figures measured and what bounds them.
//!
//! `cargo bench -p sim-cli --bench sweep`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use sim::sweep::Study;
use sim_cli::sweep::{SweepCliError, run_rows};

fn study(cases: u32, duration: f64) -> Study {
    let text = format!(
        "name = \"bench\"\nbase = \"paper\"\ncases = {cases}\nseed = 1\ncontrollers = [\"nn\"]\n\
         [set]\n\"sim.duration\" = {duration:?}\n\"sim.window\" = {:?}\n\
         [[vary]]\npath = \"plant.mass_scale\"\ndist = \"uniform\"\nlo = 0.9\nhi = 1.1\n",
        duration / 2.0
    );
    Study::from_toml_str(&text, Path::new("."), "bench.toml").unwrap()
}

fn bench_study(c: &mut Criterion, group: &str, study: &Study) {
    let rows: Vec<(u64, usize)> = (0..study.cases()).map(|i| (i, 0)).collect();
    let mut g = c.benchmark_group(group);
    g.sample_size(20);
    for jobs in [1, 2] {
        g.bench_function(format!("threads-{jobs}"), |b| {
            b.iter(|| {
                let mut n = 0;
                let all = run_rows(study, &rows, jobs, None, |row| {
                    black_box(row);
                    n += 1;
                    Ok::<(), SweepCliError>(())
                })
                .unwrap();
                assert!(all && n == rows.len());
            })
        });
    }
    g.finish();
}

fn sweep(c: &mut Criterion) {
    bench_study(c, "sweep", &study(8, 2.0));
}

criterion_group!(benches, sweep);
criterion_main!(benches);

//! Law checked: once warmed up, one sample of the loop built from a
//! scenario file (run-time chosen robot, basis and law) does not allocate. A counting global allocator (crate `alloc-count`, installed in this test target)
//! counts allocations made by this thread while the measured code runs; a
//! deliberate allocation shows the counter works.

use sim::record::NullRecorder;
use sim::registry;
use sim::runner::SampledLoop;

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
fn scenario_built_sample_does_not_allocate() {
    for name in [
        "paper",
        "paper-robust",
        "paper-joint-basis",
        "paper-friction",
        "two-link-demo",
    ] {
        let mut built = registry::scenario(name).unwrap().build().unwrap();
        let (setup, controller, cfg) = built.parts();
        let mut lp = SampledLoop::new(&setup, controller, cfg).unwrap();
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

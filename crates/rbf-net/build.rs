//! Sets `cfg(vector_cpu)` when this machine can run the AVX2 + FMA kernels
//! (a native x86-64 build on a CPU with both), so that the tests comparing
//! the vector and the portable code are skipped, not passed, where the
//! vector side cannot run. `adaptive-ctrl` and `sim` use this script too.

fn main() {
    // Runs once per target (the CPU it probes does not change).
    println!("cargo::rerun-if-env-changed=TARGET");
    println!("cargo::rustc-check-cfg=cfg(vector_cpu)");
    let native = std::env::var("HOST").ok() == std::env::var("TARGET").ok();
    #[cfg(target_arch = "x86_64")]
    if native && is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        println!("cargo::rustc-cfg=vector_cpu");
    }
    let _ = native;
}

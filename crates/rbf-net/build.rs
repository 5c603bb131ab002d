//! Sets `cfg(vector_cpu)` when this machine can run the AVX2 + FMA kernels
//! (a native x86-64 build on a CPU with both), so that the tests comparing
//! the vector and the portable code are skipped, not passed, where the
//! vector side cannot run.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rustc-check-cfg=cfg(vector_cpu)");
    let native = std::env::var("HOST").ok() == std::env::var("TARGET").ok();
    #[cfg(target_arch = "x86_64")]
    if native && is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        println!("cargo::rustc-cfg=vector_cpu");
    }
    let _ = native;
}

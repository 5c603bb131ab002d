//! Law checked: with `Counting` installed, `count_allocs` counts exactly the
//! allocations of its closure on the calling thread: a deliberate `Vec`
//! allocation and a `realloc` are seen, allocation-free code counts 0,
//! another thread's allocations are not seen, and nested calls compose.

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

use alloc_count::count_allocs;
use std::hint::black_box;

#[test]
fn counts_a_deliberate_allocation_and_a_realloc() {
    let n = count_allocs(|| {
        let mut v: Vec<f64> = Vec::with_capacity(1);
        v.push(1.0);
        v.reserve(1000);
        black_box(&v);
    });
    assert_eq!(n, 2, "one alloc and one realloc");
}

#[test]
fn allocation_free_code_counts_zero() {
    let mut a = [0.0f64; 64];
    let n = count_allocs(|| {
        for (i, x) in a.iter_mut().enumerate() {
            *x = (i as f64).sqrt();
        }
        black_box(&a);
    });
    assert_eq!(n, 0);
}

#[test]
fn other_threads_are_not_counted() {
    let n = count_allocs(|| {
        std::thread::scope(|s| {
            s.spawn(|| black_box(vec![0u8; 4096]));
        });
    });
    // Spawning may allocate on this thread (thread handle, closure box);
    // the 4 KiB vector of the other thread must not be among them, so the
    // count equals that of an empty spawned closure.
    let empty = count_allocs(|| {
        std::thread::scope(|s| {
            s.spawn(|| black_box(0u8));
        });
    });
    assert_eq!(n, empty);
}

#[test]
fn nested_calls_compose() {
    let mut inner = 0;
    let outer = count_allocs(|| {
        black_box(vec![1u8; 8]);
        inner = count_allocs(|| {
            black_box(vec![2u8; 8]);
        });
    });
    assert_eq!((inner, outer), (1, 2));
}

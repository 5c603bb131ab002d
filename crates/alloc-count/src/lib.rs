//! # alloc-count
//!
//! A counting global allocator for the workspace's no-allocation tests
//! ("the hot loop does not allocate, and a test proves it"): one
//! implementation shared by every crate's test targets.
//!
//! **Key design decision:** counting is per thread and only while a
//! [`count_allocs`] closure runs, so tests running in parallel in one test
//! binary (cargo runs them on several threads) never see each other's
//! allocations; the allocator itself forwards every call unchanged to the
//! system allocator. Code that starts threads of its own is measured with
//! [`count_allocs_all_threads`] instead, which counts the whole process (a
//! test target of its own, with one test).
//!
//! A test target installs it once and then measures closures:
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: alloc_count::Counting = alloc_count::Counting;
//!
//! let n = alloc_count::count_allocs(|| hot_loop_step());
//! assert_eq!(n, 0);
//! ```
//!
//! Without the `#[global_allocator]` line nothing is counted, so every test
//! target should also show that the counter can fail (a deliberate
//! allocation must be counted); [`count_allocs`] of a `Vec` allocation is the
//! usual check.
#![deny(missing_docs)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// Every allocation of the process, on any thread (for
/// [`count_allocs_all_threads`]).
static ALL: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

/// Count one allocation if this thread is measuring. `try_with`: the
/// allocator may run while the thread's locals are being torn down.
fn note() {
    ALL.fetch_add(1, Ordering::Relaxed);
    let _ = ON.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

/// The counting allocator: [`System`] plus a per-thread count of `alloc`,
/// `alloc_zeroed` and `realloc` calls made inside [`count_allocs`]
/// (deallocations are free).
#[derive(Debug, Clone, Copy, Default)]
pub struct Counting;

// SAFETY: every method forwards to the system allocator with the caller's
// arguments; the counting touches only thread-local `Cell`s and a static
// atomic, and never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Run `f` and return the number of allocations it made on this thread
/// (0 unless [`Counting`] is the global allocator). Calls may nest; the
/// inner one counts its own closure only, the outer one everything.
pub fn count_allocs(f: impl FnOnce()) -> u64 {
    let was_on = ON.with(|on| on.replace(true));
    let before = COUNT.with(Cell::get);
    f();
    let after = COUNT.with(Cell::get);
    ON.with(|on| on.set(was_on));
    after - before
}

/// Run `f` and return the number of allocations the whole process made
/// meanwhile, on every thread: for code that starts threads of its own (0
/// unless [`Counting`] is the global allocator). Other threads count too, so
/// a test target that uses it should hold a single test (the harness's
/// threads are then idle) and print nothing inside `f`.
pub fn count_allocs_all_threads(f: impl FnOnce()) -> u64 {
    let before = ALL.load(Ordering::SeqCst);
    f();
    ALL.load(Ordering::SeqCst) - before
}

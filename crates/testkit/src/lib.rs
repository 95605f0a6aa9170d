//! Test helpers shared by srdqn's crates: for now, a global allocator that counts the
//! allocations of the current thread, to prove that a hot path allocates nothing.
//!
//! It is **not** for production code: only test binaries install it, each with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;
//! ```
//!
//! and then measure with [`allocations_in`] or [`allocations`]. Counts are per thread, so
//! tests running in parallel in one binary do not see each other's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // `const` initialisation: reading the counter never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting `alloc` and `realloc` calls per thread.
pub struct CountingAllocator;

fn count() {
    // `try_with`: during thread teardown the counter may be gone; the allocation still happens.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator; the only addition is a
// thread-local counter update, which itself never allocates (const-initialised `Cell`).
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations made by this thread so far (0 unless [`CountingAllocator`] is installed).
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// Allocations this thread makes while running `f`.
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = allocations();
    f();
    allocations() - before
}

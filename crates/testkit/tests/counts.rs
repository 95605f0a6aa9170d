//! The counter sees allocations, and only this thread's.

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

use srdqn_testkit::allocations_in;

#[test]
fn counts_allocations_and_nothing_else() {
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u64; 100]))) >= 1);
    let mut v = Vec::with_capacity(8);
    assert_eq!(allocations_in(|| v.extend_from_slice(&[1u8, 2, 3])), 0);
    // Another thread's allocations are not counted here.
    let n = allocations_in(|| {
        let other = std::thread::spawn(|| {
            for k in 0..1000 {
                drop(std::hint::black_box(vec![0u8; k + 1]));
            }
        });
        other.join().unwrap();
    });
    assert!(
        n < 100,
        "spawning costs this thread a few allocations; the other's 1000 are not counted: {n}"
    );
}

//! The per-step path allocates nothing: stepping, counterfactual experiences and shaping terms,
//! counted by a global allocator (its own test binary).

use srdqn_rm::{Labels, RewardMachine};

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

#[test]
fn step_counterfactuals_and_shaping_allocate_nothing() {
    let rm = RewardMachine::parse("t3.txt", include_str!("data/t3.txt")).unwrap();
    let phi = rm.potentials(0.9).unwrap();
    let before = srdqn_testkit::allocations();
    let mut u = rm.initial();
    let mut total = 0.0;
    let mut state = 12345u64;
    for _ in 0..10_000 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let labels = Labels::from_bits(1 << ((state >> 33) % 8));
        for c in rm.counterfactuals(labels) {
            total += c.reward() + phi.shaping(c.from, c.next(), 0.95);
        }
        let t = rm.step(u, labels);
        total += phi.shaping(u, t.next(u), 0.95);
        u = match t.next(u) {
            Some(next) if !t.is_done() => next,
            _ => rm.initial(),
        };
    }
    assert_eq!(srdqn_testkit::allocations() - before, 0);
    assert!(total.is_finite());
}

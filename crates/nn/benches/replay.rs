//! Replay sampling benchmark: a batch of 32 DoorKey transitions (147-byte observations) from a
//! full buffer. `cargo bench -p srdqn-nn --bench replay`.

use divan::Bencher;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use srdqn_nn::{ReplayBatch, ReplayBuffer};

fn main() {
    divan::main();
}

#[divan::bench(args = [100_000, 1_000_000])]
fn sample_32(bencher: Bencher, capacity: usize) {
    let mut buf = ReplayBuffer::new(147, capacity).unwrap();
    let mut obs = [0u8; 147];
    buf.start_episode(&obs).unwrap();
    for t in 0..capacity + capacity / 10 {
        obs[t % 147] = obs[t % 147].wrapping_add(1);
        let done = t % 100 == 99;
        buf.push(t % 7, 0.0, &obs, done, false).unwrap();
        if done {
            buf.start_episode(&obs).unwrap();
        }
    }
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    let mut batch = ReplayBatch::new(32, 147);
    bencher.bench_local(|| buf.sample(&mut rng, &mut batch).unwrap());
}

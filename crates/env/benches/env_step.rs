//! Steps per second with uniformly random actions and auto-reset, the observation encoded every
//! step (as a training loop uses the environment). Run: `cargo bench -p srdqn-env`.

use divan::Bencher;
use rand::{RngExt, SeedableRng};
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment, OfficeWorld, OfficeWorldConfig};

fn main() {
    divan::main();
}

/// Steps per iteration: large enough that resets are amortised as in training.
const STEPS: usize = 10_000;

fn run(bencher: Bencher, mut env: impl Environment) {
    let mut obs = vec![0u8; env.spec().obs_len()];
    let n = env.spec().num_actions();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    env.reset(Some(0), &mut obs);
    bencher
        .counter(divan::counter::ItemsCount::new(STEPS))
        .bench_local(|| {
            for _ in 0..STEPS {
                let step = env.step(rng.random_range(0..n), &mut obs);
                if step.done() {
                    env.reset(None, &mut obs);
                }
            }
            divan::black_box(&obs);
        });
}

#[divan::bench(args = [5, 8, 16])]
fn doorkey(bencher: Bencher, size: usize) {
    let env = DoorKey::new(DoorKeyConfig {
        size,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    run(bencher, env);
}

#[divan::bench(args = [2, 4])]
fn doorkey_8x8_keys(bencher: Bencher, n_keys: usize) {
    let env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys,
        actions: ActionSet::Paper,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    run(bencher, env);
}

#[divan::bench]
fn officeworld(bencher: Bencher) {
    run(
        bencher,
        OfficeWorld::new(OfficeWorldConfig::default()).unwrap(),
    );
}

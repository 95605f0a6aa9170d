//! Environment throughput with uniformly random actions and auto-reset, the observation encoded
//! every step. Prints one line per environment: `name steps_per_second ns_per_step`.
//! Used by `bench/env_vs_minigrid.sh`, which times MiniGrid the same way in the same run.
//!
//! `cargo run --release -p srdqn-env --example throughput [STEPS]`

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use srdqn_env::{
    DoorKey, DoorKeyConfig, Environment, FamilyEnv, MiniGridId, OfficeWorld, OfficeWorldConfig,
};

fn measure(name: &str, env: &mut dyn Environment, steps: usize) {
    let mut obs = vec![0u8; env.spec().obs_len()];
    let n = env.spec().num_actions();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    env.reset(Some(0), &mut obs);
    let mut checksum = 0u64;
    let start = Instant::now();
    for _ in 0..steps {
        let step = env.step(rng.random_range(0..n), &mut obs);
        checksum = checksum.wrapping_add(obs[20] as u64);
        if step.done() {
            env.reset(None, &mut obs);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "{name} {:.0} {:.1} (checksum {checksum})",
        steps as f64 / seconds,
        seconds * 1e9 / steps as f64
    );
}

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5_000_000);
    for size in [5, 8, 16] {
        let mut env = DoorKey::new(DoorKeyConfig {
            size,
            ..DoorKeyConfig::default()
        })
        .expect("valid config");
        measure(&format!("DoorKey-{size}x{size}"), &mut env, steps);
    }
    for id in MiniGridId::ALL {
        // MiniGrid's seven actions, as MiniGrid's own environments sample them.
        let mut env = FamilyEnv::new(id);
        measure(id.name(), &mut env, steps);
    }
    let mut office = OfficeWorld::new(OfficeWorldConfig::default()).expect("paper map");
    measure("OfficeWorld-DeliverCoffee", &mut office, steps);
}

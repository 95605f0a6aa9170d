//! Times the pieces of one DQN step on DoorKey-8x8-sized inputs (147 → 64 → 64 → 5).
//! `cargo run --release -p srdqn-dqn --example train_step_timing`
use std::time::Instant;

use rand::SeedableRng;
use srdqn_nn::{
    Adam, AdamConfig, Discount, NetConfig, QNetwork, ReplayBatch, ReplayBuffer, td_targets,
};

fn main() {
    srdqn_nn::flush_denormals();
    let cfg = NetConfig::mlp(147, 5);
    let mut online = QNetwork::new(&cfg, 0).unwrap();
    let mut target = online.clone();
    let mut adam = Adam::new(online.num_params(), AdamConfig::default());
    let mut buffer = ReplayBuffer::new(147, 10_000).unwrap();
    buffer.start_episode(&[1u8; 147]).unwrap();
    for t in 0..5000u32 {
        buffer
            .push((t % 5) as usize, 0.5, &[(t % 11) as u8; 147], false, false)
            .unwrap();
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    let mut batch = ReplayBatch::new(32, 147);
    let mut targets = vec![0.0; 32];
    let n = 5000;
    let t0 = Instant::now();
    for _ in 0..n {
        online.act_greedy(&[3u8; 147]).unwrap();
    }
    let act = t0.elapsed().as_secs_f64() / n as f64;
    let t0 = Instant::now();
    for _ in 0..n {
        buffer.sample(&mut rng, &mut batch).unwrap();
    }
    let sample = t0.elapsed().as_secs_f64() / n as f64;
    let t0 = Instant::now();
    for _ in 0..n {
        let next_q = target.forward(&batch.next_obs).unwrap();
        td_targets(
            next_q,
            5,
            &batch.rewards,
            &batch.terminated,
            Discount::Fixed(0.99),
            &mut targets,
        )
        .unwrap();
    }
    let fwd = t0.elapsed().as_secs_f64() / n as f64;
    let t0 = Instant::now();
    for _ in 0..n {
        online
            .train_step(&mut adam, &batch.obs, &batch.actions, &targets, Some(10.0))
            .unwrap();
    }
    let train = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "act {:.1} us, sample {:.1} us, target forward {:.1} us, train step {:.1} us",
        act * 1e6,
        sample * 1e6,
        fwd * 1e6,
        train * 1e6
    );
}

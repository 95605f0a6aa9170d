//! Network benchmarks, one thread, batch 32: acting on one observation, a target-network
//! forward pass, a full train step (forward + Huber TD loss + backward + clipping + Adam), and
//! Adam on denormal moments with and without flush-to-zero.
//!
//! `cargo bench -p srdqn-nn --bench nn` (built-in GEMM) and
//! `cargo bench -p srdqn-nn --bench nn --features matrixmultiply` (matrixmultiply 0.3).

use divan::Bencher;
use srdqn_nn::{Adam, AdamConfig, NetConfig, QNetwork};

fn main() {
    eprintln!("GEMM: {}", srdqn_nn::kernel_name());
    divan::main();
}

const BATCH: usize = 32;

#[derive(Debug)]
enum Net {
    Mlp64,
    Mlp256,
    Cnn,
}

impl Net {
    fn config(&self) -> NetConfig {
        match self {
            Net::Mlp64 => NetConfig::mlp(147, 7),
            Net::Mlp256 => NetConfig::mlp(147, 7).with_hidden(vec![256, 256]),
            Net::Cnn => NetConfig::minigrid_cnn(7),
        }
    }
}

const NETS: [Net; 3] = [Net::Mlp64, Net::Mlp256, Net::Cnn];

/// DoorKey-like observations: object, colour and state codes.
fn observations(n: usize) -> Vec<u8> {
    (0..n * 147)
        .map(|i| match i % 3 {
            0 => (i * 7 % 11) as u8,
            1 => (i * 5 % 6) as u8,
            _ => (i % 3) as u8,
        })
        .collect()
}

#[divan::bench(args = NETS)]
fn act(bencher: Bencher, net: &Net) {
    srdqn_nn::flush_denormals();
    let mut q = QNetwork::new(&net.config(), 0).unwrap();
    let obs = observations(1);
    bencher.bench_local(|| q.act_greedy(divan::black_box(&obs)).unwrap());
}

#[divan::bench(args = NETS)]
fn target_forward(bencher: Bencher, net: &Net) {
    srdqn_nn::flush_denormals();
    let mut q = QNetwork::new(&net.config(), 0).unwrap();
    let obs = observations(BATCH);
    bencher.bench_local(|| q.forward(divan::black_box(&obs)).unwrap()[0]);
}

#[divan::bench(args = NETS)]
fn train_step(bencher: Bencher, net: &Net) {
    srdqn_nn::flush_denormals();
    let mut q = QNetwork::new(&net.config(), 0).unwrap();
    let mut adam = Adam::new(q.num_params(), AdamConfig::default());
    let obs = observations(BATCH);
    let actions: Vec<usize> = (0..BATCH).map(|i| i % 7).collect();
    let targets: Vec<f32> = (0..BATCH).map(|i| (i % 5) as f32 * 0.3).collect();
    bencher.bench_local(|| {
        q.train_step(
            &mut adam,
            &obs,
            &actions,
            divan::black_box(&targets),
            Some(10.0),
        )
        .unwrap()
    });
}

/// Adam on the MLP 147→64→64→7 parameters with denormal moments and zero gradients (what dead
/// ReLUs produce), with and without FTZ/DAZ.
#[divan::bench(args = [false, true])]
fn adam_denormal(bencher: Bencher, flush: bool) {
    let prev = srdqn_nn::set_flush_denormals(flush);
    let n = QNetwork::new(&NetConfig::mlp(147, 7), 0)
        .unwrap()
        .num_params();
    let params = vec![0.01f32; n];
    let grads = vec![0.0f32; n];
    let mut adam = Adam::new(n, AdamConfig::default());
    // Bring the moments into the denormal range (1e-39 < f32::MIN_POSITIVE).
    let mut p = params.clone();
    let g = vec![1e-39f32 / 0.1; n];
    srdqn_nn::set_flush_denormals(false);
    adam.step(&mut p, &g);
    srdqn_nn::set_flush_denormals(flush);
    bencher
        .with_inputs(|| (params.clone(), adam.clone()))
        .bench_local_refs(|(p, a)| a.step(p, &grads));
    srdqn_nn::set_flush_denormals(prev);
}

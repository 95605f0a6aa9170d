//! Hot paths allocate nothing in steady state: a counting global allocator (per thread, so
//! parallel tests do not disturb each other) counts allocations during the measured calls.
//! Skipped with the `matrixmultiply` feature, whose GEMM allocates on every call.
#![cfg(not(feature = "matrixmultiply"))]

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use srdqn_nn::{
    Adam, AdamConfig, Discount, NetConfig, QNetwork, ReplayBatch, ReplayBuffer, double_td_targets,
    td_targets,
};

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

use srdqn_testkit::allocations_in;

#[test]
fn the_counter_counts() {
    let n = allocations_in(|| {
        let v: Vec<u64> = std::hint::black_box(vec![1, 2, 3]);
        drop(v);
    });
    assert_eq!(n, 1);
}

/// A DQN iteration: act, sample, target forward, targets, train step, target update.
fn dqn_iteration_allocates_nothing(cfg: NetConfig) {
    let batch = 32;
    let obs_len = cfg.obs_len;
    let a = cfg.n_actions;
    let mut online = QNetwork::new(&cfg, 1).unwrap();
    let mut target = online.clone();
    let mut adam = Adam::new(online.num_params(), AdamConfig::default());
    let mut buffer = ReplayBuffer::new(obs_len, 500).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(2);
    let mut sample = ReplayBatch::new(batch, obs_len);
    let mut targets = vec![0.0f32; batch];
    let mut next_online = vec![0.0f32; batch * a];
    let mut obs = vec![0u8; obs_len];
    buffer.start_episode(&obs).unwrap();
    let mut step = |t: usize,
                    online: &mut QNetwork,
                    target: &mut QNetwork,
                    adam: &mut Adam,
                    buffer: &mut ReplayBuffer| {
        let action = online.act_greedy(&obs).unwrap();
        for (i, o) in obs.iter_mut().enumerate() {
            *o = ((t * 7 + i) % 11) as u8;
        }
        let done = t % 9 == 8;
        buffer.push(action, 0.5, &obs, done, false).unwrap();
        if done {
            buffer.start_episode(&obs).unwrap();
        }
        buffer.sample(&mut rng, &mut sample).unwrap();
        next_online.copy_from_slice(online.forward(&sample.next_obs).unwrap());
        let next_q = target.forward(&sample.next_obs).unwrap();
        td_targets(
            next_q,
            a,
            &sample.rewards,
            &sample.terminated,
            Discount::Fixed(0.99),
            &mut targets,
        )
        .unwrap();
        double_td_targets(
            next_q,
            &next_online,
            a,
            &sample.rewards,
            &sample.terminated,
            Discount::Fixed(0.99),
            &mut targets,
        )
        .unwrap();
        let stats = online
            .train_step(adam, &sample.obs, &sample.actions, &targets, Some(10.0))
            .unwrap();
        assert!(stats.loss.is_finite());
        target.polyak_update(online, 0.005).unwrap();
        if t.is_multiple_of(5) {
            target.copy_params_from(online).unwrap();
        }
    };
    for t in 0..40 {
        step(t, &mut online, &mut target, &mut adam, &mut buffer);
    }
    let n = allocations_in(|| {
        for t in 40..240 {
            step(t, &mut online, &mut target, &mut adam, &mut buffer);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 200 steady-state DQN iterations");
}

#[test]
fn mlp_steady_state_allocates_nothing() {
    dqn_iteration_allocates_nothing(NetConfig::mlp(147, 7));
}

#[test]
fn dueling_mlp_steady_state_allocates_nothing() {
    dqn_iteration_allocates_nothing(NetConfig::mlp(147, 7).with_dueling(true));
}

#[test]
fn one_hot_mlp_steady_state_allocates_nothing() {
    // The iteration's observations take values up to 10 in every entry.
    dqn_iteration_allocates_nothing(NetConfig::mlp(147, 7).with_one_hot(vec![10; 147]));
}

#[test]
fn cnn_steady_state_allocates_nothing() {
    dqn_iteration_allocates_nothing(NetConfig::minigrid_cnn(7).with_dueling(true));
}

#[test]
fn buffers_grow_only_for_a_larger_batch() {
    let mut net = QNetwork::new(&NetConfig::mlp(10, 3), 0).unwrap();
    let x = vec![1u8; 10 * 8];
    let bigger = vec![1u8; 10 * 9];
    net.forward(&x).unwrap();
    assert_eq!(allocations_in(|| assert!(net.forward(&x[..40]).is_ok())), 0);
    assert!(allocations_in(|| assert!(net.forward(&bigger).is_ok())) > 0);
    assert_eq!(allocations_in(|| assert!(net.forward(&bigger).is_ok())), 0);
}

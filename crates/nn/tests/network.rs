//! Construction, initialisation, determinism, target updates, serialisation, denormals.

use srdqn_nn::{Adam, AdamConfig, Arch, NetConfig, NnError, QNetwork, decode_into, encode, polyak};

fn batch(obs_len: usize, n: usize) -> Vec<u8> {
    (0..obs_len * n).map(|i| (i * 31 % 11) as u8).collect()
}

#[test]
fn same_seed_same_weights_bit_for_bit() {
    for cfg in [
        NetConfig::mlp(147, 7),
        NetConfig::minigrid_cnn(7).with_dueling(true),
    ] {
        let a = QNetwork::new(&cfg, 42).unwrap();
        let b = QNetwork::new(&cfg, 42).unwrap();
        let c = QNetwork::new(&cfg, 43).unwrap();
        let bits = |n: &QNetwork| n.params().iter().map(|p| p.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(bits(&a), bits(&c));
    }
}

#[test]
fn training_is_deterministic() {
    let cfg = NetConfig::minigrid_cnn(7);
    let obs = batch(147, 32);
    let actions: Vec<usize> = (0..32).map(|i| i % 7).collect();
    let targets: Vec<f32> = (0..32).map(|i| i as f32 * 0.1).collect();
    let run = || {
        let mut net = QNetwork::new(&cfg, 5).unwrap();
        let mut adam = Adam::new(net.num_params(), AdamConfig::default());
        for _ in 0..5 {
            net.train_step(&mut adam, &obs, &actions, &targets, Some(10.0))
                .unwrap();
        }
        net.params().to_vec()
    };
    assert_eq!(run(), run());
}

#[test]
fn init_follows_pytorch_default_bounds() {
    let net = QNetwork::new(&NetConfig::minigrid_cnn(7).with_hidden(vec![64]), 3).unwrap();
    let names: Vec<&str> = net.param_info().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "conv0.weight",
            "conv0.bias",
            "conv1.weight",
            "conv1.bias",
            "conv2.weight",
            "conv2.bias",
            "linear0.weight",
            "linear0.bias",
            "head.weight",
            "head.bias"
        ]
    );
    let fans = [12, 12, 64, 64, 128, 128, 64, 64, 64, 64];
    for (info, fan) in net.param_info().iter().zip(fans) {
        let bound = 1.0 / (fan as f32).sqrt();
        let v = &net.params()[info.offset..info.offset + info.len];
        let max = v.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        assert!(max <= bound, "{}: max {max} > {bound}", info.name);
        if info.len >= 64 {
            // Uniform on (−b, b): the largest of n draws is near b, the mean near 0.
            assert!(
                max > 0.8 * bound,
                "{}: max {max} vs bound {bound}",
                info.name
            );
            let mean = v.iter().sum::<f32>() / v.len() as f32;
            assert!(mean.abs() < 0.2 * bound, "{}: mean {mean}", info.name);
        }
    }
    assert_eq!(
        net.num_params(),
        16 * 12 + 16 + 32 * 64 + 32 + 64 * 128 + 64 + 64 * 64 + 64 + 7 * 64 + 7
    );
}

#[test]
fn bad_configs_and_inputs_are_errors() {
    assert!(QNetwork::new(&NetConfig::mlp(0, 7), 0).is_err());
    assert!(QNetwork::new(&NetConfig::mlp(10, 0), 0).is_err());
    assert!(QNetwork::new(&NetConfig::mlp(10, 3).with_hidden(vec![4, 0]), 0).is_err());
    let small = NetConfig {
        arch: Arch::MinigridCnn {
            height: 6,
            width: 7,
            channels: 3,
            hidden: vec![],
        },
        obs_len: 126,
        n_actions: 3,
        dueling: false,
        scale: 1.0,
        one_hot: None,
    };
    assert!(matches!(
        QNetwork::new(&small, 0),
        Err(NnError::InvalidConfig(_))
    ));
    let mut wrong_len = NetConfig::minigrid_cnn(7);
    wrong_len.obs_len = 100;
    assert!(QNetwork::new(&wrong_len, 0).is_err());

    let mut net = QNetwork::new(&NetConfig::mlp(10, 3), 0).unwrap();
    assert!(matches!(
        net.forward(&[0u8; 15]),
        Err(NnError::Length { .. })
    ));
    assert!(net.forward(&[]).is_err());
    assert!(net.q_values_one(&[0u8; 20]).is_err());
    let mut adam = Adam::new(net.num_params(), AdamConfig::default());
    let obs = [0u8; 20];
    assert!(matches!(
        net.train_step(&mut adam, &obs, &[0, 3], &[0.0, 0.0], None),
        Err(NnError::ActionOutOfRange {
            row: 1,
            action: 3,
            ..
        })
    ));
    assert!(
        net.train_step(&mut adam, &obs, &[0], &[0.0, 0.0], None)
            .is_err()
    );
    let mut other_adam = Adam::new(5, AdamConfig::default());
    assert!(
        net.train_step(&mut other_adam, &obs, &[0, 1], &[0.0, 0.0], None)
            .is_err()
    );
    let other = QNetwork::new(&NetConfig::mlp(10, 4), 0).unwrap();
    assert!(net.copy_params_from(&other).is_err());
    assert!(net.polyak_update(&other, 0.5).is_err());
}

#[test]
fn scale_multiplies_the_input() {
    let cfg = NetConfig::mlp(6, 2).with_hidden(vec![4]);
    let mut a = QNetwork::new(&cfg.clone().with_scale(0.5), 9).unwrap();
    let x = [2u8, 4, 6, 8, 10, 0];
    let qa = a.forward(&x).unwrap().to_vec();
    let xf: Vec<f32> = x.iter().map(|&v| v as f32 * 0.5).collect();
    assert_eq!(a.forward_f32(&xf).unwrap(), &qa[..]);
    let mut b = QNetwork::new(&cfg, 9).unwrap();
    assert_ne!(b.forward(&x).unwrap(), &qa[..]);
}

#[test]
fn act_path_matches_batch_path() {
    let mut net = QNetwork::new(&NetConfig::mlp(147, 7).with_hidden(vec![256, 256]), 1).unwrap();
    let obs = batch(147, 8);
    let q = net.forward(&obs).unwrap().to_vec();
    for (b, row) in obs.chunks(147).enumerate() {
        let q1 = net.q_values_one(row).unwrap().to_vec();
        for (x, y) in q1.iter().zip(&q[b * 7..b * 7 + 7]) {
            assert!((x - y).abs() <= 1e-5 * y.abs().max(1.0), "{x} vs {y}");
        }
        let best = net.act_greedy(row).unwrap();
        assert!(q1.iter().all(|&v| v <= q1[best]));
    }
}

#[test]
fn target_updates() {
    let cfg = NetConfig::mlp(8, 3);
    let online = QNetwork::new(&cfg, 1).unwrap();
    let mut target = QNetwork::new(&cfg, 2).unwrap();
    let before = target.params().to_vec();
    target.polyak_update(&online, 0.25).unwrap();
    for ((t, b), o) in target.params().iter().zip(&before).zip(online.params()) {
        assert_eq!(*t, b * 0.75 + 0.25 * o);
    }
    target.polyak_update(&online, 1.0).unwrap();
    assert_eq!(target.params(), online.params());
    let mut t2 = QNetwork::new(&cfg, 3).unwrap();
    t2.copy_params_from(&online).unwrap();
    assert_eq!(t2.params(), online.params());
    let mut v = vec![1.0f32, 2.0];
    polyak(&mut v, &[3.0, 4.0], 0.5);
    assert_eq!(v, [2.0, 3.0]);
}

/// The row-aware norm must give `grad_norm`'s bits whenever the unflagged rows are zero,
/// whatever the block's offset, row length and the vector's tail.
#[test]
fn the_norm_over_flagged_rows_is_the_full_norm_bit_for_bit() {
    let mut state = 0x9e37_79b9_u32;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    };
    for (offset, row_len, rows, after) in [
        (0, 64, 40, 195),
        (5, 7, 30, 3),
        (16, 16, 9, 0),
        (3, 1, 50, 17),
    ] {
        let len = offset + row_len * rows + after;
        let touched: Vec<bool> = (0..rows).map(|_| next() % 3 == 0).collect();
        let grads: Vec<f32> = (0..len)
            .map(|i| {
                let in_block = (offset..offset + row_len * rows).contains(&i);
                if in_block && !touched[(i - offset) / row_len] {
                    0.0
                } else {
                    (next() % 20_001) as f32 / 1000.0 - 10.0
                }
            })
            .collect();
        let marked: Vec<u32> = (0..rows as u32).filter(|&r| touched[r as usize]).collect();
        let lazy = srdqn_nn::LazyRows {
            offset,
            row_len,
            table_rows: rows,
            rows: &marked,
        };
        let full = srdqn_nn::grad_norm(&grads);
        assert!(full > 0.0);
        assert_eq!(
            srdqn_nn::grad_norm_rows(&grads, lazy).to_bits(),
            full.to_bits(),
            "{offset} {row_len}"
        );
    }
}

#[test]
fn clipping_rescales_to_max_norm() {
    let mut g = vec![3.0f32, 4.0];
    let norm = srdqn_nn::clip_grad_norm(&mut g, 1.0);
    assert_eq!(norm, 5.0);
    let after = srdqn_nn::grad_norm(&g);
    assert!((after - 1.0).abs() < 1e-6, "{after}");
    let mut h = vec![0.3f32, 0.4];
    srdqn_nn::clip_grad_norm(&mut h, 1.0);
    assert_eq!(h, [0.3, 0.4]);
}

#[test]
fn serialisation_round_trips_and_training_continues_identically() {
    let cfg = NetConfig::minigrid_cnn(7).with_dueling(true);
    let obs = batch(147, 16);
    let actions: Vec<usize> = (0..16).map(|i| i % 7).collect();
    let targets: Vec<f32> = (0..16).map(|i| 1.0 - i as f32 * 0.1).collect();
    let mut net = QNetwork::new(&cfg, 8).unwrap();
    let mut adam = Adam::new(
        net.num_params(),
        AdamConfig {
            lr: 3e-4,
            ..Default::default()
        },
    );
    for _ in 0..3 {
        net.train_step(&mut adam, &obs, &actions, &targets, Some(10.0))
            .unwrap();
    }
    let bytes = encode(&net, Some(&adam));
    let mut net2 = QNetwork::zeroed(&cfg).unwrap();
    let mut adam2 = Adam::new(0, AdamConfig::default());
    decode_into(&bytes, &mut net2, Some(&mut adam2)).unwrap();
    assert_eq!(net2.params(), net.params());
    assert_eq!(adam2, adam);
    for _ in 0..3 {
        let a = net
            .train_step(&mut adam, &obs, &actions, &targets, Some(10.0))
            .unwrap();
        let b = net2
            .train_step(&mut adam2, &obs, &actions, &targets, Some(10.0))
            .unwrap();
        assert_eq!(a, b);
    }
    assert_eq!(net2.params(), net.params());

    // Parameters only.
    let p = encode(&net, None);
    let mut net3 = QNetwork::zeroed(&cfg).unwrap();
    decode_into(&p, &mut net3, None).unwrap();
    assert_eq!(net3.params(), net.params());
    assert!(decode_into(&p, &mut net3, Some(&mut adam2)).is_err());
    assert!(decode_into(&bytes, &mut net3, None).is_err());
}

#[test]
fn bad_bytes_are_errors_and_change_nothing() {
    let cfg = NetConfig::mlp(6, 3).with_hidden(vec![5]);
    let net = QNetwork::new(&cfg, 1).unwrap();
    let adam = Adam::new(net.num_params(), AdamConfig::default());
    let bytes = encode(&net, Some(&adam));
    let mut target = QNetwork::new(&cfg, 2).unwrap();
    let mut tadam = Adam::new(target.num_params(), AdamConfig::default());
    let keep = target.params().to_vec();
    // Every truncation.
    for n in 0..bytes.len() {
        let r = decode_into(&bytes[..n], &mut target, Some(&mut tadam));
        assert!(
            matches!(r, Err(NnError::Decode { .. })),
            "length {n}: {r:?}"
        );
    }
    // Every single-byte corruption.
    for i in 0..bytes.len() {
        let mut b = bytes.clone();
        b[i] ^= 0x40;
        assert!(
            decode_into(&b, &mut target, Some(&mut tadam)).is_err(),
            "byte {i}"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(decode_into(&longer, &mut target, Some(&mut tadam)).is_err());
    assert_eq!(target.params(), &keep[..]);
    // Another architecture with the same parameter count (6·5+5+5·3+3 = 5·6+6+6·3+3) is refused.
    let mut wider = QNetwork::new(&NetConfig::mlp(5, 3).with_hidden(vec![6]), 1).unwrap();
    let err = decode_into(&bytes, &mut wider, Some(&mut tadam)).unwrap_err();
    assert!(err.to_string().contains("fingerprint"), "{err}");
    // Valid bytes then load.
    decode_into(&bytes, &mut target, Some(&mut tadam)).unwrap();
    assert_eq!(target.params(), net.params());
}

#[test]
fn flush_denormals_sets_ftz_daz_for_this_thread() {
    std::thread::spawn(|| {
        let tiny = std::hint::black_box(1e-30f32);
        let prev = srdqn_nn::set_flush_denormals(false);
        assert!(!srdqn_nn::denormals_flushed());
        let slow = std::hint::black_box(tiny) * std::hint::black_box(1e-10f32);
        if cfg!(target_arch = "x86_64") {
            assert!(
                slow > 0.0 && slow < f32::MIN_POSITIVE,
                "denormal expected, got {slow}"
            );
            assert!(srdqn_nn::flush_denormals());
            let flushed = std::hint::black_box(tiny) * std::hint::black_box(1e-10f32);
            assert_eq!(flushed, 0.0);
            // DAZ: a denormal input counts as zero.
            assert_eq!(std::hint::black_box(slow) * 1.0, 0.0);
            assert!(srdqn_nn::set_flush_denormals(prev), "was flushed before");
            assert_eq!(srdqn_nn::denormals_flushed(), prev);
        }
    })
    .join()
    .unwrap();
}

//! `export::export`: for every architecture, the exported tensors run through the modules they
//! are listed with — a plain f32 re-implementation of PyTorch's `nn.Linear`, `nn.Conv2d`
//! (NCHW), `nn.ReLU`, `nn.MaxPool2d` and `nn.Flatten`, nothing of this crate's kernels — give
//! the network's own Q-values; SB3's names and refusals.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_nn::export::{Exported, Layout, Module, export};
use srdqn_nn::{NetConfig, NnError, QNetwork};

/// A tensor of `exported` by name.
fn tensor<'a>(exported: &'a Exported, name: &str) -> (&'a [usize], &'a [f32]) {
    let t = exported
        .tensors
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no tensor {name}"));
    (&t.shape, &t.data)
}

/// The input of the first module for observation `obs`, as the export documents it: the raw
/// values times the scale, the image transposed to CHW, or the one-hot vector.
fn first_input(config: &NetConfig, obs: &[u8]) -> (Vec<f32>, Option<(usize, usize, usize)>) {
    if let Some(one_hot) = &config.one_hot {
        let mut x = Vec::new();
        for (values, highs) in obs
            .chunks(one_hot.group)
            .zip(one_hot.highs.chunks(one_hot.group))
        {
            let inputs: usize = highs.iter().map(|&h| h as usize + 1).product();
            let index = values
                .iter()
                .zip(highs)
                .fold(0, |i, (&v, &h)| i * (h as usize + 1) + v as usize);
            let mut group = vec![0.0; inputs];
            group[index] = 1.0;
            x.extend(group);
        }
        return (x, None);
    }
    match &config.arch {
        srdqn_nn::Arch::MinigridCnn {
            height,
            width,
            channels,
            ..
        } => {
            let (h, w, c) = (*height, *width, *channels);
            let mut x = vec![0.0; h * w * c];
            for i in 0..h {
                for j in 0..w {
                    for k in 0..c {
                        x[(k * h + i) * w + j] = obs[(i * w + j) * c + k] as f32 * config.scale;
                    }
                }
            }
            (x, Some((c, h, w)))
        }
        srdqn_nn::Arch::Mlp { .. } => {
            (obs.iter().map(|&v| v as f32 * config.scale).collect(), None)
        }
    }
}

/// PyTorch's modules in plain loops, on one input (`chw`: its image shape, if an image).
fn sequential(
    exported: &Exported,
    prefix: &str,
    mut x: Vec<f32>,
    mut chw: Option<(usize, usize, usize)>,
) -> Vec<f32> {
    for (i, module) in exported.modules.iter().enumerate() {
        match *module {
            Module::Linear {
                in_features,
                out_features,
            } => {
                let (ws, w) = tensor(exported, &format!("{prefix}{i}.weight"));
                let (bs, b) = tensor(exported, &format!("{prefix}{i}.bias"));
                assert_eq!(
                    (ws, bs),
                    (&[out_features, in_features][..], &[out_features][..])
                );
                assert_eq!(x.len(), in_features, "module {i}");
                x = (0..out_features)
                    .map(|o| {
                        let row = &w[o * in_features..(o + 1) * in_features];
                        b[o] + row.iter().zip(&x).map(|(a, b)| a * b).sum::<f32>()
                    })
                    .collect();
            }
            Module::Conv2d {
                in_channels,
                out_channels,
                kernel_size: k,
            } => {
                let (c, h, w) = chw.expect("an image");
                assert_eq!(c, in_channels);
                let (ws, wt) = tensor(exported, &format!("{prefix}{i}.weight"));
                let (_, b) = tensor(exported, &format!("{prefix}{i}.bias"));
                assert_eq!(ws, &[out_channels, in_channels, k, k][..]);
                let (ho, wo) = (h + 1 - k, w + 1 - k);
                let mut y = vec![0.0; out_channels * ho * wo];
                for o in 0..out_channels {
                    for yy in 0..ho {
                        for xx in 0..wo {
                            let mut s = b[o];
                            for ci in 0..c {
                                for dy in 0..k {
                                    for dx in 0..k {
                                        s += wt[((o * c + ci) * k + dy) * k + dx]
                                            * x[(ci * h + yy + dy) * w + xx + dx];
                                    }
                                }
                            }
                            y[(o * ho + yy) * wo + xx] = s;
                        }
                    }
                }
                x = y;
                chw = Some((out_channels, ho, wo));
            }
            Module::ReLU => x.iter_mut().for_each(|v| *v = v.max(0.0)),
            Module::MaxPool2d { kernel_size: 2 } => {
                let (c, h, w) = chw.expect("an image");
                let (ho, wo) = (h / 2, w / 2);
                let mut y = vec![f32::NEG_INFINITY; c * ho * wo];
                for ch in 0..c {
                    for yy in 0..ho {
                        for xx in 0..wo {
                            for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                                let v = x[(ch * h + 2 * yy + dy) * w + 2 * xx + dx];
                                let at = &mut y[(ch * ho + yy) * wo + xx];
                                *at = at.max(v);
                            }
                        }
                    }
                }
                x = y;
                chw = Some((c, ho, wo));
            }
            Module::MaxPool2d { kernel_size } => panic!("max-pool of {kernel_size}"),
            // x is already (C, H, W) row-major: nn.Flatten's order.
            Module::Flatten => chw = None,
        }
    }
    x
}

/// Observations whose entries stay within the one-hot highs (or `0..=10` otherwise).
fn observations(config: &NetConfig, n: usize, seed: u64) -> Vec<Vec<u8>> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            (0..config.obs_len)
                .map(|e| {
                    let high = config.one_hot.as_ref().map_or(10, |o| o.highs[e]);
                    rng.random_range(0..=high)
                })
                .collect()
        })
        .collect()
}

fn highs(n: usize, seed: u64) -> Vec<u8> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    (0..n).map(|_| rng.random_range(1..=4)).collect()
}

fn configs() -> Vec<(&'static str, NetConfig)> {
    vec![
        ("mlp", NetConfig::mlp(147, 7)),
        (
            "mlp scaled",
            NetConfig::mlp(30, 5)
                .with_hidden(vec![16, 8])
                .with_scale(0.1),
        ),
        ("linear", NetConfig::mlp(20, 4).with_hidden(vec![])),
        (
            "dueling mlp",
            NetConfig::mlp(20, 4)
                .with_hidden(vec![16, 8])
                .with_dueling(true),
        ),
        (
            "one-hot",
            NetConfig::mlp(12, 3)
                .with_hidden(vec![32, 16])
                .with_one_hot(highs(12, 1)),
        ),
        (
            "one-hot cells, dueling",
            NetConfig::mlp(12, 3)
                .with_hidden(vec![16])
                .with_one_hot_groups(highs(12, 2), 3)
                .with_dueling(true),
        ),
        ("cnn 7x7", NetConfig::minigrid_cnn(7).with_scale(0.1)),
        (
            "cnn 9x8, dueling",
            NetConfig {
                arch: srdqn_nn::Arch::MinigridCnn {
                    height: 9,
                    width: 8,
                    channels: 3,
                    hidden: vec![32],
                },
                obs_len: 9 * 8 * 3,
                ..NetConfig::minigrid_cnn(5)
            }
            .with_dueling(true),
        ),
        (
            "cnn 11x11, no hidden layer, dueling",
            NetConfig {
                arch: srdqn_nn::Arch::MinigridCnn {
                    height: 11,
                    width: 11,
                    channels: 2,
                    hidden: vec![],
                },
                obs_len: 11 * 11 * 2,
                ..NetConfig::minigrid_cnn(3)
            }
            .with_dueling(true),
        ),
    ]
}

#[test]
fn the_exported_sequential_computes_the_networks_q_values() {
    for (name, config) in configs() {
        let mut net = QNetwork::new(&config, 7).unwrap();
        let exported = export(&net, Layout::Torch).unwrap();
        assert_eq!(exported.dueling_folded, config.dueling, "{name}");
        // Every tensor is a module's weight or bias, at a Linear or Conv2d index.
        for t in &exported.tensors {
            let (index, _) = t.name.split_once('.').unwrap();
            let module = &exported.modules[index.parse::<usize>().unwrap()];
            assert!(
                matches!(module, Module::Linear { .. } | Module::Conv2d { .. }),
                "{name}"
            );
        }
        // The head gives the Q-values (a dueling head folded into it); the first module
        // takes the documented input.
        assert!(
            matches!(exported.modules.last(), Some(&Module::Linear { out_features, .. })
                if out_features == config.n_actions),
            "{name}"
        );
        match exported.modules[0] {
            Module::Linear { in_features, .. } => assert_eq!(in_features, config.input_len()),
            Module::Conv2d { in_channels, .. } => match config.arch {
                srdqn_nn::Arch::MinigridCnn { channels, .. } => assert_eq!(in_channels, channels),
                _ => panic!("{name}: a convolution in an MLP"),
            },
            ref m => panic!("{name}: starts with {m:?}"),
        }
        for obs in observations(&config, 20, 3) {
            let q = net.q_values_one(&obs).unwrap().to_vec();
            let (x, chw) = first_input(&config, &obs);
            let reference = sequential(&exported, "", x, chw);
            assert_eq!(reference.len(), q.len(), "{name}");
            for (a, (r, q)) in reference.iter().zip(&q).enumerate() {
                assert!(
                    (r - q).abs() <= 1e-5 * q.abs().max(1.0),
                    "{name}, action {a}: exported {r}, network {q}"
                );
            }
        }
    }
}

#[test]
fn sb3_names_hold_the_online_and_the_target_network() {
    let config = NetConfig::mlp(20, 4)
        .with_hidden(vec![16, 8])
        .with_dueling(true);
    let mut net = QNetwork::new(&config, 1).unwrap();
    let torch = export(&net, Layout::Torch).unwrap();
    let sb3 = export(&net, Layout::Sb3).unwrap();
    let names: Vec<&str> = sb3.tensors.iter().map(|t| t.name.as_str()).collect();
    let mut expected = Vec::new();
    for prefix in ["q_net.q_net.", "q_net_target.q_net."] {
        for i in [0, 2, 4] {
            expected.push(format!("{prefix}{i}.weight"));
            expected.push(format!("{prefix}{i}.bias"));
        }
    }
    assert_eq!(names, expected);
    for (t, half) in sb3.tensors.iter().zip(torch.tensors.iter().cycle()) {
        assert_eq!((&t.shape, &t.data), (&half.shape, &half.data), "{}", t.name);
    }
    let obs = observations(&config, 1, 9).remove(0);
    let q = net.q_values_one(&obs).unwrap().to_vec();
    for prefix in ["q_net.q_net.", "q_net_target.q_net."] {
        let (x, chw) = first_input(&config, &obs);
        let r = sequential(&sb3, prefix, x, chw);
        assert!(
            r.iter().zip(&q).all(|(r, q)| (r - q).abs() <= 1e-5),
            "{r:?} {q:?}"
        );
    }
    // A one-hot network of single entries is SB3's one-hot MultiDiscrete observation.
    let one_hot = NetConfig::mlp(6, 2)
        .with_hidden(vec![8])
        .with_one_hot(highs(6, 4));
    assert!(export(&QNetwork::new(&one_hot, 1).unwrap(), Layout::Sb3).is_ok());
}

#[test]
fn sb3_refuses_what_its_dqn_policy_cannot_hold_by_name() {
    let refused = [
        (NetConfig::minigrid_cnn(7), "NatureCNN"),
        (
            NetConfig::mlp(12, 3).with_one_hot_groups(highs(12, 1), 3),
            "groups of 3 entries",
        ),
        (NetConfig::mlp(12, 3).with_scale(0.5), "scales it by 0.5"),
    ];
    for (config, why) in refused {
        let net = QNetwork::new(&config, 1).unwrap();
        match export(&net, Layout::Sb3) {
            Err(NnError::Export(message)) => assert!(message.contains(why), "{message}"),
            other => panic!("{why}: {other:?}"),
        }
        assert!(export(&net, Layout::Torch).is_ok(), "{why}");
    }
}

#[test]
fn layouts_are_named_for_the_command_line_and_python() {
    for layout in Layout::ALL {
        assert_eq!(Layout::from_name(layout.name()), Some(layout));
    }
    assert_eq!(Layout::from_name("keras"), None);
}

//! The one-hot input layer against a dense MLP fed the explicit one-hot vector.

use srdqn_nn::{Adam, AdamConfig, NetConfig, NnError, QNetwork};

/// MiniGrid's partial view: 49 cells of (object ≤ 10, colour ≤ 5, state ≤ 2).
fn minigrid_highs() -> Vec<u8> {
    [10u8, 5, 2].repeat(49)
}

fn observations(highs: &[u8], rows: usize) -> Vec<u8> {
    (0..rows * highs.len())
        .map(|k| ((k * 7919 + k / 13) % (highs[k % highs.len()] as usize + 1)) as u8)
        .collect()
}

/// The one-hot vector of each row, as a dense network would read it: per group of `group`
/// entries, the row-major position of the group's values among its `Π (high + 1)` inputs.
fn explicit_one_hot(highs: &[u8], group: usize, obs: &[u8]) -> Vec<f32> {
    let sizes: Vec<usize> = highs
        .chunks(group)
        .map(|g| g.iter().map(|&h| h as usize + 1).product())
        .collect();
    let width: usize = sizes.iter().sum();
    let mut x = Vec::new();
    for row in obs.chunks(highs.len()) {
        let mut v = vec![0.0f32; width];
        let mut base = 0;
        for ((values, hs), size) in row.chunks(group).zip(highs.chunks(group)).zip(&sizes) {
            let at = values.iter().zip(hs).fold(0, |at, (&value, &high)| {
                at * (high as usize + 1) + value as usize
            });
            v[base + at] = 1.0;
            base += size;
        }
        x.extend(v);
    }
    x
}

/// The dense network's parameters for the one-hot network's: the first weight transposed
/// from `[inputs, out]` to PyTorch's `[out, inputs]`, everything else as it is.
fn dense_params(one_hot: &QNetwork, inputs: usize, out: usize) -> Vec<f32> {
    let p = one_hot.params();
    let mut dense = p.to_vec();
    for i in 0..inputs {
        for o in 0..out {
            dense[o * inputs + i] = p[i * out + o];
        }
    }
    dense
}

fn close(a: &[f32], b: &[f32], tol: f32, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}[{k}]: {x} against {y}"
        );
    }
}

#[test]
fn one_hot_layer_equals_a_linear_layer_on_the_one_hot_vector() {
    // 64 wide: one register block; 70: a block and a tail; 20: a tail only.
    for hidden in [vec![64, 64], vec![70, 16], vec![20]] {
        equals_a_linear_layer(hidden, 1, 49 * 20);
    }
}

#[test]
fn one_hot_cells_equal_a_linear_layer_on_their_one_hot_vector() {
    // Each cell's (object, colour, state) together: 11 · 6 · 3 = 198 inputs per cell.
    for hidden in [vec![64, 64], vec![70, 16]] {
        equals_a_linear_layer(hidden, 3, 49 * 198);
    }
}

fn equals_a_linear_layer(hidden: Vec<usize>, group: usize, want_inputs: usize) {
    let width = hidden[0];
    let highs = minigrid_highs();
    let cfg = NetConfig::mlp(147, 5)
        .with_hidden(hidden.clone())
        .with_one_hot_groups(highs.clone(), group);
    let inputs = cfg.input_len();
    assert_eq!(inputs, want_inputs);
    let mut net = QNetwork::new(&cfg, 11).unwrap();
    let info = &net.param_info()[0];
    assert_eq!(
        (info.name.as_str(), &info.shape[..], info.fan_in),
        ("onehot0.weight", &[inputs, width][..], inputs)
    );
    let dense_cfg = NetConfig::mlp(inputs, 5).with_hidden(hidden);
    let mut dense = QNetwork::new(&dense_cfg, 0).unwrap();
    assert_eq!(dense.num_params(), net.num_params());
    dense
        .set_params(&dense_params(&net, inputs, width))
        .unwrap();

    let obs = observations(&highs, 32);
    let x = explicit_one_hot(&highs, group, &obs);
    let q = net.forward(&obs).unwrap().to_vec();
    close(&q, dense.forward_f32(&x).unwrap(), 1e-5, "Q");
    // The acting path (one row) gives the batch path's values.
    close(
        net.q_values_one(&obs[..147]).unwrap(),
        &q[..5],
        1e-6,
        "one row",
    );

    // Five Adam steps on both: the same parameters after them (the first weight transposed).
    // The batch is the same each step, so the rows the lazy one-hot update skips never had a
    // gradient, and dense Adam leaves them where they are too.
    let actions: Vec<usize> = (0..32).map(|i| i % 5).collect();
    let targets: Vec<f32> = (0..32).map(|i| (i as f32 * 0.37).sin()).collect();
    let mut adam = Adam::new(net.num_params(), AdamConfig::default());
    let mut dense_adam = Adam::new(dense.num_params(), AdamConfig::default());
    for _ in 0..5 {
        let a = net
            .train_step(&mut adam, &obs, &actions, &targets, Some(10.0))
            .unwrap();
        // The dense network learns from the f32 one-hot vector: forward, then backward.
        dense.forward_f32(&x).unwrap();
        let b = dense.loss_backward(&actions, &targets).unwrap();
        dense.clip_grad_norm(10.0);
        let (p, g) = dense.params_and_grads();
        dense_adam.step(p, g);
        close(
            &[a.loss, a.grad_norm],
            &[b.loss, b.grad_norm],
            1e-5,
            "loss and norm",
        );
    }
    close(
        &dense_params(&net, inputs, width),
        dense.params(),
        1e-5,
        "params after training",
    );
}

#[test]
fn one_hot_inputs_are_checked() {
    let highs = vec![1u8, 3, 2];
    let mut net = QNetwork::new(
        &NetConfig::mlp(3, 2)
            .with_hidden(vec![4])
            .with_one_hot(highs.clone()),
        0,
    )
    .unwrap();
    assert_eq!(net.config().input_len(), 2 + 4 + 3);
    assert!(net.forward(&[1, 3, 2, 0, 0, 0]).is_ok());
    assert!(matches!(
        net.forward(&[1, 3, 2, 0, 4, 0]),
        Err(NnError::InputOutOfRange {
            row: 1,
            entry: 1,
            value: 4,
            high: 3
        })
    ));
    assert!(matches!(
        net.forward_f32(&[0.0; 3]),
        Err(NnError::InvalidConfig(_))
    ));
    // The highs are part of the architecture: a network of other highs does not take these
    // parameters, even with as many inputs.
    let other = QNetwork::new(
        &NetConfig::mlp(3, 2)
            .with_hidden(vec![4])
            .with_one_hot(vec![3, 1, 2]),
        0,
    )
    .unwrap();
    assert_eq!(other.num_params(), net.num_params());
    assert!(net.copy_params_from(&other).is_err());
    // Needs a hidden layer, the MLP, a high per entry, groups that divide the entries, and
    // not more than a million inputs.
    for bad in [
        NetConfig::mlp(3, 2)
            .with_hidden(vec![])
            .with_one_hot(highs.clone()),
        NetConfig::mlp(3, 2).with_one_hot(vec![1, 1]),
        NetConfig::minigrid_cnn(5).with_one_hot(vec![1; 147]),
        NetConfig::mlp(3, 2).with_one_hot_groups(highs.clone(), 2),
        NetConfig::mlp(3, 2).with_one_hot_groups(highs.clone(), 0),
        NetConfig::mlp(21, 2).with_one_hot_groups(vec![1; 21], 21),
    ] {
        assert!(matches!(
            QNetwork::new(&bad, 0),
            Err(NnError::InvalidConfig(_))
        ));
    }
}

#[test]
fn adam_moves_only_the_one_hot_rows_a_batch_used() {
    const W: usize = 16;
    let highs = vec![3u8, 3];
    let cfg = NetConfig::mlp(2, 2)
        .with_hidden(vec![W])
        .with_one_hot(highs);
    let fresh = QNetwork::new(&cfg, 5).unwrap();
    let mut net = fresh.clone();
    let mut adam = Adam::new(net.num_params(), AdamConfig::default());
    let row = |net: &QNetwork, input: usize| net.params()[input * W..(input + 1) * W].to_vec();
    // Inputs 0..4 are entry 0's values, 4..8 entry 1's. The first batch uses 1 and 4 + 2.
    net.train_step(&mut adam, &[1, 2], &[0], &[1.0], None)
        .unwrap();
    let (used, unused) = (row(&net, 1), row(&net, 0));
    assert_ne!(used, row(&fresh, 1), "a used row stayed");
    assert_eq!(unused, row(&fresh, 0));
    // The second uses 3 and 4 + 2: row 1 has moments now but no gradient, and stays.
    net.train_step(&mut adam, &[3, 2], &[0], &[1.0], None)
        .unwrap();
    assert_eq!(row(&net, 1), used, "a row the batch did not use moved");
    assert_eq!(row(&net, 0), unused);
    assert_ne!(row(&net, 3), row(&fresh, 3), "a used row stayed");
    // The gradient of a pass is that batch's alone: row 1's is zero again.
    net.forward(&[3, 2]).unwrap();
    net.loss_backward(&[0], &[1.0]).unwrap();
    assert!(net.grads()[W..2 * W].iter().all(|&g| g == 0.0));
    assert!(net.grads()[3 * W..4 * W].iter().any(|&g| g != 0.0));
}

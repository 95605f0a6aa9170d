//! Finite-difference gradient checks for every layer kernel and for whole networks.
//!
//! Everything is `f32`, so the checks use finite differences with steps of 1e-2 to 1e-3 and
//! compare the analytic gradient `a` with a numerical one `n` as `|a − n| ≤ 1e-2·|n| + 2e-4`.
//! The networks are piecewise linear in any single parameter (piecewise quadratic with the
//! Huber loss): a central difference is exact up to rounding unless a ReLU or max-pool kink
//! lies within the step. When one does, the one-sided difference on the kink-free side is still
//! exact, so a coordinate passes if the central or a one-sided difference at some step agrees;
//! at most 10% of the coordinates may need a one-sided difference (a wrong gradient matches
//! none of them).

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_nn::layers::{self, ConvShape};
use srdqn_nn::{NetConfig, QNetwork, advice_margin_loss, td_huber_loss};

fn rand_vec(rng: &mut Pcg64Mcg, n: usize, lo: f32, hi: f32) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(lo..hi)).collect()
}

fn within(analytic: f64, numeric: f64) -> bool {
    (analytic - numeric).abs() <= 1e-2 * numeric.abs() + 2e-4
}

/// Checks `grad` against finite differences of `f` at `x` (see the crate-level comment),
/// perturbing one coordinate at a time.
fn check(what: &str, x: &mut [f32], grad: &[f32], mut f: impl FnMut(&[f32]) -> f64) {
    assert_eq!(x.len(), grad.len());
    let mut one_sided = 0;
    let base = f(x);
    for i in 0..x.len() {
        let orig = x[i];
        let a = grad[i] as f64;
        let mut passed = false;
        let mut tried = Vec::new();
        for h in [1e-2f32, 3e-3, 1e-3] {
            x[i] = orig + h;
            let up = f(x);
            x[i] = orig - h;
            let down = f(x);
            x[i] = orig;
            let h = h as f64;
            let central = (up - down) / (2.0 * h);
            if within(a, central) {
                passed = true;
                break;
            }
            let (fwd, bwd) = ((up - base) / h, (base - down) / h);
            if within(a, fwd) || within(a, bwd) {
                one_sided += 1;
                passed = true;
                break;
            }
            tried.push((central, fwd, bwd));
        }
        assert!(
            passed,
            "{what}[{i}]: analytic {a} vs numerical (central, forward, backward) {tried:?}"
        );
    }
    assert!(
        one_sided * 10 <= x.len(),
        "{what}: {one_sided} of {} coordinates needed a one-sided difference",
        x.len()
    );
}

fn weighted_sum(y: &[f32], r: &[f32]) -> f64 {
    y.iter().zip(r).map(|(&a, &b)| a as f64 * b as f64).sum()
}

#[test]
fn linear_gradients() {
    let mut rng = Pcg64Mcg::seed_from_u64(10);
    for batch in [1, 3] {
        let (inp, out) = (5, 4);
        let mut x = rand_vec(&mut rng, batch * inp, -1.0, 1.0);
        let mut w = rand_vec(&mut rng, out * inp, -1.0, 1.0);
        let mut b = rand_vec(&mut rng, out, -1.0, 1.0);
        let r = rand_vec(&mut rng, batch * out, -1.0, 1.0);
        let (mut dw, mut db, mut dx) = (vec![0.0; w.len()], vec![0.0; out], vec![0.0; x.len()]);
        layers::linear_backward(batch, inp, out, &x, &w, &r, &mut dw, &mut db, Some(&mut dx));
        let mut y = vec![0.0; batch * out];
        let (w0, b0, x0) = (w.clone(), b.clone(), x.clone());
        check("linear dw", &mut w, &dw, |w| {
            layers::linear_forward(batch, inp, out, &x0, w, &b0, &mut y);
            weighted_sum(&y, &r)
        });
        check("linear db", &mut b, &db, |b| {
            layers::linear_forward(batch, inp, out, &x0, &w0, b, &mut y);
            weighted_sum(&y, &r)
        });
        check("linear dx", &mut x, &dx, |x| {
            layers::linear_forward(batch, inp, out, x, &w0, &b0, &mut y);
            weighted_sum(&y, &r)
        });
    }
}

#[test]
fn relu_gradients() {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    // Keep inputs away from the kink at 0.
    let mut x: Vec<f32> = rand_vec(&mut rng, 40, 0.1, 1.0)
        .into_iter()
        .enumerate()
        .map(|(i, v)| if i % 2 == 0 { v } else { -v })
        .collect();
    let r = rand_vec(&mut rng, 40, -1.0, 1.0);
    let mut y = x.clone();
    layers::relu_forward(&mut y);
    assert!(y.iter().all(|&v| v >= 0.0) && y.iter().any(|&v| v > 0.0));
    let mut dx = r.clone();
    layers::relu_backward(&y, &mut dx);
    check("relu dx", &mut x, &dx, |x| {
        let mut y = x.to_vec();
        layers::relu_forward(&mut y);
        weighted_sum(&y, &r)
    });
}

#[test]
fn conv2d_gradients() {
    let mut rng = Pcg64Mcg::seed_from_u64(12);
    let s = ConvShape {
        h: 5,
        w: 4,
        cin: 3,
        cout: 4,
        k: 2,
    };
    let batch = 2;
    let t = s.gather_table();
    let mut x = rand_vec(&mut rng, batch * s.in_len(), -1.0, 1.0);
    let mut w = rand_vec(&mut rng, s.cout * s.kdim(), -1.0, 1.0);
    let mut b = rand_vec(&mut rng, s.cout, -1.0, 1.0);
    let r = rand_vec(&mut rng, batch * s.out_len(), -1.0, 1.0);
    let mut cols = vec![0.0; s.cols_len(batch)];
    let mut dcols = vec![0.0; s.cols_len(batch)];
    let mut y = vec![0.0; batch * s.out_len()];
    layers::conv2d_forward(&s, &t, batch, &x, &w, &b, &mut cols, &mut y);
    let (mut dw, mut db, mut dx) = (vec![0.0; w.len()], vec![0.0; s.cout], vec![0.0; x.len()]);
    layers::conv2d_backward(
        &s,
        &t,
        batch,
        &cols,
        &w,
        &r,
        &mut dw,
        &mut db,
        Some((&mut dcols, &mut dx)),
    );
    let (w0, b0, x0) = (w.clone(), b.clone(), x.clone());
    let mut fwd = |x: &[f32], w: &[f32], b: &[f32]| {
        layers::conv2d_forward(&s, &t, batch, x, w, b, &mut cols, &mut y);
        weighted_sum(&y, &r)
    };
    check("conv dw", &mut w, &dw, |w| fwd(&x0, w, &b0));
    check("conv db", &mut b, &db, |b| fwd(&x0, &w0, b));
    check("conv dx", &mut x, &dx, |x| fwd(x, &w0, &b0));
}

#[test]
fn conv2d_matches_direct_formula() {
    // out[b, y, x, co] = bias[co] + Σ_{ci, dy, dx} in[b, y+dy, x+dx, ci] · w[co, ci, dy, dx]
    let mut rng = Pcg64Mcg::seed_from_u64(13);
    let s = ConvShape {
        h: 4,
        w: 5,
        cin: 2,
        cout: 3,
        k: 2,
    };
    let x = rand_vec(&mut rng, s.in_len(), -1.0, 1.0);
    let w = rand_vec(&mut rng, s.cout * s.kdim(), -1.0, 1.0);
    let b = rand_vec(&mut rng, s.cout, -1.0, 1.0);
    let mut cols = vec![0.0; s.cols_len(1)];
    let mut y = vec![0.0; s.out_len()];
    layers::conv2d_forward(&s, &s.gather_table(), 1, &x, &w, &b, &mut cols, &mut y);
    for oy in 0..s.ho() {
        for ox in 0..s.wo() {
            for co in 0..s.cout {
                let mut v = b[co] as f64;
                for ci in 0..s.cin {
                    for dy in 0..2 {
                        for dx in 0..2 {
                            v += x[((oy + dy) * s.w + ox + dx) * s.cin + ci] as f64
                                * w[((co * s.cin + ci) * 2 + dy) * 2 + dx] as f64;
                        }
                    }
                }
                let got = y[(oy * s.wo() + ox) * s.cout + co] as f64;
                assert!((got - v).abs() < 1e-5, "({oy},{ox},{co}): {got} vs {v}");
            }
        }
    }
}

#[test]
fn maxpool_gradients() {
    let mut rng = Pcg64Mcg::seed_from_u64(14);
    let (batch, h, w, c) = (2, 5, 7, 3); // odd sizes: the last row and column are dropped
    let n = batch * h * w * c;
    // Distinct values at least 0.05 apart, so a step of 1e-2 never changes a maximum.
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let mut x: Vec<f32> = order.iter().map(|&k| k as f32 * 0.05 - 5.0).collect();
    let no = batch * (h / 2) * (w / 2) * c;
    let r = rand_vec(&mut rng, no, -1.0, 1.0);
    let mut y = vec![0.0; no];
    let mut idx = vec![0u32; no];
    layers::maxpool2_forward(batch, h, w, c, &x, &mut y, &mut idx);
    let mut dx = vec![0.0; n];
    layers::maxpool2_backward(&r, &idx, &mut dx);
    // Dropped last row (y = 4) and last column (x = 6) get no gradient.
    for b in 0..batch {
        for ch in 0..c {
            for xx in 0..w {
                assert_eq!(dx[((b * h + 4) * w + xx) * c + ch], 0.0);
            }
            for yy in 0..h {
                assert_eq!(dx[((b * h + yy) * w + 6) * c + ch], 0.0);
            }
        }
    }
    check("maxpool dx", &mut x, &dx, |x| {
        let mut y = vec![0.0; no];
        let mut idx = vec![0u32; no];
        layers::maxpool2_forward(batch, h, w, c, x, &mut y, &mut idx);
        weighted_sum(&y, &r)
    });
}

#[test]
fn dueling_gradients() {
    let mut rng = Pcg64Mcg::seed_from_u64(15);
    let (batch, n) = (3, 4);
    let mut hv = rand_vec(&mut rng, batch * (n + 1), -1.0, 1.0);
    let r = rand_vec(&mut rng, batch * n, -1.0, 1.0);
    let mut q = vec![0.0; batch * n];
    layers::dueling_forward(batch, n, &hv, &mut q);
    for b in 0..batch {
        let row = &hv[b * (n + 1)..(b + 1) * (n + 1)];
        let mean: f32 = row[1..].iter().sum::<f32>() / n as f32;
        // mean over actions of Q equals V
        let qmean: f32 = q[b * n..(b + 1) * n].iter().sum::<f32>() / n as f32;
        assert!(
            (qmean - row[0]).abs() < 1e-6,
            "mean Q {qmean} vs V {}",
            row[0]
        );
        assert!((q[b * n] - (row[0] + row[1] - mean)).abs() < 1e-6);
    }
    let mut dh = vec![0.0; hv.len()];
    layers::dueling_backward(batch, n, &r, &mut dh);
    check("dueling dh", &mut hv, &dh, |h| {
        let mut q = vec![0.0; batch * n];
        layers::dueling_forward(batch, n, h, &mut q);
        weighted_sum(&q, &r)
    });
}

#[test]
fn huber_td_loss_gradients() {
    let mut rng = Pcg64Mcg::seed_from_u64(16);
    let (batch, n) = (8, 3);
    let mut q = rand_vec(&mut rng, batch * n, -2.0, 2.0);
    let actions: Vec<usize> = (0..batch).map(|b| b % n).collect();
    // Differences both inside (quadratic) and outside (linear) [-1, 1], away from ±1.
    let targets: Vec<f32> = (0..batch)
        .map(|b| q[b * n + actions[b]] + [0.3, -0.6, 2.5, -3.0][b % 4])
        .collect();
    let mut dq = vec![0.0; q.len()];
    let loss = td_huber_loss(&q, n, &actions, &targets, &mut dq).unwrap();
    let want = [0.5 * 0.09, 0.5 * 0.36, 2.0, 2.5].iter().sum::<f64>() * 2.0 / batch as f64;
    assert!((loss as f64 - want).abs() < 1e-5, "loss {loss} vs {want}");
    check("huber dq", &mut q, &dq, |q| {
        let mut d = vec![0.0; q.len()];
        td_huber_loss(q, n, &actions, &targets, &mut d).unwrap() as f64
    });
}

#[test]
fn advice_margin_loss_values_and_gradients() {
    // Row 0: advised {1}; the best other (0) plus the margin beats it: J = 0.9 + 0.5 − 0.2.
    // Row 1: advised {0, 2}, and 2 leads everyone by more than the margin: J = 0.
    // Row 2: no advice: nothing.
    let q = [0.9f32, 0.2, -0.4, 0.1, 0.3, 1.2, -1.0, 0.0, 1.0];
    let advice = [0b010u8, 0b101, 0];
    let mut dq = vec![0.0; 9];
    let loss = advice_margin_loss(&q, 3, &advice, 0.5, 2.0, &mut dq).unwrap();
    let want = 2.0 * 1.2 / 3.0;
    assert!((loss as f64 - want).abs() < 1e-6, "loss {loss} vs {want}");
    let g = 2.0 / 3.0;
    assert_eq!(dq, vec![g, -g, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // The gradient is added to what dq held (the TD loss's), and agrees with finite
    // differences on random rows away from ties.
    let mut rng = Pcg64Mcg::seed_from_u64(17);
    let (batch, n) = (16, 5);
    let mut q = rand_vec(&mut rng, batch * n, -1.0, 1.0);
    let advice: Vec<u8> = (0..batch).map(|_| rng.random_range(0..32u8)).collect();
    let mut dq = vec![1.0; q.len()];
    advice_margin_loss(&q, n, &advice, 0.3, 1.5, &mut dq).unwrap();
    dq.iter_mut().for_each(|g| *g -= 1.0);
    check("margin dq", &mut q, &dq, |q| {
        let mut d = vec![0.0; q.len()];
        advice_margin_loss(q, n, &advice, 0.3, 1.5, &mut d).unwrap() as f64
    });
}

/// Whole-network check of all parameters, through `backward` with a random `∂L/∂Q` and
/// through the Huber TD loss.
fn check_network(cfg: &NetConfig, seed: u64) {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let batch = 3;
    let mut net = QNetwork::new(cfg, seed).unwrap();
    let obs: Vec<u8> = (0..batch * cfg.obs_len)
        .map(|_| rng.random_range(0..11u8))
        .collect();
    let a = cfg.n_actions;
    let r = rand_vec(&mut rng, batch * a, -1.0, 1.0);

    net.forward(&obs).unwrap();
    net.backward(&r).unwrap();
    let grads = net.grads().to_vec();
    assert!(grads.iter().any(|&g| g != 0.0));
    let mut params = net.params().to_vec();
    check("network dθ (random dQ)", &mut params, &grads, |p| {
        net.set_params(p).unwrap();
        weighted_sum(net.forward(&obs).unwrap(), &r)
    });

    let actions: Vec<usize> = (0..batch).map(|b| (b * 2 + 1) % a).collect();
    net.set_params(&params).unwrap();
    let q = net.forward(&obs).unwrap().to_vec();
    let targets: Vec<f32> = (0..batch)
        .map(|b| q[b * a + actions[b]] + [0.4, -2.0, 1.7][b % 3])
        .collect();
    net.loss_backward(&actions, &targets).unwrap();
    let grads = net.grads().to_vec();
    let mut dq = vec![0.0; batch * a];
    check("network dθ (Huber TD loss)", &mut params, &grads, |p| {
        net.set_params(p).unwrap();
        let q = net.forward(&obs).unwrap();
        td_huber_loss(q, a, &actions, &targets, &mut dq).unwrap() as f64
    });
}

#[test]
fn mlp_gradients() {
    check_network(
        &NetConfig::mlp(12, 3)
            .with_hidden(vec![8, 6])
            .with_scale(0.1),
        20,
    );
}

#[test]
fn linear_q_function_gradients() {
    check_network(
        &NetConfig::mlp(12, 3).with_hidden(vec![]).with_scale(0.1),
        21,
    );
}

#[test]
fn dueling_mlp_gradients() {
    let cfg = NetConfig::mlp(12, 4)
        .with_hidden(vec![8, 6])
        .with_dueling(true)
        .with_scale(0.1);
    check_network(&cfg, 22);
}

#[test]
fn minigrid_cnn_gradients() {
    let cfg = NetConfig::minigrid_cnn(3)
        .with_hidden(vec![5])
        .with_scale(0.1);
    check_network(&cfg, 23);
}

#[test]
fn dueling_cnn_on_a_larger_view_gradients() {
    // 9×8 view: the conv stack ends at 2×1×64, so the flatten and max-pool drop paths matter.
    let cfg = NetConfig {
        arch: srdqn_nn::Arch::MinigridCnn {
            height: 9,
            width: 8,
            channels: 2,
            hidden: vec![],
        },
        obs_len: 9 * 8 * 2,
        n_actions: 3,
        dueling: true,
        scale: 0.1,
        one_hot: None,
    };
    check_network(&cfg, 24);
}

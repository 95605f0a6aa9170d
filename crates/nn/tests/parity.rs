//! PyTorch parity: the fixtures in tests/data were written by tools/nn_parity.py (torch
//! 2.15.0, CPU, float32). Every value must agree within 1e-5, measured as
//! `|ours − torch| ≤ 1e-5 · max(1, |torch|)`: absolute for values up to 1 in magnitude,
//! relative above (Q-values and losses can exceed 1).
//!
//! One principled exception, for the weights after Adam steps: where a gradient is at the level
//! of rounding noise (e.g. 2⁻²⁵ left by cancellation), Adam's update `lr·ĝ/(|ĝ| + ε)` with
//! ε = 1e-8 depends on that noise, not on the model: its sensitivity is `lr·ε/(|g| + ε)²`. A
//! parameter whose (agreeing within 1e-5) gradient difference, times that sensitivity, exceeds
//! 1e-6 is held only to Adam's step bound, 4·lr per step; at most 0.1 % of the parameters may
//! be such. On the committed fixtures this applies to one weight of the dueling case (its
//! gradient is 2⁻²⁵ in torch); everything else agrees within 3e-7 with the AVX-512 kernel and
//! within 2e-6 with the portable one (`SRDQN_NN_KERNEL=baseline`).

use serde_json::Value;
use srdqn_nn::{Adam, AdamConfig, Arch, Discount, NetConfig, QNetwork, td_targets};

const TOL: f64 = 1e-5;

fn load(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn f32s(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn usizes(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

fn assert_close(what: &str, ours: &[f32], theirs: &[f32]) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "{what}: length");
    let mut worst = 0.0f64;
    for (i, (&a, &b)) in ours.iter().zip(theirs).enumerate() {
        let err = (a as f64 - b as f64).abs() / (b as f64).abs().max(1.0);
        assert!(
            err <= TOL,
            "{what}[{i}]: ours {a}, torch {b} (scaled error {err:e})"
        );
        worst = worst.max(err);
    }
    eprintln!("{what}: worst scaled error {worst:e}");
    worst
}

/// Builds a network from the fixture's config and loads `key` ("params" or "target_params"),
/// checking that names and shapes match our layout.
fn net_from(case: &Value, key: &str) -> QNetwork {
    let hidden = usizes(&case["hidden"]);
    let n_actions = case["n_actions"].as_u64().unwrap() as usize;
    let cfg = match case["kind"].as_str().unwrap() {
        "mlp" => NetConfig::mlp(147, n_actions).with_hidden(hidden),
        "cnn" => NetConfig::minigrid_cnn(n_actions).with_hidden(hidden),
        k => panic!("unknown kind {k}"),
    }
    .with_dueling(case["dueling"].as_bool().unwrap())
    .with_scale(case["scale"].as_f64().unwrap() as f32);
    if let Arch::MinigridCnn { height, width, .. } = cfg.arch {
        assert_eq!((height, width), (7, 7));
    }
    let mut net = QNetwork::zeroed(&cfg).unwrap();
    let values = flat_params(&net, &case[key]);
    net.set_params(&values).unwrap();
    net
}

fn flat_params(net: &QNetwork, tensors: &Value) -> Vec<f32> {
    let tensors = tensors.as_array().unwrap();
    assert_eq!(tensors.len(), net.param_info().len(), "tensor count");
    let mut out = Vec::new();
    for (t, info) in tensors.iter().zip(net.param_info()) {
        assert_eq!(t["name"].as_str().unwrap(), info.name);
        assert_eq!(usizes(&t["shape"]), info.shape, "{}", info.name);
        let v = f32s(&t["values"]);
        assert_eq!(v.len(), info.len);
        out.extend(v);
    }
    out
}

fn check_case(name: &str) {
    let case = load(name);
    let n_actions = case["n_actions"].as_u64().unwrap() as usize;
    let obs: Vec<u8> = usizes(&case["obs"]).into_iter().map(|x| x as u8).collect();
    let next_obs: Vec<u8> = usizes(&case["next_obs"])
        .into_iter()
        .map(|x| x as u8)
        .collect();
    let actions = usizes(&case["actions"]);
    let rewards = f32s(&case["rewards"]);
    let terminated: Vec<bool> = f32s(&case["dones"]).iter().map(|&d| d != 0.0).collect();
    let gamma = case["gamma"].as_f64().unwrap() as f32;
    let max_norm = case["max_grad_norm"].as_f64().unwrap() as f32;

    let mut net = net_from(&case, "params");
    let mut target = net_from(&case, "target_params");

    let q = net.forward(&obs).unwrap().to_vec();
    assert_close("q_values", &q, &f32s(&case["q_values"]));
    // The acting path (plain loops) agrees too, row by row.
    for (b, row) in obs.chunks(147).enumerate() {
        let q1 = net.q_values_one(row).unwrap();
        assert_close("q_values_one", q1, &q[b * n_actions..(b + 1) * n_actions]);
    }
    let next_q = target.forward(&next_obs).unwrap().to_vec();
    assert_close("target_next_q", &next_q, &f32s(&case["target_next_q"]));
    let mut targets = vec![0.0; actions.len()];
    td_targets(
        &next_q,
        n_actions,
        &rewards,
        &terminated,
        Discount::Fixed(gamma),
        &mut targets,
    )
    .unwrap();
    assert_close("targets", &targets, &f32s(&case["targets"]));
    // From here on use torch's targets exactly, so the step comparison is not blurred.
    let targets = f32s(&case["targets"]);

    let cfg = AdamConfig {
        lr: case["lr"].as_f64().unwrap(),
        ..AdamConfig::default()
    };
    let mut adam = Adam::new(net.num_params(), cfg);
    let mut net2 = net.clone();
    let mut adam2 = adam.clone();
    let lr = case["lr"].as_f64().unwrap();
    let mut noisy = vec![false; net.num_params()];
    for (i, step) in case["steps"].as_array().unwrap().iter().enumerate() {
        net.forward(&obs).unwrap();
        let stats = net.loss_backward(&actions, &targets).unwrap();
        assert_close(
            &format!("step {i} loss"),
            &[stats.loss],
            &[step["loss"].as_f64().unwrap() as f32],
        );
        let want_grads = flat_params(&net, &step["grads"]);
        assert_close(&format!("step {i} grads"), net.grads(), &want_grads);
        // Adam's sensitivity at a gradient g (after clipping by c): ∂u/∂g ≈ lr·ε/(|g| + ε)².
        let c = (max_norm as f64 / (step["grad_norm"].as_f64().unwrap() + 1e-6)).min(1.0);
        for ((flag, &ours), &theirs) in noisy.iter_mut().zip(net.grads()).zip(&want_grads) {
            let (g, dg) = (
                c * theirs.abs() as f64,
                c * (ours as f64 - theirs as f64).abs(),
            );
            if lr * 1e-8 * dg / (g + 1e-8).powi(2) > 1e-6 {
                *flag = true;
            }
        }
        let norm = net.clip_grad_norm(max_norm);
        let want_norm = step["grad_norm"].as_f64().unwrap() as f32;
        assert_close(&format!("step {i} grad_norm"), &[norm], &[want_norm]);
        assert_eq!(norm > max_norm, step["clipped"].as_bool().unwrap());
        let (p, g) = net.params_and_grads();
        adam.step(p, g);
        let want = flat_params(&net, &step["params_after"]);
        let n_noisy = noisy.iter().filter(|&&f| f).count();
        assert!(
            n_noisy * 1000 <= noisy.len(),
            "{n_noisy} noise-level gradients"
        );
        let (mut kept_ours, mut kept_theirs) = (Vec::new(), Vec::new());
        for ((&f, &ours), &theirs) in noisy.iter().zip(net.params()).zip(&want) {
            if f {
                let bound = 4.0 * lr * (i + 1) as f64;
                assert!(
                    (ours as f64 - theirs as f64).abs() <= bound,
                    "{ours} vs {theirs}"
                );
            } else {
                kept_ours.push(ours);
                kept_theirs.push(theirs);
            }
        }
        if n_noisy > 0 {
            eprintln!(
                "step {i}: {n_noisy} parameter(s) with noise-level gradients held to Adam's step bound"
            );
        }
        assert_close(&format!("step {i} params_after"), &kept_ours, &kept_theirs);

        // The one-call train step gives the same result bit for bit.
        let s2 = net2
            .train_step(&mut adam2, &obs, &actions, &targets, Some(max_norm))
            .unwrap();
        assert_eq!(s2, stats);
        assert_eq!(net2.params(), net.params());
    }
    assert_eq!(adam.steps(), 3);
}

#[test]
fn mlp_matches_torch() {
    check_case("mlp");
}

#[test]
fn dueling_mlp_with_active_clipping_matches_torch() {
    let case = load("mlp_dueling");
    assert!(
        case["steps"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["clipped"].as_bool().unwrap())
    );
    check_case("mlp_dueling");
}

#[test]
fn minigrid_cnn_matches_torch() {
    check_case("cnn");
}

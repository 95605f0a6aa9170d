//! Memo hit rate of the DoorKey advisor along an agent that follows the advice with
//! probability 0.5 (else a uniform action), on DoorKey-8x8 with 2 keys.
//! `cargo run --release -p srdqn-advisor --example memo_hit_rate`
use rand::{RngExt, SeedableRng};
use srdqn_advisor::{Advisor, DoorKeyFeatures, Mode, rules};
use srdqn_dqn::Guidance;
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment};

fn main() {
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys: 2,
        actions: ActionSet::Paper,
        ..Default::default()
    })
    .unwrap();
    let sources = [
        ("p.lp", rules::DOORKEY_POLICY),
        ("a.lp", rules::DOORKEY_ACTION_MAP),
    ];
    let mut adv = Advisor::new(
        DoorKeyFeatures::new(),
        &sources,
        env.spec(),
        0.8,
        Mode::Both,
    )
    .unwrap();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut w = vec![0.0; 5];
    env.reset(Some(0), &mut obs);
    adv.on_reset(&obs);
    let mut previous = obs.clone();
    let mut same = 0u64;
    for _ in 0..500_000 {
        same += (previous == obs) as u64;
        previous.copy_from_slice(&obs);
        adv.advise(&obs);
        let a = if rng.random::<f64>() < 0.5 && adv.exploration_weights(&mut w) {
            (0..5).find(|&a| w[a] > 0.5).unwrap()
        } else {
            rng.random_range(0..5)
        };
        if env.step(a, &mut obs).done() {
            env.reset(None, &mut obs);
            adv.on_reset(&obs);
        }
    }
    let (hits, misses) = adv.memo_stats();
    println!(
        "memo hits {hits}, misses {misses}: hit rate {:.3}",
        hits as f64 / (hits + misses) as f64
    );
    println!(
        "observation unchanged from the previous step: {:.3}",
        same as f64 / 500_000.0
    );
}

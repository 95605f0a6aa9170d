//! `MiniGridFeatures` allocates nothing in steady state: its `signature` and `write`, and the
//! advisor's step around them, on DoorKey and on random mission-bearing views. Counted by a
//! global allocator in its own test binary (counts are per thread).

use rand::{RngExt, SeedableRng};
use srdqn_advisor::{Advisor, Facts, FeatureMap, MiniGridFeatures, Mode, Signature, rules};
use srdqn_dqn::Guidance;
use srdqn_env::minigrid::{Action, VIEW_LEN};
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, EnvSpec, Environment};

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

fn paper_rules() -> [(&'static str, &'static str); 2] {
    [
        ("p.lp", rules::DOORKEY_POLICY),
        ("a.lp", rules::DOORKEY_ACTION_MAP),
    ]
}

/// Observations of a DoorKey walk (uniform actions), recorded before anything is counted, with
/// `true` where an episode starts.
fn doorkey_walk(env: &mut DoorKey, steps: usize) -> Vec<(bool, Vec<u8>)> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(1), &mut obs);
    let mut walk = vec![(true, obs.clone())];
    for _ in 1..steps {
        let done = env
            .step(rng.random_range(0..env.spec().num_actions()), &mut obs)
            .done();
        if done {
            env.reset(None, &mut obs);
        }
        walk.push((done, obs.clone()));
    }
    walk
}

/// Random mission-bearing observations (`[150]`): every object kind, colour and door state in
/// random cells, a random carried object and mission; an episode starts every 40.
fn random_views(n: usize) -> Vec<(bool, Vec<u8>)> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
    (0..n)
        .map(|t| {
            let mut obs = Vec::with_capacity(VIEW_LEN + 3);
            for _ in 0..VIEW_LEN / 3 {
                let cell = match rng.random_range(0..10) {
                    0..=5 => [1, 0, 0],
                    6 => [2, 5, 0],
                    _ => [
                        rng.random_range(4..9),
                        rng.random_range(0..6),
                        rng.random_range(0..3),
                    ],
                };
                obs.extend_from_slice(&cell);
            }
            obs.extend_from_slice(&[
                rng.random_range(0..2),
                rng.random_range(4..8),
                rng.random_range(0..6),
            ]);
            (t % 40 == 0, obs)
        })
        .collect()
}

/// Allocations of the second of two passes of `signature` then `write` over `walk`.
fn feature_map_allocations(features: &mut MiniGridFeatures, walk: &[(bool, Vec<u8>)]) -> usize {
    let (mut sig, mut facts) = (Signature::default(), Facts::default());
    let mut counted = 0;
    for pass in 0..2 {
        let before = srdqn_testkit::allocations();
        for (start, obs) in walk {
            if *start {
                features.reset();
            }
            sig.clear();
            assert!(features.signature(obs, &mut sig));
            facts.clear();
            features.write(obs, &mut facts);
        }
        if pass == 1 {
            counted = srdqn_testkit::allocations() - before;
        }
    }
    counted
}

/// Allocations of the second of two passes of the advisor's step over `walk`, and the steps
/// of that pass with advice (so that the reasoner's path was taken).
fn advisor_allocations(
    adv: &mut Advisor<MiniGridFeatures>,
    walk: &[(bool, Vec<u8>)],
    n: usize,
) -> (usize, usize) {
    let (mut w, mut q) = (vec![0.0; n], vec![0.5f32; n]);
    let (mut counted, mut advised) = (0, 0);
    for pass in 0..2 {
        let before = srdqn_testkit::allocations();
        for (t, (start, obs)) in walk.iter().enumerate() {
            if *start {
                adv.on_reset(obs);
                adv.take_stats();
            }
            adv.advise(obs);
            advised += usize::from(pass == 1 && adv.suggested().next().is_some());
            adv.rescale_q(0.3, &mut q);
            adv.exploration_weights(&mut w);
            adv.on_action(t % n, true);
        }
        if pass == 1 {
            counted = srdqn_testkit::allocations() - before;
        }
    }
    (counted, advised)
}

#[test]
fn signature_write_and_advice_allocate_nothing() {
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys: 2,
        actions: ActionSet::Minigrid,
        ..Default::default()
    })
    .unwrap();
    let walk = doorkey_walk(&mut env, 10_000);
    let spec = env.spec().clone();
    check(
        MiniGridFeatures::new(),
        &paper_rules(),
        &spec,
        &walk,
        100,
        "DoorKey",
    );

    let views = random_views(10_000);
    let spec = EnvSpec {
        name: "random views".into(),
        obs_shape: vec![VIEW_LEN + 3],
        obs_high: 10,
        obs_highs: Vec::new(),
        action_names: Action::ALL.iter().map(|a| a.name()).collect(),
    };
    let mission_rules = [
        (
            "p.lp",
            "pickup(X) :- wanted(X), notcarrying.\n\
             open(D) :- door(D), closed(D), seen_locked(E), color(D,C), color(E,C).\n\
             drop :- carrying(X), not wanted(X).\n\
             do(drop) :- drop, front_empty.\n",
        ),
        ("a.lp", rules::DOORKEY_ACTION_MAP),
    ];
    check(
        MiniGridFeatures::with_mission(),
        &mission_rules,
        &spec,
        &views,
        1_000,
        "random mission views",
    );
}

/// `features` (with and without the memo) allocates nothing on `walk`, alone and in an
/// advisor over `rules`, which advises at more than `min_advised` of its steps.
fn check(
    features: MiniGridFeatures,
    rules: &[(&str, &str)],
    spec: &EnvSpec,
    walk: &[(bool, Vec<u8>)],
    min_advised: usize,
    what: &str,
) {
    for memo in [false, true] {
        let mut adv = Advisor::new(features.clone(), rules, spec, 0.8, Mode::Both).unwrap();
        adv.set_memo(memo);
        let mut map = adv.features().clone();
        assert_eq!(feature_map_allocations(&mut map, walk), 0, "{what}");
        let (allocations, advised) = advisor_allocations(&mut adv, walk, spec.num_actions());
        assert_eq!(allocations, 0, "{what}: advisor, memo {memo}");
        assert!(advised > min_advised, "{what}: advice at {advised} steps");
    }
}

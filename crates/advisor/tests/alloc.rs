//! The advisor's per-step path (feature map, reasoning, exploration weights, rescaling)
//! allocates nothing in steady state, counted by a global allocator in its own test binary.

use srdqn_advisor::{Advisor, DoorKeyFeatures, FeatureMap, Mode, OfficeFeatures, rules};
use srdqn_dqn::Guidance;
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment, OfficeWorld, OfficeWorldConfig};

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

/// Plays `steps` steps taking the first suggested action (else a fixed cycle), for `memo`
/// on and off; returns the allocations of the second half (the first half warms up).
fn allocations<F: FeatureMap>(
    env: &mut dyn Environment,
    adv: &mut Advisor<F>,
    steps: usize,
) -> usize {
    let n = env.spec().num_actions();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut w = vec![0.0; n];
    let mut q = vec![0.5f32; n];
    env.reset(Some(1), &mut obs);
    adv.on_reset(&obs);
    let mut before = 0;
    for t in 0..steps {
        if t == steps / 2 {
            before = srdqn_testkit::allocations();
        }
        adv.advise(&obs);
        adv.rescale_q(0.3, &mut q);
        let a = if adv.exploration_weights(&mut w) && t % 3 != 0 {
            (0..n).find(|&a| w[a] > 0.5).unwrap_or(0)
        } else {
            (t * 7) % n
        };
        adv.on_action(a, true);
        if env.step(a, &mut obs).done() {
            env.reset(None, &mut obs);
            adv.on_reset(&obs);
            adv.take_stats();
        }
    }
    srdqn_testkit::allocations() - before
}

#[test]
fn advising_allocates_nothing() {
    for memo in [false, true] {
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
        adv.set_memo(memo);
        assert_eq!(
            allocations(&mut env, &mut adv, 20_000),
            0,
            "DoorKey, memo {memo}"
        );

        // The shipped rules (one query per state) and the paper's (one per move: they read
        // the per-action atom `hittingDecoration`).
        for (name, policy, map) in [
            (
                "shipped",
                rules::OFFICE_DELIVER_COFFEE,
                rules::OFFICE_ACTION_MAP,
            ),
            (
                "paper",
                rules::paper::OFFICE_DELIVER_COFFEE,
                rules::paper::OFFICE_ACTION_MAP,
            ),
        ] {
            let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
            let sources = [("p.lp", policy), ("a.lp", map)];
            let mut adv = Advisor::new(
                OfficeFeatures::new(env.map()),
                &sources,
                env.spec(),
                0.8,
                Mode::Both,
            )
            .unwrap();
            adv.set_memo(memo);
            assert_eq!(
                allocations(&mut env, &mut adv, 20_000),
                0,
                "OfficeWorld, {name} rules, memo {memo}"
            );
        }
    }
}

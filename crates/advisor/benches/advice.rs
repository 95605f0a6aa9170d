//! The advisor's time per env step (features + reasoning, with and without the answer memo)
//! along a recorded random trajectory of DoorKey-8x8 with 2 keys, and OfficeWorld.
//! `cargo bench -p srdqn-advisor`

use divan::Bencher;
use rand::{RngExt, SeedableRng};
use srdqn_advisor::{Advisor, DoorKeyFeatures, FeatureMap, Mode, OfficeFeatures, rules};
use srdqn_dqn::Guidance;
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment, OfficeWorld, OfficeWorldConfig};

fn main() {
    divan::main();
}

const STEPS: usize = 20_000;

/// Observations of a random walk, with `true` where an episode starts.
fn trajectory(env: &mut dyn Environment) -> Vec<(Vec<u8>, bool)> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
    let mut obs = vec![0u8; env.spec().obs_len()];
    let n = env.spec().num_actions();
    env.reset(Some(1), &mut obs);
    let mut out = vec![(obs.clone(), true)];
    while out.len() < STEPS {
        let done = env.step(rng.random_range(0..n), &mut obs).done();
        if done {
            env.reset(None, &mut obs);
        }
        out.push((obs.clone(), done));
    }
    out
}

fn run<F: FeatureMap>(bencher: Bencher, mut advisor: Advisor<F>, steps: &[(Vec<u8>, bool)]) {
    bencher
        .counter(divan::counter::ItemsCount::new(steps.len()))
        .bench_local(|| {
            for (obs, start) in steps {
                if *start {
                    advisor.on_reset(obs);
                }
                advisor.advise(obs);
            }
            divan::black_box(advisor.suggested().count());
        });
}

fn doorkey() -> (DoorKey, Vec<(Vec<u8>, bool)>) {
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys: 2,
        actions: ActionSet::Paper,
        ..Default::default()
    })
    .unwrap();
    let steps = trajectory(&mut env);
    (env, steps)
}

#[divan::bench(args = [false, true])]
fn doorkey_8x8_2keys(bencher: Bencher, memo: bool) {
    let (env, steps) = doorkey();
    let sources = [
        ("p.lp", rules::DOORKEY_POLICY),
        ("a.lp", rules::DOORKEY_ACTION_MAP),
    ];
    let mut advisor = Advisor::new(
        DoorKeyFeatures::new(),
        &sources,
        env.spec(),
        0.8,
        Mode::Both,
    )
    .unwrap();
    advisor.set_memo(memo);
    run(bencher, advisor, &steps);
}

#[divan::bench(args = [false, true])]
fn officeworld_deliver_coffee(bencher: Bencher, memo: bool) {
    let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let steps = trajectory(&mut env);
    let sources = [
        ("p.lp", rules::OFFICE_DELIVER_COFFEE),
        ("a.lp", rules::OFFICE_ACTION_MAP),
    ];
    let mut advisor = Advisor::new(
        OfficeFeatures::new(env.map()),
        &sources,
        env.spec(),
        0.8,
        Mode::Both,
    )
    .unwrap();
    advisor.set_memo(memo);
    run(bencher, advisor, &steps);
}

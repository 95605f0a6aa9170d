//! The training loop allocates nothing per step once running: allocations are counted (global
//! allocator, own test binary) between progress reports, which come every 1024 env steps.

use srdqn_dqn::{Budget, DqnConfig, Guidance, NoGuidance, Observer, RunSpec, train};
use srdqn_dqn::{RewardMachineEnv, RmOptions};
use srdqn_env::{DoorKey, DoorKeyConfig, OfficeWorld, OfficeWorldConfig};
use srdqn_rm::RewardMachine;

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

/// Records the allocation counter at every progress report.
#[derive(Default)]
struct Marks(Vec<(u64, usize)>);

impl Observer for Marks {
    fn progress(&mut self, step: u64, _episodes: u64) {
        let n = srdqn_testkit::allocations();
        if self.0.len() == self.0.capacity() {
            return; // never grow while measuring
        }
        self.0.push((step, n));
    }
}

/// Trains on `env` and asserts that no allocation happens between the progress reports of
/// the steady state.
fn check<E: srdqn_dqn::TrainingEnv + Clone>(env: E, config: &DqnConfig, run: &RunSpec, what: &str) {
    check_guided(env, config, run, &mut NoGuidance, what);
}

/// Advice that names one action everywhere and tilts exploration and exploitation to it: the
/// learner's advice margin gets tagged transitions to work on.
struct AlwaysAdvise(usize);

impl Guidance for AlwaysAdvise {
    fn advised_mask(&self) -> u64 {
        1 << self.0
    }
    fn exploration_weights(&mut self, weights: &mut [f64]) -> bool {
        weights.fill(0.2);
        weights[self.0] = 0.8;
        true
    }
    fn rescale_q(&mut self, epsilon: f64, q: &mut [f32]) {
        q[self.0] *= 1.0 + epsilon as f32;
    }
}

fn check_guided<E: srdqn_dqn::TrainingEnv + Clone>(
    mut env: E,
    config: &DqnConfig,
    run: &RunSpec,
    guidance: &mut impl Guidance,
    what: &str,
) {
    let mut ev = env.clone();
    let mut marks = Marks(Vec::with_capacity(64));
    train(&mut env, &mut ev, config, run, guidance, &mut marks, None).unwrap();
    // After the first few reports (warm-up: buffers reach their working size), no allocation.
    let steady: Vec<_> = marks.0.iter().skip(3).collect();
    assert!(steady.len() > 5, "{what}: too few reports");
    let (first, last) = (steady[0], steady[steady.len() - 1]);
    assert_eq!(
        last.1 - first.1,
        0,
        "{what}: allocations between steps {} and {}",
        first.0,
        last.0
    );
}

#[test]
fn training_steps_allocate_nothing() {
    let config = DqnConfig {
        learning_starts: 500,
        buffer_size: 20_000,
        ..DqnConfig::default()
    };
    let run = RunSpec {
        budget: Budget::Timesteps(15_000),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };

    check(
        OfficeWorld::new(OfficeWorldConfig::default()).unwrap(),
        &config,
        &run,
        "OfficeWorld",
    );
    check(
        DoorKey::new(DoorKeyConfig::default()).unwrap(),
        &config,
        &run,
        "DoorKey-8x8",
    );
    // RM-DQN, with CRM and shaping: the wrapper's step and the extra experiences too.
    let machine = |text: &str| RewardMachine::parse("m.txt", text).unwrap();
    let options = RmOptions {
        crm: true,
        shaping: Some(srdqn_dqn::Shaping {
            rs_gamma: 0.9,
            gamma: 0.95,
        }),
    };
    check(
        RewardMachineEnv::new(
            OfficeWorld::new(OfficeWorldConfig::default()).unwrap(),
            machine(include_str!(
                "../../../machines/officeworld/deliver_coffee.txt"
            )),
            options,
        )
        .unwrap(),
        &config,
        &run,
        "OfficeWorld+RM",
    );
    check(
        RewardMachineEnv::new(
            DoorKey::new(DoorKeyConfig::default()).unwrap(),
            machine(include_str!("../../../machines/doorkey/key_door_goal.txt")),
            options,
        )
        .unwrap(),
        &config,
        &run,
        "DoorKey-8x8+RM",
    );
    // The learner's options: 3-step returns, Double DQN, advantage learning and the advice
    // margin over tagged transitions.
    let options = DqnConfig {
        extensions: srdqn_dqn::Extensions {
            n_step: 3,
            double_q: true,
            advantage_learning: 0.9,
            advice_margin: 0.1,
            ..srdqn_dqn::Extensions::default()
        },
        ..config.clone()
    };
    check_guided(
        DoorKey::new(DoorKeyConfig::default()).unwrap(),
        &options,
        &run,
        &mut AlwaysAdvise(2),
        "DoorKey-8x8, n-step + double + AL + margin",
    );
}

//! RM-DQN: the reward-machine wrapper's observation, rewards, ends and CRM experiences, on a
//! scripted environment; CRM's buffer contents and determinism of training.

use srdqn_dqn::{
    Budget, DqnConfig, Extra, NoGuidance, Observer, RewardMachineEnv, RmOptions, RowCollector,
    RunSpec, Shaping, TrainError, TrainState, TrainingEnv, train,
};
use srdqn_env::{
    EnvSpec, Environment, Labelled, OfficeWorld, OfficeWorldConfig, Proposition, Step, label_bit,
};
use srdqn_nn::NO_STATE;
use srdqn_rm::RewardMachine;

const T1: &str = include_str!("../../../../machines/officeworld/deliver_coffee.txt");

/// Replays a label script: step `t` reports `script[t]` with env reward `0.5` on the last,
/// which terminates the episode (or, with `truncate`, truncates it with reward 0). Its label
/// sets are its script's words and those of `also`.
#[derive(Clone)]
struct Scripted {
    spec: EnvSpec,
    script: Vec<&'static str>,
    t: usize,
    truncate: bool,
    also: &'static [&'static str],
}

impl Scripted {
    fn new(script: Vec<&'static str>) -> Self {
        Scripted {
            spec: EnvSpec {
                name: "Scripted".into(),
                obs_shape: vec![2],
                obs_high: 9,
                obs_highs: Vec::new(),
                action_names: vec!["go"],
            },
            script,
            t: 0,
            truncate: false,
            also: &[],
        }
    }
}

impl Environment for Scripted {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, _seed: Option<u64>, obs: &mut [u8]) {
        self.t = 0;
        obs.copy_from_slice(&[7, 0]);
    }
    fn step(&mut self, _action: usize, obs: &mut [u8]) -> Step {
        self.t += 1;
        obs.copy_from_slice(&[7, self.t as u8]);
        let last = self.t + 1 >= self.script.len();
        Step {
            reward: if last && !self.truncate { 0.5 } else { 0.0 },
            terminated: last && !self.truncate,
            truncated: last && self.truncate,
        }
    }
}

const PROPS: [Proposition; 3] = [
    Proposition {
        letter: 'f',
        meaning: "coffee",
    },
    Proposition {
        letter: 'g',
        meaning: "office",
    },
    Proposition {
        letter: 'n',
        meaning: "decoration",
    },
];

fn word_bits(word: &str) -> u32 {
    word.chars().map(label_bit).fold(0, |a, b| a | b)
}

impl Labelled for Scripted {
    fn propositions(&self) -> &'static [Proposition] {
        &PROPS
    }
    fn labels(&self) -> u32 {
        word_bits(self.script[self.t])
    }
    /// The label sets of its script.
    fn label_sets(&self) -> Vec<u32> {
        let words = self.script.iter().chain(self.also);
        let mut sets: Vec<u32> = words.map(|w| word_bits(w)).collect();
        sets.sort_unstable();
        sets.dedup();
        sets
    }
}

fn t1_env(script: Vec<&'static str>, options: RmOptions) -> RewardMachineEnv<Scripted> {
    let machine = RewardMachine::parse("t1", T1).unwrap();
    RewardMachineEnv::new(Scripted::new(script), machine, options).unwrap()
}

#[test]
fn observation_reward_and_end_follow_the_machine() {
    // Script index 0 is the reset; "f" then "" then "g" (the env also ends there, paying 0.5).
    let mut env = t1_env(
        vec!["", "f", "", "g"],
        RmOptions {
            crm: false,
            shaping: None,
        },
    );
    assert_eq!(env.spec().obs_shape, vec![4], "2 env bytes + 2 live states");
    let mut obs = [9u8; 4];
    env.reset(Some(0), &mut obs);
    assert_eq!(obs, [7, 0, 1, 0]);
    let s = env.step(0, &mut obs);
    assert_eq!((obs, s.reward, s.terminated), ([7, 1, 0, 1], 0.0, false));
    let s = env.step(0, &mut obs);
    assert_eq!((obs, s.reward, s.terminated), ([7, 2, 0, 1], 0.0, false));
    let s = env.step(0, &mut obs);
    // Terminal machine state: all zeros; env 0.5 + machine 1.
    assert_eq!((obs, s.reward, s.terminated), ([7, 3, 0, 0], 1.5, true));
    assert_eq!(env.split_reward(&s), (0.5, 1.0));
    assert_eq!(env.experiences_per_step(), 1);
    assert_eq!(env.extra(0), None);
}

#[test]
fn falling_off_terminates_and_pays_nothing() {
    let mut env = t1_env(
        vec!["", "n", "", ""],
        RmOptions {
            crm: false,
            shaping: None,
        },
    );
    let mut obs = [0u8; 4];
    env.reset(None, &mut obs);
    let s = env.step(0, &mut obs);
    assert!(s.terminated && !s.truncated);
    assert_eq!((obs, s.reward, env.state()), ([7, 1, 0, 0], 0.0, None));
}

#[test]
fn reset_labels_step_the_machine() {
    // Coffee under the start cell: the machine starts in state 1 (its slot 1).
    let mut env = t1_env(
        vec!["f", "", "g"],
        RmOptions {
            crm: false,
            shaping: None,
        },
    );
    let mut obs = [0u8; 4];
    env.reset(None, &mut obs);
    assert_eq!(obs, [7, 0, 0, 1]);
}

/// Shaping with rs_gamma 0.9 for Φ and the learner's γ = 0.5 in F, so that the two cannot be
/// mistaken for each other.
const SHAPING: Option<Shaping> = Some(Shaping {
    rs_gamma: 0.9,
    gamma: 0.5,
});

#[test]
fn shaping_adds_gamma_phi_next_minus_phi_with_the_learners_gamma() {
    // The shipped DeliverCoffee machine has 0 –f&g→ T too, but this environment never reports
    // f and g at once, so Φ is the reference's t1's: Φ(0) = −0.9, Φ(1) = −1 (rs_gamma 0.9).
    let mut env = t1_env(
        vec!["", "", "f", "g"],
        RmOptions {
            crm: false,
            shaping: SHAPING,
        },
    );
    let phi = env.potentials().unwrap().as_slice().to_vec();
    assert_eq!(phi, [-0.9, -1.0, 0.0]);
    let mut obs = [0u8; 4];
    env.reset(None, &mut obs);
    let s = env.step(0, &mut obs); // self-loop at 0: 0.5·(−0.9) + 0.9 = 0.45
    assert!((env.split_reward(&s).1 - 0.45).abs() < 1e-12, "{s:?}");
    let s = env.step(0, &mut obs); // 0 → 1: 0.5·(−1) + 0.9 = 0.4
    assert!((env.split_reward(&s).1 - 0.4).abs() < 1e-12);
    let s = env.step(0, &mut obs); // 1 → T with reward 1, terminal: 1 + 0.5·0 + 1 = 2
    assert!((env.split_reward(&s).1 - 2.0).abs() < 1e-12);
    assert_eq!(env.split_reward(&s).0, 0.5);
}

#[test]
fn potentials_count_a_both_at_once_guard_only_where_the_environment_reports_it() {
    // With a coffee on the office cell ("fg" in the script) the shortcut 0 –f&g→ T is real:
    // V(0) = 1, as V(1).
    let env = t1_env(
        vec!["", "fg", "f", "g"],
        RmOptions {
            crm: false,
            shaping: SHAPING,
        },
    );
    assert_eq!(env.potentials().unwrap().as_slice(), [-1.0, -1.0, 0.0]);
}

#[test]
fn a_truncated_episode_keeps_the_next_potential() {
    // The episode is cut after the coffee: the learner bootstraps from machine state 1, so the
    // last step's shaping is γ·Φ(1) − Φ(0) = 0.5·(−1) + 0.9, not 0 − Φ(0) = 0.9.
    let mut scripted = Scripted::new(vec!["", "", "f"]);
    scripted.truncate = true;
    scripted.also = &["g"];
    let machine = RewardMachine::parse("t1", T1).unwrap();
    let options = RmOptions {
        crm: true,
        shaping: SHAPING,
    };
    let mut env = RewardMachineEnv::new(scripted, machine, options).unwrap();
    let mut obs = [0u8; 4];
    env.reset(None, &mut obs);
    env.step(0, &mut obs);
    let s = env.step(0, &mut obs);
    assert!(s.truncated && !s.terminated, "{s:?}");
    assert!((env.split_reward(&s).1 - 0.4).abs() < 1e-12, "{s:?}");
    // CRM's counterfactual from state 1 on "f": its self-loop, γ·Φ(1) − Φ(1) = 0.5.
    let x = env.extra(0).unwrap();
    assert_eq!((x.state, x.next_state, x.terminated), (1, 1, false));
    assert!((x.reward - 0.5).abs() < 1e-12, "{x:?}");
    // Terminated instead: the terminal potential, 0 − Φ(0) = 0.9, and the env's 0.5.
    let mut scripted = Scripted::new(vec!["", "", "f"]);
    scripted.also = &["g"];
    let machine = RewardMachine::parse("t1", T1).unwrap();
    let mut env = RewardMachineEnv::new(scripted, machine, options).unwrap();
    env.reset(None, &mut obs);
    env.step(0, &mut obs);
    let s = env.step(0, &mut obs);
    assert!(s.terminated);
    assert!((env.split_reward(&s).1 - 0.9).abs() < 1e-12, "{s:?}");
}

#[test]
fn crm_gives_one_experience_per_other_live_state() {
    let mut env = t1_env(
        vec!["", "f", "g", ""],
        RmOptions {
            crm: true,
            shaping: None,
        },
    );
    assert_eq!(
        env.experiences_per_step(),
        2,
        "t1 has 2 non-terminal states"
    );
    let mut obs = [0u8; 4];
    env.reset(None, &mut obs);
    env.step(0, &mut obs); // real: 0 → 1 on f
    // The other state, 1, on "f": its self-loop (!g&!n), reward 0.
    let x = env.extra(0).unwrap();
    assert_eq!(
        x,
        Extra {
            state: 1,
            next_state: 1,
            reward: 0.0,
            terminated: false
        }
    );
    assert_eq!(env.extra(1), None);
    env.step(0, &mut obs); // real: 1 → T on g (reward 1)
    // The other state, 0, on "g": its self-loop (!f&!n).
    assert_eq!(
        env.extra(0),
        Some(Extra {
            state: 0,
            next_state: 0,
            reward: 0.0,
            terminated: false
        })
    );
}

/// Keeps the final state.
#[derive(Default)]
struct Final(RowCollector, Option<TrainState>);

impl Observer for Final {
    fn episode(&mut self, row: &srdqn_dqn::EpisodeRow) -> Result<(), TrainError> {
        self.0.episode(row)
    }
    fn evaluation(
        &mut self,
        row: &srdqn_dqn::EvalRow,
        online: &srdqn_nn::QNetwork,
    ) -> Result<(), TrainError> {
        self.0.evaluation(row, online)
    }
    fn finished(&mut self, state: &TrainState) -> Result<(), TrainError> {
        self.1 = Some(state.clone());
        Ok(())
    }
}

fn office_rm(crm: bool) -> RewardMachineEnv<OfficeWorld> {
    let machine = RewardMachine::parse("t1", T1).unwrap();
    let env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    RewardMachineEnv::new(env, machine, RmOptions { crm, shaping: None }).unwrap()
}

fn train_office(crm: bool, steps: u64) -> Final {
    let mut env = office_rm(crm);
    let mut eval_env = env.clone();
    let config = DqnConfig {
        learning_starts: 200,
        ..DqnConfig::default()
    };
    let run = RunSpec {
        budget: Budget::Timesteps(steps),
        eval_freq: 1000,
        n_eval_episodes: 2,
        ..RunSpec::default()
    };
    let mut out = Final::default();
    train(
        &mut env,
        &mut eval_env,
        &config,
        &run,
        &mut NoGuidance,
        &mut out,
        None,
    )
    .unwrap();
    out
}

#[test]
fn crm_stores_every_live_state_per_step_on_shared_frames() {
    let steps = 1500;
    let out = train_office(true, steps);
    let buffer = &out.1.as_ref().unwrap().buffer;
    assert_eq!(buffer.total_pushed(), 2 * steps, "2 experiences per step");
    // Each step's pair: the real one and the other state, on the same frames and action.
    for seq in (0..buffer.total_pushed()).step_by(2) {
        let (a, b) = (buffer.get(seq).unwrap(), buffer.get(seq + 1).unwrap());
        assert_eq!((a.obs, a.next_obs, a.action), (b.obs, b.next_obs, b.action));
        let ([ua, _], [ub, vb]) = (a.states.unwrap(), b.states.unwrap());
        assert_ne!(ua, ub, "step {}: two different machine states", seq / 2);
        assert!(ua < 2 && ub < 2);
        assert!(vb < 2 || vb == NO_STATE);
        // A counterfactual that reaches the terminal state ends its episode.
        if vb == NO_STATE {
            assert!(b.terminated);
        }
    }
    // The frames are shared: the buffer holds the env observation once per step.
    let plain = train_office(false, steps);
    let plain_buffer = &plain.1.as_ref().unwrap().buffer;
    assert_eq!(plain_buffer.total_pushed(), steps);
    assert_eq!(buffer.n_frames(), plain_buffer.n_frames());
}

#[test]
fn rm_dqn_training_is_deterministic() {
    for crm in [false, true] {
        let (a, b) = (train_office(crm, 3000), train_office(crm, 3000));
        let strip = |r: &RowCollector| {
            r.episodes
                .iter()
                .map(|e| {
                    let mut e = e.clone();
                    e.wall_time = 0.0;
                    e.guidance.nanos = 0;
                    e
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(&a.0), strip(&b.0));
        assert_eq!(a.0.evaluations, b.0.evaluations);
        let (sa, sb) = (a.1.unwrap(), b.1.unwrap());
        assert_eq!(sa.online.params(), sb.online.params());
        assert!(!a.0.episodes.is_empty());
        // The environment's return and the machine's are apart: OfficeWorld pays 1 − 0.9·t/T
        // on delivery, the machine 1 (an episode's return is at most 1, so a delivered
        // episode has added reward 1).
        for e in &a.0.episodes {
            assert!(
                e.ret <= 1.0 && (e.added_return == 0.0 || e.added_return == 1.0),
                "{e:?}"
            );
            assert_eq!(e.ret > 0.0, e.added_return == 1.0, "{e:?}");
        }
    }
}

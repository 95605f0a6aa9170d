//! DQN: ε schedules, determinism, learning a small task, and the guidance hooks.

use srdqn_dqn::{
    Budget, DqnConfig, ExplorationSchedule, Guidance, NoGuidance, ObsEncoding, RowCollector,
    RunSpec, Summary, TrainError, epsilon, train,
};
use srdqn_env::{EnvSpec, Environment, OfficeWorld, OfficeWorldConfig, Step};

/// Trains `env` from scratch (evaluations on a copy of it), recording every row.
fn train_recorded<E: srdqn_dqn::TrainingEnv + Clone, G: Guidance>(
    env: &mut E,
    config: &DqnConfig,
    run: &RunSpec,
    guidance: &mut G,
) -> Result<(Summary, RowCollector), TrainError> {
    let mut eval_env = env.clone();
    let mut rec = RowCollector::default();
    let summary = train(env, &mut eval_env, config, run, guidance, &mut rec, None)?;
    Ok((summary, rec))
}

/// A corridor of `n` cells: action 1 moves right, 0 left; reaching the right end pays 1.
/// Counts how often each action was taken.
#[derive(Clone)]
struct Corridor {
    spec: EnvSpec,
    pos: usize,
    t: u32,
    taken: [u64; 2],
}

impl Corridor {
    fn new(n: usize) -> Self {
        Corridor {
            spec: EnvSpec {
                name: "Corridor".into(),
                obs_shape: vec![n],
                obs_high: 1,
                obs_highs: Vec::new(),
                action_names: vec!["left", "right"],
            },
            pos: 0,
            t: 0,
            taken: [0; 2],
        }
    }
    fn write(&self, obs: &mut [u8]) {
        obs.fill(0);
        obs[self.pos] = 1;
    }
}

impl srdqn_dqn::TrainingEnv for Corridor {}

impl Environment for Corridor {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, _seed: Option<u64>, obs: &mut [u8]) {
        self.pos = 0;
        self.t = 0;
        self.write(obs);
    }
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        self.taken[action] += 1;
        self.t += 1;
        let n = self.spec.obs_shape[0];
        self.pos = if action == 1 {
            (self.pos + 1).min(n - 1)
        } else {
            self.pos.saturating_sub(1)
        };
        self.write(obs);
        let terminated = self.pos == n - 1;
        Step {
            reward: terminated as u8 as f64,
            terminated,
            truncated: self.t >= 30,
        }
    }
}

fn small_config() -> DqnConfig {
    DqnConfig {
        learning_rate: 1e-3,
        buffer_size: 10_000,
        learning_starts: 500,
        target_update_interval: 250,
        exploration_fraction: 0.3,
        gamma: 0.9,
        ..DqnConfig::default()
    }
}

#[test]
fn sb3_schedule_is_linear_then_constant() {
    let c = DqnConfig::default(); // 1.0 → 0.05 over 10% of the budget
    let b = Budget::Timesteps(1000);
    assert_eq!(epsilon(&c, b, 0, 0), 1.0);
    assert!((epsilon(&c, b, 50, 0) - 0.525).abs() < 1e-12);
    assert_eq!(epsilon(&c, b, 100, 0), 0.05);
    assert_eq!(epsilon(&c, b, 900, 0), 0.05);
}

#[test]
fn paper_schedule_follows_episodes_or_steps() {
    let c = DqnConfig {
        exploration_schedule: ExplorationSchedule::Paper,
        exploration_initial_eps: 1.0,
        exploration_final_eps: 0.3,
        exploration_fraction: 0.3,
        ..DqnConfig::default()
    };
    // Episodes budget: ε_f at episode ε_r·E = 30.
    let e = Budget::Episodes(100);
    assert!((epsilon(&c, e, 12345, 15) - 0.65).abs() < 1e-12);
    assert_eq!(epsilon(&c, e, 0, 30), 0.3);
    // Steps budget: the fraction of env steps.
    let s = Budget::Timesteps(1000);
    assert!((epsilon(&c, s, 150, 7) - 0.65).abs() < 1e-12);
}

#[test]
fn paper_schedule_changes_only_at_episode_ends() {
    let config = DqnConfig {
        exploration_schedule: ExplorationSchedule::Paper,
        ..small_config()
    };
    let run = RunSpec {
        budget: Budget::Timesteps(3000),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };
    let mut env = Corridor::new(6);
    let (_, rec) = train_recorded(&mut env, &config, &run, &mut NoGuidance).unwrap();
    for row in &rec.episodes {
        assert_eq!(
            row.epsilon,
            epsilon(&config, run.budget, row.step, row.episode)
        );
    }
}

#[test]
fn same_seed_same_metrics_other_seed_other_metrics() {
    let run = |seed| {
        let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
        let config = DqnConfig {
            learning_starts: 300,
            buffer_size: 5_000,
            ..DqnConfig::default()
        };
        let spec = RunSpec {
            seed,
            budget: Budget::Timesteps(4_000),
            eval_freq: 2_000,
            n_eval_episodes: 2,
            ..RunSpec::default()
        };
        let (_, rec) = train_recorded(&mut env, &config, &spec, &mut NoGuidance).unwrap();
        let rows: Vec<String> = rec
            .episodes
            .iter()
            .map(deterministic)
            .chain(rec.evaluations.iter().map(|e| format!("{e:?}")))
            .collect();
        rows
    };
    let a = run(7);
    assert!(a.len() > 10);
    assert_eq!(a, run(7));
    assert_ne!(a, run(8));
}

#[test]
fn learns_the_corridor() {
    let mut env = Corridor::new(6);
    let run = RunSpec {
        budget: Budget::Timesteps(8_000),
        eval_freq: 0,
        n_eval_episodes: 5,
        ..RunSpec::default()
    };
    let (summary, rec) = train_recorded(&mut env, &small_config(), &run, &mut NoGuidance).unwrap();
    let eval = summary.final_eval.unwrap();
    assert_eq!(eval.success_rate, 1.0, "{eval:?}");
    assert_eq!(eval.mean_length, 5.0, "shortest path: {eval:?}");
    assert!(summary.gradient_steps > 1_500);
    assert!(rec.episodes.iter().any(|r| r.mean_loss.is_some()));
}

/// Guidance that always advises "left" in exploration and boosts "left" in exploitation.
struct AlwaysLeft {
    boost: bool,
}

impl Guidance for AlwaysLeft {
    fn exploration_weights(&mut self, w: &mut [f64]) -> bool {
        w[0] = 1.0;
        w[1] = 0.0;
        true
    }
    fn rescale_q(&mut self, _eps: f64, q: &mut [f32]) {
        if self.boost {
            q[0] = f32::INFINITY;
        }
    }
}

#[test]
fn guidance_steers_exploration_and_exploitation() {
    let run = RunSpec {
        budget: Budget::Timesteps(2_000),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };
    // Exploration only (ε stays 1): every action follows the advice.
    let config = DqnConfig {
        exploration_final_eps: 1.0,
        ..small_config()
    };
    let mut env = Corridor::new(6);
    train_recorded(&mut env, &config, &run, &mut AlwaysLeft { boost: false }).unwrap();
    assert_eq!(env.taken, [2_000, 0]);
    // Warm-up unguided when asked: right moves appear.
    let unguided = RunSpec {
        guide_warmup: false,
        ..run.clone()
    };
    let mut env = Corridor::new(6);
    train_recorded(
        &mut env,
        &config,
        &unguided,
        &mut AlwaysLeft { boost: false },
    )
    .unwrap();
    assert!(env.taken[1] > 100, "{:?}", env.taken);
    // Exploitation only (ε = 0 after warm-up): the rescaled Q picks left.
    let greedy = DqnConfig {
        exploration_initial_eps: 0.0,
        exploration_final_eps: 0.0,
        learning_starts: 0,
        ..small_config()
    };
    let mut env = Corridor::new(6);
    train_recorded(&mut env, &greedy, &run, &mut AlwaysLeft { boost: true }).unwrap();
    assert_eq!(env.taken, [2_000, 0]);
}

#[test]
fn bad_hyperparameters_name_the_key() {
    let mut env = Corridor::new(6);
    for (config, key) in [
        (
            DqnConfig {
                gamma: 1.5,
                ..DqnConfig::default()
            },
            "gamma",
        ),
        (
            DqnConfig {
                train_freq: 0,
                ..DqnConfig::default()
            },
            "train_freq",
        ),
        (
            DqnConfig {
                tau: 0.0,
                ..DqnConfig::default()
            },
            "tau",
        ),
        (
            DqnConfig {
                policy: srdqn_dqn::Policy::CnnPolicy,
                ..DqnConfig::default()
            },
            "policy",
        ),
    ] {
        let err =
            train_recorded(&mut env, &config, &RunSpec::default(), &mut NoGuidance).unwrap_err();
        assert!(err.to_string().contains(key), "{err}");
    }
    // A buffer that cannot be allocated is refused with its size, not an abort.
    let huge = DqnConfig {
        buffer_size: 1 << 40,
        ..DqnConfig::default()
    };
    let episodes = RunSpec {
        budget: Budget::Episodes(10),
        ..RunSpec::default()
    };
    let err = train_recorded(&mut env, &huge, &episodes, &mut NoGuidance).unwrap_err();
    assert!(
        err.to_string().contains("buffer_size") && err.to_string().contains("GB"),
        "{err}"
    );
}

/// Keeps the first checkpoint's state and how many rows came before it.
#[derive(Default)]
struct Snapshot {
    rec: RowCollector,
    first: Option<(srdqn_dqn::TrainState, usize, usize)>,
}

impl srdqn_dqn::Observer for Snapshot {
    fn episode(&mut self, row: &srdqn_dqn::EpisodeRow) -> Result<(), srdqn_dqn::TrainError> {
        self.rec.episode(row)
    }
    fn evaluation(
        &mut self,
        row: &srdqn_dqn::EvalRow,
        online: &srdqn_nn::QNetwork,
    ) -> Result<(), srdqn_dqn::TrainError> {
        self.rec.evaluation(row, online)
    }
    fn checkpoint(&mut self, state: &srdqn_dqn::TrainState) -> Result<(), srdqn_dqn::TrainError> {
        if self.first.is_none() {
            self.first = Some((
                state.clone(),
                self.rec.episodes.len(),
                self.rec.evaluations.len(),
            ));
        }
        Ok(())
    }
}

#[test]
fn resuming_a_checkpoint_gives_the_uninterrupted_run() {
    let config = DqnConfig {
        learning_starts: 300,
        buffer_size: 5_000,
        ..DqnConfig::default()
    };
    let run = RunSpec {
        seed: 3,
        budget: Budget::Timesteps(6_000),
        eval_freq: 1_000,
        n_eval_episodes: 2,
        checkpoint_freq: 2_000,
        ..RunSpec::default()
    };
    let strip = |rows: &[srdqn_dqn::EpisodeRow]| -> Vec<String> {
        rows.iter().map(deterministic).collect()
    };
    let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let mut ev = env.clone();
    let mut whole = Snapshot::default();
    train(
        &mut env,
        &mut ev,
        &config,
        &run,
        &mut NoGuidance,
        &mut whole,
        None,
    )
    .unwrap();
    let (state, n_episodes, n_evals) = whole.first.take().expect("a checkpoint");
    assert!(state.step >= 2_000 && n_episodes > 0);
    let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let mut ev = env.clone();
    let mut rest = RowCollector::default();
    train(
        &mut env,
        &mut ev,
        &config,
        &run,
        &mut NoGuidance,
        &mut rest,
        Some(state),
    )
    .unwrap();
    assert_eq!(
        strip(&rest.episodes),
        strip(&whole.rec.episodes[n_episodes..])
    );
    assert_eq!(rest.evaluations, whole.rec.evaluations[n_evals..].to_vec());
}

/// Five actions, nothing to learn: counts the actions taken.
#[derive(Clone)]
struct Counter {
    spec: EnvSpec,
    t: u32,
    taken: [u64; 5],
}

impl srdqn_dqn::TrainingEnv for Counter {}

impl Environment for Counter {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, _seed: Option<u64>, obs: &mut [u8]) {
        self.t = 0;
        obs.fill(0);
    }
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        self.taken[action] += 1;
        self.t += 1;
        obs[0] = (self.t % 3) as u8;
        Step {
            reward: 0.0,
            terminated: false,
            truncated: self.t >= 20,
        }
    }
}

/// SR-Exploration weights (Eq. 3): ρ for suggested actions {1, 3}, 1 − ρ for the others.
struct Suggest {
    rho: f64,
}

impl Guidance for Suggest {
    fn exploration_weights(&mut self, w: &mut [f64]) -> bool {
        for (a, x) in w.iter_mut().enumerate() {
            *x = if a == 1 || a == 3 {
                self.rho
            } else {
                1.0 - self.rho
            };
        }
        true
    }
}

#[test]
fn guided_exploration_follows_its_weights() {
    let spec = EnvSpec {
        name: "Counter".into(),
        obs_shape: vec![2],
        obs_high: 2,
        obs_highs: Vec::new(),
        action_names: vec!["a", "b", "c", "d", "e"],
    };
    let mut env = Counter {
        spec,
        t: 0,
        taken: [0; 5],
    };
    // ε = 1 throughout: every action is an exploration draw.
    let config = DqnConfig {
        exploration_final_eps: 1.0,
        learning_starts: 100_000,
        ..small_config()
    };
    let n = 60_000u64;
    let run = RunSpec {
        budget: Budget::Timesteps(n),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };
    train_recorded(&mut env, &config, &run, &mut Suggest { rho: 0.8 }).unwrap();
    // Normalised: 0.8 / (2·0.8 + 3·0.2) for suggested, 0.2 / 2.2 for the others.
    let p = [0.2, 0.8, 0.2, 0.8, 0.2].map(|w| w / 2.2);
    let chi2: f64 = env
        .taken
        .iter()
        .zip(p)
        .map(|(&o, p)| {
            let e = p * n as f64;
            (o as f64 - e).powi(2) / e
        })
        .sum();
    // χ²(4) upper 0.1% point is 18.47.
    assert!(chi2 < 18.47, "chi2 {chi2:.2}, counts {:?}", env.taken);
    assert_eq!(env.taken.iter().sum::<u64>(), n);
}

#[test]
fn divergence_stops_the_run_with_a_clear_error() {
    // An absurd learning rate makes the weights overflow within a few hundred updates.
    let config = DqnConfig {
        learning_rate: 1e30,
        ..small_config()
    };
    let mut env = Corridor::new(6);
    let run = RunSpec {
        budget: Budget::Timesteps(20_000),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };
    let err = train_recorded(&mut env, &config, &run, &mut NoGuidance).unwrap_err();
    assert!(
        matches!(err, srdqn_dqn::TrainError::NonFinite { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("NaN or infinite"), "{err}");
}

#[test]
fn double_dqn_learns_the_corridor_too() {
    let mut env = Corridor::new(6);
    let run = RunSpec {
        budget: Budget::Timesteps(8_000),
        eval_freq: 0,
        n_eval_episodes: 5,
        ..RunSpec::default()
    };
    let config = DqnConfig {
        extensions: srdqn_dqn::Extensions {
            double_q: true,
            ..srdqn_dqn::Extensions::default()
        },
        ..small_config()
    };
    let (summary, _) = train_recorded(&mut env, &config, &run, &mut NoGuidance).unwrap();
    let eval = summary.final_eval.unwrap();
    assert_eq!(
        (eval.success_rate, eval.mean_length),
        (1.0, 5.0),
        "{eval:?}"
    );
}

/// A row without its timing fields (wall time, advisor time): what must be identical across
/// runs of the same config and seed.
fn deterministic(row: &srdqn_dqn::EpisodeRow) -> String {
    let mut row = row.clone();
    row.wall_time = 0.0;
    row.guidance.nanos = 0;
    format!("{row:?}")
}

#[path = "suite/rm.rs"]
mod rm;

/// Stops the run at its first episode end (`train` then returns an error).
struct StopAtOnce;

impl srdqn_dqn::Observer for StopAtOnce {
    fn stop_requested(&self) -> bool {
        true
    }
}

#[test]
fn train_gives_the_thread_back_its_denormal_setting() {
    // MXCSR is per thread: a fresh thread, so that no other test's setting is seen.
    std::thread::spawn(|| {
        let config = small_config();
        let run = RunSpec {
            budget: Budget::Timesteps(600),
            n_eval_episodes: 0,
            ..RunSpec::default()
        };
        let cpu_flushes = srdqn_nn::flush_denormals(); // false where there is no MXCSR
        for before in [false, true] {
            srdqn_nn::set_flush_denormals(before);
            assert_eq!(srdqn_nn::denormals_flushed(), before && cpu_flushes);
            // A run that ends normally...
            let mut env = Corridor::new(6);
            train_recorded(&mut env, &config, &run, &mut NoGuidance).unwrap();
            assert_eq!(
                srdqn_nn::denormals_flushed(),
                before && cpu_flushes,
                "after a completed run (before: {before})"
            );
            // ...and one that returns an error.
            let mut env = Corridor::new(6);
            let mut eval_env = env.clone();
            let err = train(
                &mut env,
                &mut eval_env,
                &config,
                &run,
                &mut NoGuidance,
                &mut StopAtOnce,
                None,
            )
            .unwrap_err();
            assert!(matches!(err, TrainError::Interrupted { .. }), "{err}");
            assert_eq!(
                srdqn_nn::denormals_flushed(),
                before && cpu_flushes,
                "after an interrupted run (before: {before})"
            );
        }
    })
    .join()
    .unwrap();
}

/// Advises action 3 everywhere, and does nothing else: only the margin loss can see it.
struct AdviseThree;

impl Guidance for AdviseThree {
    fn advised_mask(&self) -> u64 {
        1 << 3
    }
}

/// Keeps the final online network.
#[derive(Default)]
struct KeepFinal(Option<srdqn_nn::QNetwork>);

impl srdqn_dqn::Observer for KeepFinal {
    fn episode(&mut self, _row: &srdqn_dqn::EpisodeRow) -> Result<(), TrainError> {
        Ok(())
    }
    fn evaluation(
        &mut self,
        _row: &srdqn_dqn::EvalRow,
        _online: &srdqn_nn::QNetwork,
    ) -> Result<(), TrainError> {
        Ok(())
    }
    fn finished(&mut self, state: &srdqn_dqn::TrainState) -> Result<(), TrainError> {
        self.0 = Some(state.online.clone());
        Ok(())
    }
}

/// Trains from scratch (evaluations on a copy) and returns the final online network.
fn train_final<E: srdqn_dqn::TrainingEnv + Clone, G: Guidance>(
    env: &mut E,
    config: &DqnConfig,
    run: &RunSpec,
    guidance: &mut G,
) -> srdqn_nn::QNetwork {
    let mut eval_env = env.clone();
    let mut keep = KeepFinal::default();
    train(env, &mut eval_env, config, run, guidance, &mut keep, None).unwrap();
    keep.0.expect("the final state was handed over")
}

#[test]
fn the_advice_margin_teaches_the_network_the_advised_action() {
    // Every reward is 0: the TD loss alone leaves all Q-values near 0, with no preference.
    // The margin loss makes action 3 lead the others by about the margin in every state.
    let lead_of_three = |advice_margin: f64| {
        let mut env = Counter {
            spec: EnvSpec {
                name: "Counter".into(),
                obs_shape: vec![2],
                obs_high: 2,
                obs_highs: Vec::new(),
                action_names: vec!["a", "b", "c", "d", "e"],
            },
            t: 0,
            taken: [0; 5],
        };
        let config = DqnConfig {
            extensions: srdqn_dqn::Extensions {
                advice_margin,
                ..srdqn_dqn::Extensions::default()
            },
            ..small_config()
        };
        let run = RunSpec {
            budget: Budget::Timesteps(20_000),
            n_eval_episodes: 0,
            ..RunSpec::default()
        };
        let mut net = train_final(&mut env, &config, &run, &mut AdviseThree);
        // The smallest lead of action 3 over the best other action, over the 3 observations.
        (0..3u8)
            .map(|t| {
                let q = net.q_values_one(&[t, 0]).unwrap().to_vec();
                let other = (0..5)
                    .filter(|&a| a != 3)
                    .map(|a| q[a])
                    .fold(f32::NEG_INFINITY, f32::max);
                q[3] - other
            })
            .fold(f32::INFINITY, f32::min)
    };
    let with = lead_of_three(0.5);
    let without = lead_of_three(0.0);
    assert!(
        with > 0.3,
        "lead of the advised action with the margin: {with}"
    );
    assert!(without < 0.1, "lead without the margin: {without}");
}

#[test]
fn the_advice_margin_refuses_more_actions_than_a_byte_holds() {
    let mut env = Counter {
        spec: EnvSpec {
            name: "Wide".into(),
            obs_shape: vec![2],
            obs_high: 2,
            obs_highs: Vec::new(),
            action_names: vec!["a"; 9],
        },
        t: 0,
        taken: [0; 5],
    };
    let config = DqnConfig {
        extensions: srdqn_dqn::Extensions {
            advice_margin: 0.5,
            ..srdqn_dqn::Extensions::default()
        },
        ..small_config()
    };
    let Err(err) = train_recorded(&mut env, &config, &RunSpec::default(), &mut AdviseThree) else {
        panic!("9 actions do not fit in the advice byte");
    };
    assert!(err.to_string().contains("advice_margin"), "{err}");
}

#[test]
fn advantage_learning_widens_the_action_gap() {
    // In the corridor, "right" is best everywhere; Q-learning's gap to "left" at cell s is
    // V(s) − γ·V(s − 1), advantage learning's about 1 / (1 − α) times that.
    let smallest_gap = |advantage_learning: f64| {
        let mut env = Corridor::new(5);
        let config = DqnConfig {
            extensions: srdqn_dqn::Extensions {
                advantage_learning,
                ..srdqn_dqn::Extensions::default()
            },
            ..small_config()
        };
        let run = RunSpec {
            budget: Budget::Timesteps(20_000),
            n_eval_episodes: 0,
            ..RunSpec::default()
        };
        let mut net = train_final(&mut env, &config, &run, &mut NoGuidance);
        (0..4)
            .map(|cell| {
                let mut obs = [0u8; 5];
                obs[cell] = 1;
                let q = net.q_values_one(&obs).unwrap();
                q[1] - q[0]
            })
            .fold(f32::INFINITY, f32::min)
    };
    let (plain, widened) = (smallest_gap(0.0), smallest_gap(0.9));
    assert!(plain > 0.0, "Q-learning ranks right first: gap {plain}");
    assert!(
        widened > 2.0 * plain,
        "gap {widened} with α = 0.9, {plain} without"
    );
}

#[test]
fn n_step_returns_learn_the_true_values() {
    // In the corridor of 6 cells, Q*(s, right) = γ^(4 − s) (the reward 1 on reaching cell 5).
    // Bootstrapping the 3-step sum with γ instead of γ³ would overestimate it (γ·Q* would
    // become γ^(4 − s − 2)), and a return running past an episode's end would mix in the
    // next episode's start.
    let mut env = Corridor::new(6);
    let config = DqnConfig {
        extensions: srdqn_dqn::Extensions {
            n_step: 3,
            ..srdqn_dqn::Extensions::default()
        },
        ..small_config()
    };
    let run = RunSpec {
        budget: Budget::Timesteps(20_000),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };
    let mut net = train_final(&mut env, &config, &run, &mut NoGuidance);
    for cell in 0..5 {
        let mut obs = [0u8; 6];
        obs[cell] = 1;
        let q = net.q_values_one(&obs).unwrap()[1];
        let want = 0.9f32.powi(4 - cell as i32);
        assert!(
            (q - want).abs() < 0.08,
            "cell {cell}: Q(right) {q}, Q* {want}"
        );
    }
}

/// One-step episodes: the observation is one number `k` of 0..=9 (its spec says so), and
/// action `k % 2` earns 1. As one input, parity is a saw-tooth a small ReLU network cannot
/// draw; one-hot, it is a weight per value.
#[derive(Clone)]
struct Parity {
    spec: EnvSpec,
    k: u8,
    draws: u64,
}

impl srdqn_dqn::TrainingEnv for Parity {}

impl Environment for Parity {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, _seed: Option<u64>, obs: &mut [u8]) {
        // A fixed cycle through 0..=9 (7 is prime to 10) keeps every value frequent.
        self.draws += 1;
        self.k = (self.draws * 7 % 10) as u8;
        obs[0] = self.k;
    }
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        obs[0] = self.k;
        Step {
            reward: (action == (self.k % 2) as usize) as u8 as f64,
            terminated: true,
            truncated: false,
        }
    }
}

fn parity() -> Parity {
    Parity {
        spec: EnvSpec {
            name: "Parity".into(),
            obs_shape: vec![1],
            obs_high: 9,
            obs_highs: vec![9],
            action_names: vec!["even", "odd"],
        },
        k: 0,
        draws: 0,
    }
}

#[test]
fn one_hot_observations_learn_what_raw_values_hide() {
    let mut env = parity();
    let config = DqnConfig {
        net_arch: vec![8],
        extensions: srdqn_dqn::Extensions {
            obs_encoding: ObsEncoding::OneHot,
            ..srdqn_dqn::Extensions::default()
        },
        ..small_config()
    };
    let run = RunSpec {
        budget: Budget::Timesteps(5_000),
        n_eval_episodes: 0,
        ..RunSpec::default()
    };
    let mut net = train_final(&mut env, &config, &run, &mut NoGuidance);
    assert_eq!(net.config().input_len(), 10);
    for k in 0..10u8 {
        assert_eq!(net.act_greedy(&[k]).unwrap(), (k % 2) as usize, "value {k}");
    }
    // Values beyond the spec's highs are refused, not wrapped into another input.
    assert!(net.q_values_one(&[10]).is_err());
}

#[test]
fn one_hot_is_refused_where_it_does_not_apply() {
    for (config, key) in [
        (
            DqnConfig {
                policy: srdqn_dqn::Policy::CnnPolicy,
                extensions: srdqn_dqn::Extensions {
                    obs_encoding: ObsEncoding::OneHot,
                    ..srdqn_dqn::Extensions::default()
                },
                ..DqnConfig::default()
            },
            "obs_encoding",
        ),
        (
            DqnConfig {
                net_arch: vec![],
                extensions: srdqn_dqn::Extensions {
                    obs_encoding: ObsEncoding::OneHot,
                    ..srdqn_dqn::Extensions::default()
                },
                ..DqnConfig::default()
            },
            "obs_encoding",
        ),
        (
            DqnConfig {
                extensions: srdqn_dqn::Extensions {
                    obs_encoding: ObsEncoding::OneHot,
                    obs_scale: 0.5,
                    ..srdqn_dqn::Extensions::default()
                },
                ..DqnConfig::default()
            },
            "obs_scale",
        ),
    ] {
        let err = config.validate().unwrap_err();
        assert!(err.to_string().contains(key), "{err}");
    }
    // One-hot cells need cells: a flat observation has none.
    let config = DqnConfig {
        extensions: srdqn_dqn::Extensions {
            obs_encoding: ObsEncoding::OneHotCells,
            ..srdqn_dqn::Extensions::default()
        },
        ..small_config()
    };
    let Err(err) = train_recorded(&mut parity(), &config, &RunSpec::default(), &mut NoGuidance)
    else {
        panic!("one-hot cells on a flat observation");
    };
    assert!(err.to_string().contains("obs_encoding"), "{err}");
}

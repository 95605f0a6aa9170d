//! The DQN training loop, top to bottom in one function ([`train`]), with SB3's order of
//! operations: act, step, store, target update, ε update, episode bookkeeping, then a training
//! round every `train_freq` steps.

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_nn::{
    Adam, AdamConfig, AdviceMargin, Arch, Discount, NetConfig, OneHot, QNetwork, ReplayBatch,
    ReplayBuffer, argmax, double_td_targets, td_targets,
};

use crate::config::{Budget, DqnConfig, ExplorationSchedule, ObsEncoding, Policy, epsilon};
use crate::guidance::Guidance;
use crate::training_env::TrainingEnv;
use crate::{Observer, TrainError};

/// Everything about a run that is not a DQN hyperparameter.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// The run's seed: every generator of the run is derived from it.
    pub seed: u64,
    /// How long to train.
    pub budget: Budget,
    /// The budget that ε's schedule and the replay buffer's cap are computed from, when not
    /// `budget` (`None`): a run trained further than first planned keeps the schedule of its
    /// first budget, so that it is the first run up to that budget.
    pub schedule: Option<Budget>,
    /// Greedy evaluation every this many env steps (0: only at the end).
    pub eval_freq: u64,
    /// Episodes per evaluation (0: no evaluation).
    pub n_eval_episodes: u64,
    /// ε of the evaluations: a uniformly random action with this probability, the greedy one
    /// otherwise (0: greedy, the default; DQN's Atari evaluations use 0.05).
    pub eval_epsilon: f64,
    /// Let the guidance steer the uniform warm-up actions before `learning_starts`
    /// (the paper's loop has no warm-up, so it is on by default).
    pub guide_warmup: bool,
    /// Hand a [`TrainState`] to [`Observer::checkpoint`] at the first episode end after every
    /// this many env steps (0: never; the final state always goes to [`Observer::finished`]).
    pub checkpoint_freq: u64,
    /// Also hand one over at the first episode end after every this many seconds of
    /// training (0: never). Which boundaries are checkpointed changes nothing that is learned
    /// or recorded, so a wall-clock period keeps the run a pure function of its seed.
    pub checkpoint_secs: f64,
    /// Hand the online network to [`Observer::snapshot`] after every this many env steps
    /// (0: never), as SB3's `CheckpointCallback` saves models.
    pub snapshot_freq: u64,
}

impl RunSpec {
    /// The budget ε's schedule and the buffer's cap follow.
    pub fn schedule(&self) -> Budget {
        self.schedule.unwrap_or(self.budget)
    }
}

impl Default for RunSpec {
    fn default() -> Self {
        RunSpec {
            seed: 0,
            budget: Budget::Timesteps(100_000),
            schedule: None,
            eval_freq: 10_000,
            n_eval_episodes: 10,
            eval_epsilon: 0.0,
            guide_warmup: true,
            checkpoint_freq: 0,
            checkpoint_secs: 0.0,
            snapshot_freq: 0,
        }
    }
}

/// One finished training episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRow {
    /// Env steps done when the episode ended.
    pub step: u64,
    /// Episode number, from 1.
    pub episode: u64,
    /// Sum of the environment's rewards (without what a wrapper added: see `added_return`).
    pub ret: f64,
    /// Σ γᵗ·rₜ of the environment's rewards with the config's γ.
    pub discounted_return: f64,
    /// Steps in the episode.
    pub length: u64,
    /// ε at the episode's end.
    pub epsilon: f64,
    /// Mean Huber loss of the gradient steps taken during the episode, if any.
    pub mean_loss: Option<f64>,
    /// Mean of max_a Q(s, a) over the episode's greedy steps, if any.
    pub mean_max_q: Option<f64>,
    /// Whether the episode ended by termination (not truncation).
    pub terminated: bool,
    /// What the guidance did during the episode (zero for plain DQN).
    pub guidance: crate::GuidanceStats,
    /// Seconds since training started (not part of the deterministic record).
    pub wall_time: f64,
    /// Sum of the reward a wrapper added to the learning reward (RM-DQN: the machine's
    /// transition rewards and shaping; 0 for a plain environment).
    pub added_return: f64,
}

/// One greedy evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalRow {
    /// Env steps of training done.
    pub step: u64,
    /// Mean return over the evaluation episodes (the environment's reward alone).
    pub mean_return: f64,
    /// Standard deviation of the returns.
    pub std_return: f64,
    /// Mean episode length.
    pub mean_length: f64,
    /// Share of episodes with a positive return.
    pub success_rate: f64,
    /// Mean Σ γᵗ·rₜ of the episodes, with the run's γ (the paper's metric).
    pub mean_discounted_return: f64,
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Env steps done.
    pub steps: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Gradient steps taken.
    pub gradient_steps: u64,
    /// The last evaluation, if any.
    pub final_eval: Option<EvalRow>,
    /// Wall-clock seconds of training over every piece of the run (evaluations included; the
    /// final [`Observer::finished`], which may write a checkpoint, not).
    pub seconds: f64,
}

/// Everything a run carries from one episode to the next: what a checkpoint holds.
#[derive(Clone, Debug)]
pub struct TrainState {
    /// Env steps done.
    pub step: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Gradient steps taken.
    pub gradient_steps: u64,
    /// Current exploration rate.
    pub epsilon: f64,
    /// Env step of the last checkpoint (0: none).
    pub checkpointed: u64,
    /// Seconds of training before this state was taken, over every earlier piece of the run
    /// (a resumed run adds to it, so timing adds up over the pieces).
    pub seconds: f64,
    /// Sum and count of the Huber losses already taken towards the next episode's
    /// `mean_loss` (a checkpoint falls after the training round of its step).
    pub pending_loss: (f64, u64),
    /// The online network.
    pub online: QNetwork,
    /// The target network.
    pub target: QNetwork,
    /// The optimizer of the online network.
    pub adam: Adam,
    /// The replay buffer.
    pub buffer: ReplayBuffer,
}

/// Independent generator streams of one run.
#[derive(Clone, Copy)]
enum Stream {
    Network = 1,
    Env = 2,
    Actions = 3,
    Replay = 4,
    Eval = 5,
}

/// SplitMix64's finaliser: a well-spread bijection of `u64`.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The sub-seed of `stream` for the run seed.
fn derive_seed(seed: u64, stream: Stream) -> u64 {
    mix(seed ^ (stream as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The seed of `stream` for training episode `episode` (from 0). Every generator that advances
/// during training is reseeded at each episode start, so the state of a run at an episode
/// boundary is its counters, networks, optimizer and buffer alone: a checkpoint there resumes
/// exactly.
pub fn episode_seed(seed: u64, stream_id: u64, episode: u64) -> u64 {
    mix(mix(seed ^ stream_id.wrapping_mul(0x9E37_79B9_7F4A_7C15)).wrapping_add(episode))
}

/// The seed of evaluation episode `k` of a run: the same layouts at every evaluation, apart
/// from the training stream.
pub fn eval_seed(seed: u64, k: u64) -> u64 {
    derive_seed(seed, Stream::Eval).wrapping_add(k)
}

/// The seed of the random actions of ε-greedy evaluation episode `k` (apart from its layout).
pub fn eval_noise_seed(seed: u64, k: u64) -> u64 {
    mix(eval_seed(seed, k) ^ 0x6E6F_6973_6521)
}

/// The Q-network a config asks for on an environment's spaces.
pub fn net_config(config: &DqnConfig, spec: &srdqn_env::EnvSpec) -> Result<NetConfig, TrainError> {
    let arch = match config.policy {
        Policy::MlpPolicy => Arch::Mlp {
            hidden: config.net_arch.clone(),
        },
        Policy::CnnPolicy => match spec.obs_shape[..] {
            [height, width, channels] => Arch::MinigridCnn {
                height,
                width,
                channels,
                hidden: config.net_arch.clone(),
            },
            _ => {
                return Err(TrainError::Config {
                    key: "policy",
                    message: format!(
                        "CnnPolicy needs an image observation (H x W x C), {} has shape {:?}",
                        spec.name, spec.obs_shape
                    ),
                });
            }
        },
    };
    Ok(NetConfig {
        arch,
        obs_len: spec.obs_len(),
        n_actions: spec.num_actions(),
        dueling: config.extensions.dueling,
        scale: config.extensions.obs_scale,
        one_hot: match config.extensions.obs_encoding {
            ObsEncoding::Raw => None,
            ObsEncoding::OneHot => Some(OneHot {
                highs: spec.highs(),
                group: 1,
            }),
            ObsEncoding::OneHotCells => match spec.obs_shape[..] {
                [_, .., cell] => Some(OneHot {
                    highs: spec.highs(),
                    group: cell,
                }),
                _ => {
                    return Err(TrainError::Config {
                        key: "extensions.obs_encoding",
                        message: format!(
                            "\"one_hot_cells\" needs an observation of cells (at least two axes), {} has shape {:?}",
                            spec.name, spec.obs_shape
                        ),
                    });
                }
            },
        },
    })
}

/// Samples an index with probability proportional to `weights` (all ≥ 0, sum > 0).
fn sample_weighted(rng: &mut Pcg64Mcg, weights: &[f64]) -> usize {
    let total: f64 = weights.iter().sum();
    let mut u = rng.random::<f64>() * total;
    for (a, &w) in weights.iter().enumerate() {
        if u < w {
            return a;
        }
        u -= w;
    }
    // Rounding left u at the top: the last action with positive weight.
    weights.iter().rposition(|&w| w > 0.0).unwrap_or(0)
}

/// The largest replay buffer a run may ask for (this project's machines have 24 GiB).
const MAX_BUFFER_BYTES: u64 = 20_000_000_000;

/// The replay buffer's capacity and frames for a run, checked without allocating them: the
/// configuration is valid and the buffer fits in memory ([`initial_state`] allocates what this
/// accepts). A run checks it before it writes its folder, so a buffer too large is refused with
/// nothing written.
pub fn buffer_size_checked<E: TrainingEnv>(
    config: &DqnConfig,
    run: &RunSpec,
    env: &E,
) -> Result<(usize, usize), TrainError> {
    config.validate()?;
    let spec = env.spec();
    let (slots, per_step) = (env.state_slots(), env.experiences_per_step().max(1));
    // A buffer larger than the whole run never wraps: cap it to save memory.
    // `buffer_size` counts experiences; with several per step (CRM) the frames are shared.
    let capacity = match run.schedule() {
        Budget::Timesteps(total) => config
            .buffer_size
            .min((total.max(1) as usize).saturating_mul(per_step)),
        Budget::Episodes(_) => config.buffer_size,
    };
    let frames = ReplayBuffer::default_frames(capacity.div_ceil(per_step));
    // Refuse a buffer that could not be allocated, with a message instead of an abort.
    let bytes = ReplayBuffer::footprint_bytes_with(spec.obs_len(), slots, capacity, frames);
    if bytes as u64 > MAX_BUFFER_BYTES {
        return Err(TrainError::Config {
            key: "buffer_size",
            message: format!(
                "{capacity} transitions of {}-byte observations need {:.1} GB; at most {} GB",
                spec.obs_len(),
                bytes as f64 / 1e9,
                MAX_BUFFER_BYTES / 1_000_000_000
            ),
        });
    }
    Ok((capacity, frames))
}

/// A fresh run's state: networks initialised from the run seed, an empty buffer (with the
/// environment's state slots, and room for its experiences per step).
pub fn initial_state<E: TrainingEnv>(
    config: &DqnConfig,
    run: &RunSpec,
    env: &E,
) -> Result<TrainState, TrainError> {
    let (capacity, frames) = buffer_size_checked(config, run, env)?;
    let spec = env.spec();
    let slots = env.state_slots();
    let net = net_config(config, spec)?;
    let online = QNetwork::new(&net, derive_seed(run.seed, Stream::Network))?;
    let adam = Adam::new(
        online.num_params(),
        AdamConfig {
            lr: config.learning_rate,
            ..AdamConfig::default()
        },
    );
    let mut buffer = ReplayBuffer::with_state_slots(spec.obs_len(), slots, capacity, frames)?;
    if config.extensions.advice_margin > 0.0 {
        if spec.num_actions() > 8 {
            return Err(TrainError::Config {
                key: "extensions.advice_margin",
                message: format!(
                    "stores the advice in a byte: at most 8 actions, {} has {}",
                    spec.name,
                    spec.num_actions()
                ),
            });
        }
        buffer.enable_tags();
    }
    Ok(TrainState {
        step: 0,
        episodes: 0,
        gradient_steps: 0,
        epsilon: config.exploration_initial_eps,
        checkpointed: 0,
        seconds: 0.0,
        pending_loss: (0.0, 0),
        target: online.clone(),
        online,
        adam,
        buffer,
    })
}

/// Trains DQN on `env`, evaluating greedily on `eval_env`, with `guidance` in action
/// selection, reporting to `observer`; continues from `resume` (a checkpointed state) if
/// given. A pure function of its arguments and `run.seed` (wall-time fields aside): resuming
/// from a checkpoint gives exactly the rows of the uninterrupted run.
///
/// The loop reads top to bottom in SB3's order of operations (0–7 below). Its state is
/// [`TrainState`], updated in place (what a checkpoint holds at an episode boundary); the
/// episode's running statistics are an `EpisodeStats`; the TD targets, with the options of
/// `[agent.extensions]` (n-step returns, Double DQN, advantage learning), are
/// `td_targets_for`.
///
/// Flushes denormal floats to zero on the calling thread while it runs (see
/// [`srdqn_nn::FlushDenormals`]) and restores the thread's previous setting when it returns,
/// with a result or an error.
pub fn train<E: TrainingEnv, G: Guidance>(
    env: &mut E,
    eval_env: &mut E,
    config: &DqnConfig,
    run: &RunSpec,
    guidance: &mut G,
    observer: &mut dyn Observer,
    resume: Option<TrainState>,
) -> Result<Summary, TrainError> {
    config.validate()?;
    let started = Instant::now();
    // Denormal Adam moments made a measured step 5x slower; flushing them is per thread, and
    // the guard gives the thread back its own setting however `train` returns.
    let _flush = srdqn_nn::FlushDenormals::new();

    // --- Environment, networks, buffer (fresh, or from the checkpoint).
    let spec = env.spec().clone();
    let (obs_len, n_actions) = (spec.obs_len(), spec.num_actions());
    let mut state = match resume {
        Some(state) => state,
        None => initial_state(config, run, env)?,
    };
    if state.buffer.obs_len() != obs_len
        || state.buffer.state_slots() != env.state_slots()
        || state.online.n_actions() != n_actions
    {
        return Err(TrainError::Config {
            key: "env",
            message: "the checkpoint was made on another environment".into(),
        });
    }
    let mut batch = ReplayBatch::new(config.batch_size, obs_len);
    let mut scratch = TargetScratch {
        targets: vec![0f32; config.batch_size],
        next_q_online: vec![0f32; config.batch_size * n_actions],
    };
    let mut q = vec![0f32; n_actions];
    let mut weights = vec![0f64; n_actions];
    let mut obs = vec![0u8; obs_len];
    let mut next_obs = vec![0u8; obs_len];
    let guided = guidance.active();
    // The advice margin needs the advice of every stored transition (tags of the buffer).
    let margin = config.extensions.advice_margin > 0.0 && guided;
    if margin && !state.buffer.has_tags() {
        return Err(TrainError::Config {
            key: "extensions.advice_margin",
            message: "the checkpoint's replay buffer holds no advice".into(),
        });
    }
    let grad_steps = if config.gradient_steps < 0 {
        config.train_freq
    } else {
        config.gradient_steps as u64
    };
    state.online.reserve(config.batch_size);
    state.target.reserve(config.batch_size);
    // Reseeded at every episode start (see `episode_seed`).
    let mut action_rng = Pcg64Mcg::seed_from_u64(0);
    let mut replay_rng = Pcg64Mcg::seed_from_u64(0);
    // Seconds of the earlier pieces of a resumed run, and when the last checkpoint was taken.
    let earlier_seconds = state.seconds;
    let mut last_checkpoint_secs = 0.0f64;
    let mut episode = EpisodeStats::new(config.gamma);
    let extras = env.experiences_per_step().max(1) - 1;
    let mut final_eval = None;
    let mut need_reset = true;

    loop {
        let finished = match run.budget {
            Budget::Timesteps(total) => state.step >= total,
            Budget::Episodes(total) => state.episodes >= total,
        };
        if finished {
            break;
        }

        // --- 0. A new episode: reseed the generators for it, reset the environment.
        if need_reset {
            let seed_for = |stream: Stream| episode_seed(run.seed, stream as u64, state.episodes);
            action_rng = Pcg64Mcg::seed_from_u64(seed_for(Stream::Actions));
            replay_rng = Pcg64Mcg::seed_from_u64(seed_for(Stream::Replay));
            env.reset(Some(seed_for(Stream::Env)), &mut obs);
            state.buffer.start_episode(&obs)?;
            if guided {
                guidance.on_reset(&obs);
            }
            need_reset = false;
        }

        // --- 1. Choose an action: uniform during warm-up, else ε-greedy; guidance may bias
        // exploration and rescale Q-values.
        let warmup = state.step < config.learning_starts;
        if guided {
            guidance.advise(&obs);
        }
        let advice = if margin {
            guidance.advised_mask() as u8
        } else {
            0
        };
        let explore = warmup || action_rng.random::<f64>() < state.epsilon;
        let action = if explore {
            let steer = guided && (!warmup || run.guide_warmup);
            if steer && guidance.exploration_weights(&mut weights) {
                sample_weighted(&mut action_rng, &weights)
            } else {
                action_rng.random_range(0..n_actions)
            }
        } else {
            q.copy_from_slice(state.online.q_values_one(&obs)?);
            episode.greedy_step(&q);
            if guided {
                guidance.rescale_q(state.epsilon, &mut q);
            }
            argmax(&q)
        };
        if guided {
            guidance.on_action(action, explore);
        }

        // --- 2. Step the environment and store the transition. The stored next observation
        // is the real final one, also on truncation; only termination cuts the bootstrap.
        let outcome = env.step(action, &mut next_obs);
        state.step += 1;
        state.buffer.push(
            action,
            outcome.reward as f32,
            &next_obs,
            outcome.terminated,
            outcome.truncated,
        )?;
        if margin {
            state.buffer.tag_last(advice);
        }
        // CRM: the other experiences of this step, on the same frames.
        for i in 0..extras {
            let Some(x) = env.extra(i) else { break };
            let (r, t) = (x.reward as f32, x.terminated);
            state
                .buffer
                .push_extra(action, r, x.state, x.next_state, t)?;
        }
        // Results count the environment's reward; what a wrapper added is kept apart.
        episode.step(env.split_reward(&outcome));
        std::mem::swap(&mut obs, &mut next_obs); // obs = next_obs

        // --- 3. Target network and ε, after every step (SB3's `_on_step`).
        if state.step % config.target_update_interval == 0 {
            state
                .target
                .polyak_update(&state.online, config.tau as f32)?;
        }
        if config.exploration_schedule == ExplorationSchedule::Sb3 {
            state.epsilon = epsilon(config, run.schedule(), state.step, state.episodes);
        }

        // --- 4. Episode end: ε (paper schedule), record; the reset waits for the next step.
        if outcome.done() {
            state.episodes += 1;
            if config.exploration_schedule == ExplorationSchedule::Paper {
                state.epsilon = epsilon(config, run.schedule(), state.step, state.episodes);
            }
            if state.online.params().iter().any(|w| !w.is_finite()) {
                return Err(TrainError::NonFinite {
                    step: state.step,
                    what: "network weights",
                });
            }
            let (loss_sum, loss_n) = state.pending_loss;
            observer.episode(&EpisodeRow {
                step: state.step,
                episode: state.episodes,
                ret: episode.ret,
                discounted_return: episode.discounted,
                length: episode.length,
                epsilon: state.epsilon,
                mean_loss: (loss_n > 0).then(|| loss_sum / loss_n as f64),
                mean_max_q: (episode.max_q.1 > 0).then(|| episode.max_q.0 / episode.max_q.1 as f64),
                terminated: outcome.terminated,
                guidance: if guided {
                    guidance.take_stats()
                } else {
                    Default::default()
                },
                wall_time: earlier_seconds + started.elapsed().as_secs_f64(),
                added_return: episode.added,
            })?;
            episode = EpisodeStats::new(config.gamma);
            state.pending_loss = (0.0, 0);
            need_reset = true;
        }

        // --- 5. A training round every `train_freq` steps once past `learning_starts`.
        if state.step % config.train_freq == 0 && state.step > config.learning_starts {
            for _ in 0..grad_steps {
                td_targets_for(
                    config,
                    &mut state,
                    &mut replay_rng,
                    &mut batch,
                    &mut scratch,
                )?;
                let advice_margin = margin.then(|| AdviceMargin {
                    advice: &batch.tags,
                    margin: config.extensions.advice_margin as f32,
                    weight: config.extensions.advice_margin_weight as f32,
                });
                let stats = state.online.train_step_advised(
                    &mut state.adam,
                    &batch.obs,
                    &batch.actions,
                    &scratch.targets,
                    advice_margin,
                    Some(config.max_grad_norm as f32),
                )?;
                if !stats.loss.is_finite() {
                    return Err(TrainError::NonFinite {
                        step: state.step,
                        what: "loss",
                    });
                }
                state.pending_loss.0 += stats.loss as f64;
                state.pending_loss.1 += 1;
                state.gradient_steps += 1;
            }
        }

        // --- 6. Greedy evaluation, snapshots, progress.
        let step = state.step;
        if run.n_eval_episodes > 0 && run.eval_freq > 0 && step % run.eval_freq == 0 {
            let row = evaluate(eval_env, &mut state.online, run, step, config.gamma)?;
            observer.evaluation(&row, &state.online)?;
            final_eval = Some(row);
        }
        if run.snapshot_freq > 0 && step % run.snapshot_freq == 0 {
            observer.snapshot(step, &state.online)?;
        }
        if step % 1024 == 0 {
            observer.progress(step, state.episodes);
        }

        // --- 7. Checkpoint, at the first episode boundary after every `checkpoint_freq` steps.
        // Or at the first boundary after every `checkpoint_secs` of training.
        if need_reset {
            let freq = run.checkpoint_freq;
            let by_steps = freq > 0 && step / freq > state.checkpointed / freq;
            let by_time = run.checkpoint_secs > 0.0 && {
                let now = started.elapsed().as_secs_f64();
                now - last_checkpoint_secs >= run.checkpoint_secs
            };
            // A stop asked for (Ctrl-C, a scheduler's SIGTERM) is honoured here, at the first
            // episode boundary, where the state is exact: checkpoint, then stop.
            let stop = observer.stop_requested();
            if by_steps || by_time || stop {
                state.checkpointed = step;
                let now = started.elapsed().as_secs_f64();
                last_checkpoint_secs = now;
                state.seconds = earlier_seconds + now;
                observer.checkpoint(&state)?;
                if stop {
                    return Err(TrainError::Interrupted { step });
                }
            }
        }
    }

    if run.n_eval_episodes > 0 && final_eval.as_ref().is_none_or(|e| e.step != state.step) {
        let row = evaluate(eval_env, &mut state.online, run, state.step, config.gamma)?;
        observer.evaluation(&row, &state.online)?;
        final_eval = Some(row);
    }
    // Training time: before the final state is handed over (and perhaps written out).
    state.seconds = earlier_seconds + started.elapsed().as_secs_f64();
    observer.finished(&state)?;
    Ok(Summary {
        steps: state.step,
        episodes: state.episodes,
        gradient_steps: state.gradient_steps,
        final_eval,
        seconds: state.seconds,
    })
}

/// The running statistics of the episode being played (the loss of its gradient steps is in
/// [`TrainState::pending_loss`], which a checkpoint keeps).
struct EpisodeStats {
    /// Σ rₜ of the environment's rewards.
    ret: f64,
    /// Σ γᵗ·rₜ, and γᵗ for the next step.
    discounted: f64,
    discount: f64,
    gamma: f64,
    /// Steps.
    length: u64,
    /// Σ of what a wrapper added to the learning reward (RM-DQN's machine rewards).
    added: f64,
    /// Σ max_a Q and the number of greedy steps.
    max_q: (f64, u64),
}

impl EpisodeStats {
    fn new(gamma: f64) -> EpisodeStats {
        EpisodeStats {
            ret: 0.0,
            discounted: 0.0,
            discount: 1.0,
            gamma,
            length: 0,
            added: 0.0,
            max_q: (0.0, 0),
        }
    }

    /// A step's reward: (the environment's, what a wrapper added).
    fn step(&mut self, (env_reward, added_reward): (f64, f64)) {
        self.ret += env_reward;
        self.added += added_reward;
        self.discounted += self.discount * env_reward;
        self.discount *= self.gamma;
        self.length += 1;
    }

    /// A greedy step's Q-values (before any rescaling).
    fn greedy_step(&mut self, q: &[f32]) {
        self.max_q.0 += q.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
        self.max_q.1 += 1;
    }
}

/// The buffers of [`td_targets_for`], allocated once.
struct TargetScratch {
    targets: Vec<f32>,
    next_q_online: Vec<f32>,
}

/// Samples a minibatch into `batch` and writes its TD targets into `scratch.targets`: the
/// one-step target r + γ·max Q'(s′) of DQN (SB3's), or, with `[agent.extensions]`, an n-step
/// return bootstrapped with γ^m, Double DQN's (the online network picks the next action), and
/// advantage learning's lowering by α times the action's gap to its state's best action.
fn td_targets_for(
    config: &DqnConfig,
    state: &mut TrainState,
    replay_rng: &mut Pcg64Mcg,
    batch: &mut ReplayBatch,
    scratch: &mut TargetScratch,
) -> Result<(), TrainError> {
    let n_actions = state.online.n_actions();
    let gamma = config.gamma as f32;
    let extensions = &config.extensions;
    // An n-step return of m rewards bootstraps with its own γ^m.
    let discount = if extensions.n_step > 1 {
        state
            .buffer
            .sample_n_step(replay_rng, batch, extensions.n_step, gamma)?;
        Discount::PerSample(&batch.discounts)
    } else {
        state.buffer.sample(replay_rng, batch)?;
        Discount::Fixed(gamma)
    };
    let targets = &mut scratch.targets;
    if extensions.double_q {
        scratch
            .next_q_online
            .copy_from_slice(state.online.forward(&batch.next_obs)?);
        let next_q = state.target.forward(&batch.next_obs)?;
        double_td_targets(
            next_q,
            &scratch.next_q_online,
            n_actions,
            &batch.rewards,
            &batch.terminated,
            discount,
            targets,
        )?;
    } else {
        let next_q = state.target.forward(&batch.next_obs)?;
        td_targets(
            next_q,
            n_actions,
            &batch.rewards,
            &batch.terminated,
            discount,
            targets,
        )?;
    }
    // Advantage learning: lower each target by α times the action's gap to the best action
    // of its own state, both from the target network.
    if extensions.advantage_learning > 0.0 {
        let alpha = extensions.advantage_learning as f32;
        let q_here = state.target.forward(&batch.obs)?;
        for (b, t) in targets.iter_mut().enumerate() {
            let row = &q_here[b * n_actions..(b + 1) * n_actions];
            let best = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            *t -= alpha * (best - row[batch.actions[b]]);
        }
    }
    Ok(())
}

/// One evaluation episode's outcome: the environment's reward alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalEpisode {
    /// Σ rₜ.
    pub ret: f64,
    /// Σ γᵗ·rₜ.
    pub discounted: f64,
    /// Steps.
    pub length: u64,
    /// Whether it ended by termination (not the step limit).
    pub terminated: bool,
}

/// Evaluation episode `k` of a run with seed `seed`: the network acting greedily (a random
/// action at probability `epsilon`, from the episode's own generator) on the layout of
/// `eval_seed(seed, k)`; `gamma` discounts the returned `discounted`. The training loop's
/// evaluations and every consumer of a trained network (`srdqn eval`, Python) play the same
/// episodes through this function.
pub fn evaluation_episode<E: TrainingEnv>(
    env: &mut E,
    online: &mut QNetwork,
    obs: &mut [u8],
    seed: u64,
    k: u64,
    epsilon: f64,
    gamma: f64,
) -> Result<EvalEpisode, TrainError> {
    env.reset(Some(eval_seed(seed, k)), obs);
    let mut noise = Pcg64Mcg::seed_from_u64(eval_noise_seed(seed, k));
    let (mut ret, mut discounted, mut discount, mut length) = (0.0, 0.0, 1.0, 0u64);
    loop {
        let greedy = online.act_greedy(obs)?;
        let action = if epsilon > 0.0 && noise.random::<f64>() < epsilon {
            noise.random_range(0..online.n_actions())
        } else {
            greedy
        };
        let outcome = env.step(action, obs);
        let reward = env.split_reward(&outcome).0;
        ret += reward;
        discounted += discount * reward;
        discount *= gamma;
        length += 1;
        if outcome.done() {
            return Ok(EvalEpisode {
                ret,
                discounted,
                length,
                terminated: outcome.terminated,
            });
        }
    }
}

/// `run.n_eval_episodes` greedy episodes on the fixed evaluation seeds, the network alone (no
/// guidance), with a random action at probability `run.eval_epsilon` (its own generator per
/// episode, so the same episodes at every evaluation count). Returns count the environment's
/// reward alone ([`TrainingEnv::split_reward`]); `gamma` discounts `mean_discounted_return`.
pub fn evaluate<E: TrainingEnv>(
    env: &mut E,
    online: &mut QNetwork,
    run: &RunSpec,
    step: u64,
    gamma: f64,
) -> Result<EvalRow, TrainError> {
    let mut obs = vec![0u8; env.spec().obs_len()];
    let n = run.n_eval_episodes;
    let (mut sum, mut sum_sq, mut len_sum, mut wins) = (0.0, 0.0, 0.0, 0u64);
    let mut discounted = 0.0;
    for k in 0..n {
        let e = evaluation_episode(env, online, &mut obs, run.seed, k, run.eval_epsilon, gamma)?;
        discounted += e.discounted;
        sum += e.ret;
        sum_sq += e.ret * e.ret;
        len_sum += e.length as f64;
        wins += (e.ret > 0.0) as u64;
    }
    let mean = sum / n as f64;
    Ok(EvalRow {
        step,
        mean_return: mean,
        std_return: (sum_sq / n as f64 - mean * mean).max(0.0).sqrt(),
        mean_length: len_sum / n as f64,
        success_rate: wins as f64 / n as f64,
        mean_discounted_return: discounted / n as f64,
    })
}

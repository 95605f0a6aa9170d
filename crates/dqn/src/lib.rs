//! Deep Q-learning with Stable-Baselines3's semantics, and the hooks through which SR-DQN's
//! symbolic guidance enters action selection.
//!
//! **What it is for.** [`train`] runs DQN on any [`srdqn_env::Environment`]: uniform warm-up
//! for `learning_starts` steps, ε-greedy acting with SB3's linear schedule or the paper's
//! per-episode one, a training round every `train_freq` steps (Huber TD loss, gradient
//! clipping, Adam), a target update every `target_update_interval` steps, greedy evaluations
//! on fixed seeds. Hyperparameters live in one struct, [`DqnConfig`], with SB3's names and
//! defaults. Results stream to an [`Observer`] (CSV files, a progress bar, or memory).
//!
//! **What it is not for.** It does not reason: symbolic advice comes through the [`Guidance`]
//! trait, implemented elsewhere (the advisor crate), and plain DQN is [`NoGuidance`]. It does
//! not parse files: configuration formats and output files belong to the binary.
//!
//! # Example
//!
//! ```
//! use srdqn_dqn::{Budget, DqnConfig, NoGuidance, Recorder, RunSpec, train};
//! use srdqn_env::{OfficeWorld, OfficeWorldConfig};
//!
//! let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
//! let mut eval_env = env.clone();
//! let config = DqnConfig { learning_starts: 200, buffer_size: 10_000, ..DqnConfig::default() };
//! let run = RunSpec { budget: Budget::Timesteps(1_000), n_eval_episodes: 2, ..RunSpec::default() };
//! let mut record = Recorder::default();
//! let summary =
//!     train(&mut env, &mut eval_env, &config, &run, &mut NoGuidance, &mut record, None).unwrap();
//! assert_eq!(summary.steps, 1_000);
//! assert!(!record.episodes.is_empty());
//! ```
#![deny(missing_docs)]

mod config;
mod guidance;
mod train;

pub use config::{Budget, DqnConfig, ExplorationSchedule, Policy, epsilon};
pub use guidance::{Guidance, GuidanceStats, NoGuidance};
pub use train::{
    EpisodeRow, EvalRow, RunSpec, Summary, TrainState, episode_seed, eval_seed, evaluate,
    initial_state, net_config, train,
};

/// Why training stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// A hyperparameter is out of range.
    #[error("`{key}`: {message}")]
    Config {
        /// The key.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The loss or the weights became NaN or infinite.
    #[error(
        "{what} became NaN or infinite at step {step}: lower learning_rate, check rewards, or \
         keep max_grad_norm"
    )]
    NonFinite {
        /// Env step.
        step: u64,
        /// What diverged.
        what: &'static str,
    },
    /// The network library refused an operation.
    #[error(transparent)]
    Nn(#[from] srdqn_nn::NnError),
    /// The replay buffer refused an operation.
    #[error(transparent)]
    Replay(#[from] srdqn_nn::ReplayError),
    /// An observer could not record (for example, a write failed).
    #[error("recording results: {0}")]
    Output(String),
}

/// Receives the results of a run as they happen.
pub trait Observer {
    /// A training episode ended.
    fn episode(&mut self, _row: &EpisodeRow) -> Result<(), TrainError> {
        Ok(())
    }
    /// A greedy evaluation finished.
    fn evaluation(&mut self, _row: &EvalRow) -> Result<(), TrainError> {
        Ok(())
    }
    /// Called every 1024 env steps.
    fn progress(&mut self, _step: u64, _episodes: u64) {}
    /// A checkpoint: the run's state at an episode boundary (see [`RunSpec::checkpoint_freq`]).
    fn checkpoint(&mut self, _state: &TrainState) -> Result<(), TrainError> {
        Ok(())
    }
    /// Training ended; its final state (not necessarily at an episode boundary).
    fn finished(&mut self, _state: &TrainState) -> Result<(), TrainError> {
        Ok(())
    }
}

/// An [`Observer`] that keeps every row in memory.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// Training episodes, in order.
    pub episodes: Vec<EpisodeRow>,
    /// Evaluations, in order.
    pub evaluations: Vec<EvalRow>,
}

impl Observer for Recorder {
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), TrainError> {
        self.episodes.push(row.clone());
        Ok(())
    }
    fn evaluation(&mut self, row: &EvalRow) -> Result<(), TrainError> {
        self.evaluations.push(row.clone());
        Ok(())
    }
}

impl EpisodeRow {
    /// The CSV header of [`EpisodeRow::csv`].
    pub const CSV_HEADER: &'static str = "step,episode,return,discounted_return,length,epsilon,\
        mean_loss,mean_max_q,terminated,advised_share,followed_share,advisor_ms,wall_time";

    /// Number of trailing timing columns (`advisor_ms`, `wall_time`): everything before them is
    /// byte-identical across runs of the same config and seed.
    pub const TIMING_COLUMNS: usize = 2;

    /// One CSV line (no newline). Floats print with Rust's shortest round-trip form, so the
    /// file is byte-identical across runs; the timing columns come last, to cut off for
    /// comparison.
    pub fn csv(&self) -> String {
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let share = |n: u64| n as f64 / self.length.max(1) as f64;
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{:.3},{:.3}",
            self.step,
            self.episode,
            self.ret,
            self.discounted_return,
            self.length,
            self.epsilon,
            opt(self.mean_loss),
            opt(self.mean_max_q),
            self.terminated as u8,
            share(self.guidance.advised_steps),
            share(self.guidance.followed_steps),
            self.guidance.nanos as f64 / 1e6,
            self.wall_time
        )
    }

    /// [`EpisodeRow::csv`] without the timing columns.
    pub fn csv_deterministic(&self) -> String {
        let line = self.csv();
        let mut end = line.len();
        for _ in 0..Self::TIMING_COLUMNS {
            end = line[..end].rfind(',').unwrap_or(0);
        }
        line[..end].to_string()
    }
}

impl EvalRow {
    /// The CSV header of [`EvalRow::csv`].
    pub const CSV_HEADER: &'static str = "step,mean_return,std_return,mean_length,success_rate";

    /// One CSV line (no newline).
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.step, self.mean_return, self.std_return, self.mean_length, self.success_rate
        )
    }
}

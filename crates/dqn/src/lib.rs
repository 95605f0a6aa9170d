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
//! use srdqn_dqn::{Budget, DqnConfig, NoGuidance, RowCollector, RunSpec, train};
//! use srdqn_env::{OfficeWorld, OfficeWorldConfig};
//!
//! let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
//! let mut eval_env = env.clone();
//! let config = DqnConfig { learning_starts: 200, buffer_size: 10_000, ..DqnConfig::default() };
//! let run = RunSpec { budget: Budget::Timesteps(1_000), n_eval_episodes: 2, ..RunSpec::default() };
//! let mut record = RowCollector::default();
//! let summary =
//!     train(&mut env, &mut eval_env, &config, &run, &mut NoGuidance, &mut record, None).unwrap();
//! assert_eq!(summary.steps, 1_000);
//! assert!(!record.episodes.is_empty());
//! ```

#![forbid(unsafe_code)]

mod config;
mod guidance;
pub mod reward_machine;
mod train;
mod training_env;

pub use config::{
    Budget, DqnConfig, ExplorationSchedule, Extensions, ObsEncoding, Policy, epsilon,
};
pub use guidance::{Guidance, GuidanceStats, NoGuidance};
pub use reward_machine::{RewardMachineEnv, RmEnvError, RmOptions, Shaping};
use srdqn_nn::QNetwork;
pub use training_env::{Extra, TrainingEnv};

pub use train::{
    EpisodeRow, EvalEpisode, EvalRow, RunSpec, Summary, TrainState, buffer_size_checked,
    episode_seed, eval_noise_seed, eval_seed, evaluate, evaluation_episode, initial_state,
    net_config, train,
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
    /// The observer asked to stop ([`Observer::stop_requested`]); the state at `step` was
    /// handed to [`Observer::checkpoint`] first, so the run can resume from it.
    #[error("stopped at step {step} as asked")]
    Interrupted {
        /// Env steps done.
        step: u64,
    },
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
    /// A greedy evaluation of `online` finished.
    fn evaluation(&mut self, _row: &EvalRow, _online: &QNetwork) -> Result<(), TrainError> {
        Ok(())
    }
    /// `online` after a multiple of [`RunSpec::snapshot_freq`] env steps.
    fn snapshot(&mut self, _step: u64, _online: &QNetwork) -> Result<(), TrainError> {
        Ok(())
    }
    /// Called every 1024 env steps.
    fn progress(&mut self, _step: u64, _episodes: u64) {}
    /// A checkpoint: the run's state at an episode boundary (see [`RunSpec::checkpoint_freq`]).
    fn checkpoint(&mut self, _state: &TrainState) -> Result<(), TrainError> {
        Ok(())
    }
    /// Asked at every episode end: true stops the run there, after handing its state to
    /// [`Observer::checkpoint`] (then `train` returns [`TrainError::Interrupted`]).
    fn stop_requested(&self) -> bool {
        false
    }
    /// Training ended; its final state (not necessarily at an episode boundary).
    fn finished(&mut self, _state: &TrainState) -> Result<(), TrainError> {
        Ok(())
    }
}

/// An [`Observer`] that keeps every row in memory.
#[derive(Clone, Debug, Default)]
pub struct RowCollector {
    /// Training episodes, in order.
    pub episodes: Vec<EpisodeRow>,
    /// Evaluations, in order.
    pub evaluations: Vec<EvalRow>,
}

impl Observer for RowCollector {
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), TrainError> {
        self.episodes.push(row.clone());
        Ok(())
    }
    fn evaluation(&mut self, row: &EvalRow, _online: &QNetwork) -> Result<(), TrainError> {
        self.evaluations.push(row.clone());
        Ok(())
    }
}

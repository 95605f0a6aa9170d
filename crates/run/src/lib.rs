//! A training run as a library value: its typed configuration, the one [`build()`] that turns
//! it into an environment and an advisor, the run folder it writes, and sweeps of many runs.
//!
//! **What it is for.** Everything that trains, evaluates or explains a configured run — the
//! `srdqn` binary, sweeps, a Python binding — goes through this crate, so a run means the same
//! everywhere:
//! * [`RunConfig`] ([`config`]): the TOML file, typed (serde enums for every name), with
//!   errors naming the file, line and key;
//! * [`build()`] ([`assemble`]): configuration → environment (and evaluation copy) and
//!   advisor, handed to a [`WithRun`] visitor with their concrete types (static dispatch on
//!   the per-step path), through the [`domain`] the configuration names (the only place
//!   environments are matched);
//! * [`RunFolder`] ([`folder`]): the documented run-folder format (files, CSV columns,
//!   checkpoints with checksums, the writer's lock), written and read there alone;
//! * [`train`] ([`runner`]): one run into its folder — fresh, resumed exactly, or whatever the
//!   folder calls for — stoppable at an episode boundary with a checkpoint;
//! * [`sweep`]: experiment files (a base config, variants, axes, seeds) expanded to runs with
//!   deterministic folders, run on N threads, sharded for a cluster, resumable after a kill;
//! * [`report`]: per-run and per-group summaries of run folders (the learning curve by tenth
//!   of the run, final evaluations, throughput);
//! * [`ceiling`]: what an optimal agent earns in a setting, greedy and at the run's final ε
//!   (the reports' yardstick);
//! * [`stats`]: mean, sample std, IQM and a seeded bootstrap interval of few runs;
//! * [`archive`]: complete runs condensed to what reports read (kept in a repository, so a
//!   reproduction goes on in another sitting);
//! * [`policy`]: a trained network loaded from a run or checkpoint folder
//!   ([`TrainedPolicy`], [`RunFolder::load_policy`]) and evaluated on the environment it was
//!   trained on; [`playback`]: such a network played episode by episode (loops, Q spread,
//!   guided), and [`overhead`]: the symbolic overhead measured inside one run;
//! * [`tensorboard`]: TensorBoard event files (`tensorboard = true`);
//! * [`export`]: such a network as a `.safetensors` file in PyTorch's or Stable-Baselines3's
//!   `state_dict` names, with the metadata to rebuild the model.
//!
//! **What it is not for.** It prints nothing (the binary owns the console: progress comes
//! through [`Progress`]); it has no learning or reasoning of its own (`srdqn-dqn`,
//! `srdqn-advisor`); it knows no paper: the reproduction's experiments, claims and report are
//! `srdqn-paper`'s.
//!
//! # Example
//!
//! ```
//! use srdqn_run::{RunConfig, Silent, Start, TrainOptions, Trained, train};
//!
//! let text = "[env]\nname = \"officeworld\"\n[budget]\ntotal_timesteps = 2000\n\
//!             [eval]\neval_freq = 1000\nn_eval_episodes = 2\n[agent]\nlearning_starts = 500\n";
//! let config = RunConfig::parse(text, "example.toml", &[]).unwrap();
//! let dir = std::env::temp_dir().join(format!("srdqn-run-doc-{}", std::process::id()));
//! let options = TrainOptions { start: Start::Fresh { force: true }, ..TrainOptions::default() };
//! let Trained::Finished(summary) = train(&config, &dir, options, &mut Silent).unwrap() else {
//!     panic!("a fresh run trains")
//! };
//! assert_eq!(summary.steps, 2000);
//! assert!(dir.join("summary.json").is_file() && !dir.join("checkpoint").exists());
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```
#![forbid(unsafe_code)]

pub mod archive;
pub mod assemble;
pub mod ceiling;
pub mod config;
pub mod domain;
pub mod export;
pub mod folder;
pub mod issue;
pub mod overhead;
pub mod playback;
pub mod policy;
pub mod report;
pub mod runner;
pub mod stats;
pub mod sweep;
pub mod tensorboard;

use std::path::PathBuf;

pub use assemble::{AdvisorUse, Built, Render, RunEnv, Sources, WithRun, build};
pub use config::{KeepFinal, RuleSet, RunConfig};
pub use folder::{RunFolder, Status};
pub use issue::ConfigIssue;
pub use policy::{BuiltEnv, EvalOptions, EvalReport, TrainedPolicy, build_env};
pub use runner::{Progress, Silent, Start, TrainOptions, Trained, check, train, train_further};

/// Why a run could not be configured, built, trained or read. The messages state facts; what to
/// do about them is the caller's to say in its own terms (the binary names its options,
/// Python its keyword arguments).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// A configuration or experiment file is wrong: the issue names the source, line, key.
    #[error("{0}")]
    Config(ConfigIssue),
    /// The rules could not be read as a program (the message has file:line:col).
    #[error("{0}")]
    Rules(String),
    /// A file could not be read or written.
    // The cause is `source()`, not repeated here (printed as a chain: "cannot write F: cause").
    #[error("{action} {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The error.
        source: std::io::Error,
    },
    /// Another process is writing this run.
    #[error(
        "{}: another srdqn process is writing this run (its lock file .lock is held); wait \
         for it, or stop it",
        dir.display()
    )]
    Locked {
        /// The run folder.
        dir: PathBuf,
    },
    /// A folder holds no trained network.
    #[error(
        "{} holds no trained model (expected config.toml and model.bin of a complete run, or \
         a checkpoint folder with online.bin inside a run folder)",
        dir.display()
    )]
    NoModel {
        /// The folder.
        dir: PathBuf,
    },
    /// A fresh run was asked for in a folder that holds one.
    #[error("{} already holds a run", dir.display())]
    Exists {
        /// The run folder.
        dir: PathBuf,
    },
    /// A resume was asked for a complete run.
    #[error("{}: the run is already complete", dir.display())]
    Complete {
        /// The run folder.
        dir: PathBuf,
    },
    /// A resume was asked for a folder with no checkpoint.
    #[error(
        "{}: {}",
        dir.display(),
        if *started {
            "the run has no checkpoint yet (it is written at the first episode end after \
             `checkpoint_secs` seconds or `checkpoint_freq` steps)"
        } else {
            "no run to resume here (no config.toml and checkpoint/)"
        }
    )]
    NoCheckpoint {
        /// The run folder.
        dir: PathBuf,
        /// Whether a run had started there.
        started: bool,
    },
    /// A checkpoint is damaged or belongs to another run.
    #[error("{}: {message}", path.display())]
    Checkpoint {
        /// The file at fault.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The run was asked to stop and did, with a checkpoint.
    #[error(
        "stopped at step {step} with a checkpoint in {}",
        dir.display()
    )]
    Interrupted {
        /// The run folder.
        dir: PathBuf,
        /// Env steps done.
        step: u64,
    },
    /// A network cannot be exported as asked (a layout that cannot hold it exactly, an
    /// output path that is a folder).
    #[error("{0}")]
    Export(String),
    /// Results could not be recorded.
    #[error("{0}")]
    Output(String),
    /// Training failed.
    #[error(transparent)]
    Train(#[from] srdqn_dqn::TrainError),
}

impl From<ConfigIssue> for RunError {
    fn from(issue: ConfigIssue) -> RunError {
        RunError::Config(issue)
    }
}

impl RunError {
    /// A configuration error with no key or place: `message` says it all.
    pub(crate) fn config(message: impl Into<String>) -> RunError {
        RunError::Config(ConfigIssue::new(message))
    }
}

/// `error` and its causes, as one line: "cannot write F: No space left on device (os error 28)".
pub fn error_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

/// Reads a text file, the error naming it.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, RunError> {
    std::fs::read_to_string(path).map_err(|source| RunError::Io {
        path: path.to_path_buf(),
        action: "cannot read",
        source,
    })
}

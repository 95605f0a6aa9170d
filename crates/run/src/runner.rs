//! Training one run into its folder: fresh, resumed, or whichever the folder calls for.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use srdqn_advisor::FeatureMap;
use srdqn_dqn::{Budget, EpisodeRow, EvalRow, Observer, Summary, TrainError, TrainState};
use srdqn_nn::QNetwork;

use crate::RunError;
use crate::assemble::{AdvisorUse, Built, RunEnv, WithRun, build};
use crate::config::RunConfig;
use crate::folder::{RunFolder, Status, TableWriters, summary_json};

/// How to start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// A new run; an earlier run in the folder is an error unless `force`, which removes
    /// every file of it first.
    Fresh {
        /// Replace an earlier run.
        force: bool,
    },
    /// Continue the folder's run from its checkpoint (its own `config.toml`).
    Resume,
    /// What a sweep does: a complete run is left as it is, a checkpointed one resumed, any
    /// other started afresh.
    Auto,
}

/// Receives what a run reports as it goes (the console, a sweep's display). Called on the
/// training thread.
pub trait Progress {
    /// Training starts (or resumes) at `done` of `total` (env steps, or episodes when
    /// `episodes` is true).
    fn start(&mut self, _total: u64, _done: u64, _episodes: bool) {}
    /// Every 1024 env steps: steps and episodes done, mean return of the last 100 episodes.
    fn update(&mut self, _step: u64, _episodes: u64, _recent_return: Option<f64>) {}
    /// A line for the user (also in the run's `run.log`).
    fn message(&mut self, _text: &str) {}
    /// The folder holds a checkpoint at env step `step`, the one a resume continues from:
    /// the one a resumed run started from, then each one written.
    fn checkpointed(&mut self, _step: u64) {}
    /// Training is over (the final files follow).
    fn finish(&mut self) {}
}

/// A [`Progress`] that shows nothing.
pub struct Silent;
impl Progress for Silent {}

/// Options of [`train`].
#[derive(Clone, Copy)]
pub struct TrainOptions<'a> {
    /// How to start.
    pub start: Start,
    /// Set from another thread or a signal handler: the run checkpoints at its next episode
    /// end and stops with [`RunError::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
    /// Testing aid: stop as a crash would, right after writing checkpoint N.
    pub stop_after_checkpoint: Option<u64>,
    /// Refuse, before writing anything, a run whose rules cannot act as written: a body atom
    /// that nothing defines, `do(c)` for no action `c`, no `do/1` at all (what the notes of
    /// [`check`] say). Otherwise such a run trains with those notes in its log: a typo in a
    /// rule file makes it plain DQN, quietly.
    pub strict: bool,
}

impl Default for TrainOptions<'_> {
    fn default() -> Self {
        TrainOptions {
            start: Start::Fresh { force: false },
            stop: None,
            stop_after_checkpoint: None,
            strict: false,
        }
    }
}

/// What [`train`] did.
#[derive(Clone, Debug)]
pub enum Trained {
    /// The run was trained (fully, or from its checkpoint) to the end.
    Finished(Summary),
    /// The folder already held the complete run ([`Start::Auto`]).
    AlreadyComplete,
}

/// Trains `config` into the folder `dir`. With [`Start::Resume`] the folder's own
/// `config.toml` is used and `config` is ignored.
pub fn train(
    config: &RunConfig,
    dir: &Path,
    options: TrainOptions,
    progress: &mut dyn Progress,
) -> Result<Trained, RunError> {
    if !matches!(options.start, Start::Resume) {
        // Bad input writes nothing: the environment and the advisor (its rules) are built
        // once before the folder is made (a resumed run's configuration is in its folder).
        let notes = check(config)?;
        if options.strict && !notes.is_empty() {
            return Err(RunError::Rules(format!(
                "the rules cannot act as written (a strict run refuses them):\n{}",
                notes.join("\n")
            )));
        }
    }
    let folder = RunFolder::lock(dir)?;
    let status = folder.status();
    let (config, resume) = match options.start {
        Start::Fresh { force } => {
            if status != Status::Empty && !force {
                return Err(RunError::Exists {
                    dir: dir.to_path_buf(),
                });
            }
            (config.clone(), false)
        }
        Start::Resume => match status {
            Status::Complete => {
                return Err(RunError::Complete {
                    dir: dir.to_path_buf(),
                });
            }
            Status::Checkpointed => (folder.read_config()?, true),
            Status::Empty | Status::Started => {
                return Err(RunError::NoCheckpoint {
                    dir: dir.to_path_buf(),
                    started: status == Status::Started,
                });
            }
        },
        Start::Auto => {
            // A run of another configuration is never replaced silently (an experiment file
            // edited between two invocations): its results stay, and the run is an error.
            let recorded = match status {
                Status::Complete | Status::Checkpointed => Some(folder.read_config()?),
                Status::Empty | Status::Started => None,
            };
            if let Some(recorded) = &recorded
                && recorded.to_toml()? != config.to_toml()?
            {
                return Err(RunError::config(format!(
                    "{} holds a {} run made with another configuration (its config.toml); \
                     move it away, or give the sweep another --out",
                    dir.display(),
                    if status == Status::Complete {
                        "complete"
                    } else {
                        "checkpointed"
                    }
                )));
            }
            match status {
                Status::Complete => {
                    // A kill after `summary.json` may have left the checkpoint behind.
                    if config.keep_final == crate::KeepFinal::Model {
                        folder.drop_checkpoint()?;
                    }
                    return Ok(Trained::AlreadyComplete);
                }
                Status::Checkpointed => (config.clone(), true),
                Status::Empty | Status::Started => (config.clone(), false),
            }
        }
    };
    let job = Job {
        config: &config,
        folder: &folder,
        resume,
        options,
        progress,
    };
    build(&config, AdvisorUse::AsConfigured, job)?.map(Trained::Finished)
}

/// Trains the run in `dir` further, to the larger `budget` (of the kind its budget is: env
/// steps or episodes). The run keeps the schedule of its first budget (ε and the replay
/// buffer's cap: `[budget] schedule_timesteps`), so the result is the run of the new
/// configuration — `config.toml` records it — trained in one go, whose first part is the
/// run as it was. It continues from the run's checkpoint at an episode boundary when it kept
/// one (`keep_final = "full"`, or a checkpointed run), else it trains the new configuration
/// from the start; `progress` is told which, and when ε's schedule makes the run differ from
/// one planned for `budget` from the start.
pub fn train_further(
    dir: &Path,
    budget: Budget,
    options: TrainOptions,
    progress: &mut dyn Progress,
) -> Result<Trained, RunError> {
    let old = {
        let folder = RunFolder::lock(dir)?;
        match folder.status() {
            Status::Complete | Status::Checkpointed => folder.read_config()?,
            Status::Empty | Status::Started => {
                return Err(RunError::NoCheckpoint {
                    dir: dir.to_path_buf(),
                    started: folder.status() == Status::Started,
                });
            }
        }
    };
    let (first, schedule) = (
        old.budget().map_err(RunError::Config)?,
        old.schedule().map_err(RunError::Config)?,
    );
    let mut config = old.clone();
    match (first, budget) {
        (Budget::Timesteps(had), Budget::Timesteps(more)) if more > had => {
            config.budget.total_timesteps = Some(more);
        }
        (Budget::Episodes(had), Budget::Episodes(more)) if more > had => {
            config.budget.episodes = Some(more);
        }
        (had, more) => {
            return Err(RunError::config(format!(
                "[budget]: the run has {}; training it further needs more {}, not {}",
                describe(had),
                match had {
                    Budget::Timesteps(_) => "env steps",
                    Budget::Episodes(_) => "episodes",
                },
                describe(more)
            )));
        }
    }
    match schedule {
        Budget::Timesteps(t) => config.budget.schedule_timesteps = Some(t),
        Budget::Episodes(e) => config.budget.schedule_episodes = Some(e),
    }
    config.validate().map_err(RunError::Config)?;
    let agent = &config.agent;
    if agent.exploration_fraction > 0.0
        && agent.exploration_initial_eps != agent.exploration_final_eps
    {
        progress.message(&format!(
            "epsilon keeps the schedule of {} (exploration_fraction {} of it): the run is the \
             one of {} with that schedule, not the one planned for {} from the start",
            describe(schedule),
            agent.exploration_fraction,
            describe(budget),
            describe(budget)
        ));
    }
    let continued = RunFolder::lock(dir)?.extend_checkpoint(&config)?;
    let start = if continued {
        progress.message(&format!(
            "training {} further, to {}, from its checkpoint",
            dir.display(),
            describe(budget)
        ));
        Start::Resume
    } else {
        progress.message(&format!(
            "{} kept no checkpoint at an episode boundary (keep_final = \"model\"): training \
             the run of {} from the start, the same run as far as it went",
            dir.display(),
            describe(budget)
        ));
        Start::Fresh { force: true }
    };
    train(&config, dir, TrainOptions { start, ..options }, progress)
}

/// Whether `config` would train: builds its environment and advisor (reading its rule files),
/// checks that its network fits the environment's observations, and drops them; returns the
/// clingo-style notes on its rules (rules that cannot act: see [`crate::Built::notes`]).
/// [`train`] calls it before it makes the run's folder, so that bad input writes nothing.
pub fn check(config: &RunConfig) -> Result<Vec<String>, RunError> {
    let run = config.run_spec()?;
    build(config, AdvisorUse::AsConfigured, Check(&config.agent, &run))?
}

/// The visitor of [`check`]: the network fits the observations, and the replay buffer fits in
/// memory (checked without allocating it).
struct Check<'a>(&'a srdqn_dqn::DqnConfig, &'a srdqn_dqn::RunSpec);

impl WithRun for Check<'_> {
    type Output = Result<Vec<String>, RunError>;
    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        srdqn_dqn::net_config(self.0, built.env.spec())?;
        srdqn_dqn::buffer_size_checked(self.0, self.1, &built.env)?;
        Ok(built.notes)
    }
}

struct Job<'a, 'p> {
    config: &'a RunConfig,
    folder: &'a RunFolder,
    resume: bool,
    options: TrainOptions<'a>,
    progress: &'p mut dyn Progress,
}

impl WithRun for Job<'_, '_> {
    type Output = Result<Summary, RunError>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        let Job {
            config,
            folder,
            resume,
            options,
            progress,
        } = self;
        let started = Instant::now();
        let Built {
            mut env,
            advisor: mut guidance,
            notes,
            ..
        } = built;
        let mut eval_env = env.clone();
        let run = config.run_spec()?;
        let name = env.spec().name.clone();
        let say = |progress: &mut dyn Progress, text: &str| -> Result<(), RunError> {
            progress.message(text);
            folder.log(text)
        };
        let (tables, state) = if resume {
            let Some((state, rows)) = folder.read_checkpoint(&config.agent, env.spec())? else {
                return Err(RunError::NoCheckpoint {
                    dir: folder.dir().to_path_buf(),
                    started: true,
                });
            };
            let tables = folder.reopen_tables(rows)?;
            progress.checkpointed(state.step);
            say(
                progress,
                &format!(
                    "resuming {} on {name} at step {} (episode {}) -> {}",
                    config.method(),
                    state.step,
                    state.episodes,
                    folder.dir().display()
                ),
            )?;
            (tables, Some(state))
        } else {
            folder.clear()?;
            folder.write_config(config)?;
            let tables = folder.create_tables(config.tensorboard)?;
            say(
                progress,
                &format!(
                    "training {} on {name}, seed {}, {} -> {}",
                    config.method(),
                    config.seed,
                    describe(run.budget),
                    folder.dir().display()
                ),
            )?;
            (tables, None)
        };
        for note in &notes {
            say(progress, note)?;
        }
        let total = match run.budget {
            Budget::Timesteps(t) | Budget::Episodes(t) => t,
        };
        let done = state.as_ref().map_or(0, |s| match run.budget {
            Budget::Timesteps(_) => s.step,
            Budget::Episodes(_) => s.episodes,
        });
        progress.start(total, done, matches!(run.budget, Budget::Episodes(_)));
        // A resumed run goes on from the best evaluation so far (`best_model.bin` holds it)
        // and the last 100 episodes (the means it reports).
        let (best_eval, recent) = match resume {
            true => (folder.best_eval()?, folder.recent_episodes(100)?),
            false => (None, Vec::new()),
        };
        let mut writer = FolderWriter {
            folder,
            tables,
            best_eval,
            recent_lengths: recent.iter().map(|e| e.1).collect(),
            progress: &mut *progress,
            recent: recent.iter().map(|e| e.0).collect(),
            checkpoints: 0,
            options,
            config,
            started,
            last_eval: None,
        };
        let result = srdqn_dqn::train(
            &mut env,
            &mut eval_env,
            &config.agent,
            &run,
            &mut guidance,
            &mut writer,
            state,
        );
        drop(writer);
        progress.finish();
        let summary = match result {
            Ok(summary) => summary,
            Err(TrainError::Interrupted { step }) => {
                let text = format!(
                    "stopped at step {step} with a checkpoint in {}",
                    folder.dir().display()
                );
                folder.log(&text)?;
                return Err(RunError::Interrupted {
                    dir: folder.dir().to_path_buf(),
                    step,
                });
            }
            Err(TrainError::Output(message)) => {
                // What is on disk is what a resume reads: say which checkpoint that is.
                let message = match folder.checkpoint_step() {
                    _ if folder.status() == Status::Complete => message,
                    Some(step) => format!(
                        "{message}; the last checkpoint, at step {step}, is kept in {}",
                        folder.dir().display()
                    ),
                    None => format!("{message}; no checkpoint was written yet"),
                };
                folder.log(&format!("error: {message}"))?;
                return Err(RunError::Output(message));
            }
            Err(other) => {
                folder.log(&format!("error: {other}"))?;
                return Err(RunError::Train(other));
            }
        };
        Ok(summary)
    }
}

fn describe(budget: Budget) -> String {
    match budget {
        Budget::Timesteps(t) => format!("{t} env steps"),
        Budget::Episodes(e) => format!("{e} episodes"),
    }
}

/// The observer that writes the run's folder and reports progress.
struct FolderWriter<'a, 'p> {
    folder: &'a RunFolder,
    tables: TableWriters,
    progress: &'p mut dyn Progress,
    recent: std::collections::VecDeque<f64>,
    recent_lengths: std::collections::VecDeque<u64>,
    best_eval: Option<f64>,
    checkpoints: u64,
    options: TrainOptions<'a>,
    config: &'a RunConfig,
    started: Instant,
    last_eval: Option<EvalRow>,
}

fn output(e: RunError) -> TrainError {
    TrainError::Output(crate::error_chain(&e))
}

impl Observer for FolderWriter<'_, '_> {
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), TrainError> {
        self.tables.episode(row).map_err(output)?;
        if self.recent.len() == 100 {
            self.recent.pop_front();
            self.recent_lengths.pop_front();
        }
        self.recent.push_back(row.ret);
        self.recent_lengths.push_back(row.length);
        // SB3 logs every `log_interval` = 4 episodes, the means over the last 100.
        if self.config.tensorboard && row.episode.is_multiple_of(4) {
            let n = self.recent.len() as f64;
            let values = [
                ("rollout/ep_rew_mean", self.recent.iter().sum::<f64>() / n),
                (
                    "rollout/ep_len_mean",
                    self.recent_lengths.iter().sum::<u64>() as f64 / n,
                ),
                ("rollout/exploration_rate", row.epsilon),
                ("time/fps", row.step as f64 / row.wall_time.max(1e-9)),
                ("train/loss", row.mean_loss.unwrap_or(f64::NAN)),
            ];
            // Before learning starts there is no loss to show (SB3 logs none either).
            let shown = values.len() - usize::from(row.mean_loss.is_none());
            self.tables
                .scalars(row.step, &values[..shown])
                .map_err(output)?;
        }
        Ok(())
    }

    fn evaluation(&mut self, row: &EvalRow, online: &QNetwork) -> Result<(), TrainError> {
        self.last_eval = Some(row.clone());
        self.tables.evaluation(row).map_err(output)?;
        // SB3's EvalCallback: a new best mean return (strictly) replaces the best model.
        if self.best_eval.is_none_or(|best| row.mean_return > best) {
            self.best_eval = Some(row.mean_return);
            self.folder.write_best_model(online).map_err(output)?;
        }
        self.tables
            .scalars(
                row.step,
                &[
                    ("eval/mean_reward", row.mean_return),
                    ("eval/mean_ep_length", row.mean_length),
                    ("eval/success_rate", row.success_rate),
                    ("eval/mean_discounted_reward", row.mean_discounted_return),
                ],
            )
            .map_err(output)
    }

    fn snapshot(&mut self, step: u64, online: &QNetwork) -> Result<(), TrainError> {
        self.folder.write_snapshot(step, online).map_err(output)
    }

    fn progress(&mut self, step: u64, episodes: u64) {
        let recent = (!self.recent.is_empty())
            .then(|| self.recent.iter().sum::<f64>() / self.recent.len() as f64);
        self.progress.update(step, episodes, recent);
    }

    fn stop_requested(&self) -> bool {
        self.options.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }

    fn checkpoint(&mut self, state: &TrainState) -> Result<(), TrainError> {
        self.tables.flush().map_err(output)?;
        self.folder
            .write_checkpoint(state, self.tables.rows())
            .map_err(output)?;
        self.progress.checkpointed(state.step);
        self.checkpoints += 1;
        if self.options.stop_after_checkpoint == Some(self.checkpoints) {
            return Err(TrainError::Output(format!(
                "stopped after checkpoint {} at step {} (--stop-at-checkpoint)",
                self.checkpoints, state.step
            )));
        }
        Ok(())
    }

    /// The final files: model, (checkpoint,) and `summary.json` last.
    fn finished(&mut self, state: &TrainState) -> Result<(), TrainError> {
        self.tables.flush().map_err(output)?;
        let summary = Summary {
            steps: state.step,
            episodes: state.episodes,
            gradient_steps: state.gradient_steps,
            final_eval: self.last_eval.clone(),
            seconds: state.seconds,
        };
        let json = summary_json(&summary, self.started.elapsed().as_secs_f64(), self.config);
        self.folder
            .finish(state, self.tables.rows(), &json, self.config.keep_final)
            .map_err(output)
    }
}

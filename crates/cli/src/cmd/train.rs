//! `srdqn train`: train DQN from a TOML config, writing metrics CSVs, the model and a summary.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use srdqn_dqn::{
    Budget, DqnConfig, EpisodeRow, EvalRow, Guidance, NoGuidance, Observer, RunSpec, Summary,
    TrainError, TrainState, net_config, train,
};
use srdqn_env::{DoorKey, Environment, OfficeWorld};
use srdqn_nn::{Adam, AdamConfig, QNetwork, ReplayBuffer};

use crate::advice;
use crate::config::{EnvChoice, RunConfig};

/// The run used when no `--config` is given: DQN on DoorKey-5x5 with the paper's action set
/// and the settings of the SR-DQN authors' lab script (γ 0.95, learning_starts 1000).
pub const DEFAULT_CONFIG: &str = include_str!("../../../../configs/doorkey5_dqn.toml");

/// Arguments of `srdqn train`.
#[derive(Args)]
pub struct TrainArgs {
    /// Run configuration (TOML); the built-in DoorKey-5x5 DQN run when absent.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override a config key, e.g. `--set agent.gamma=0.9` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Override the seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder (default: the config's `out`, else runs/<config name>-seed<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the results of an earlier run in the output folder.
    #[arg(long)]
    force: bool,
    /// Continue the run in `--out` from its last checkpoint (its own config.toml is used),
    /// to exactly the result of an uninterrupted run.
    #[arg(long, conflicts_with_all = ["config", "sets", "seed", "force"])]
    resume: bool,
    /// Testing aid: stop abruptly, as a crash would, right after writing checkpoint N.
    #[arg(long, hide = true, value_name = "N")]
    stop_at_checkpoint: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `srdqn train`.
pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    if args.resume {
        let Some(out) = &args.out else {
            bail!("--resume needs --out DIR, the folder of the run to continue");
        };
        let config = RunConfig::load(&out.join("config.toml"), &[])?;
        dispatch(&config, out, &args)?;
        return Ok(ExitCode::SUCCESS);
    }
    let (mut config, stem) = match &args.config {
        Some(path) => (
            RunConfig::load(path, &args.sets)?,
            path.file_stem()
                .map_or("run".into(), |s| s.to_string_lossy().into_owned()),
        ),
        None => (
            RunConfig::parse(DEFAULT_CONFIG, "<built-in doorkey5_dqn.toml>", &args.sets)?,
            "doorkey5_dqn".to_string(),
        ),
    };
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let out = args
        .out
        .clone()
        .or_else(|| config.out.clone())
        .unwrap_or_else(|| PathBuf::from(format!("runs/{stem}-seed{}", config.seed)));
    if args.config.is_none() {
        config.resolve_paths(Path::new("."))?;
    }
    dispatch(&config, &out, &args)?;
    Ok(ExitCode::SUCCESS)
}

/// Builds the environment and the guidance the config asks for, and trains.
fn dispatch(config: &RunConfig, out: &Path, args: &TrainArgs) -> anyhow::Result<Summary> {
    let run = config.run_spec()?;
    let advisor = config
        .advisor
        .as_ref()
        .filter(|_| advice::wanted(config.advisor.as_ref()));
    match (config.env_choice()?, advisor) {
        (EnvChoice::DoorKey(c), Some(section)) => {
            let env = DoorKey::new(c)?;
            let mut guidance = advice::doorkey(section, &env)?;
            execute(env, config, &run, out, args, &mut guidance)
        }
        (EnvChoice::DoorKey(c), None) => {
            execute(DoorKey::new(c)?, config, &run, out, args, &mut NoGuidance)
        }
        (EnvChoice::Office(c), Some(section)) => {
            let env = OfficeWorld::new(c)?;
            let mut guidance = advice::office(section, &env)?;
            execute(env, config, &run, out, args, &mut guidance)
        }
        (EnvChoice::Office(c), None) => execute(
            OfficeWorld::new(c)?,
            config,
            &run,
            out,
            args,
            &mut NoGuidance,
        ),
    }
}

fn execute<E: Environment + Clone, G: Guidance>(
    mut env: E,
    config: &RunConfig,
    run: &RunSpec,
    out: &Path,
    args: &TrainArgs,
    guidance: &mut G,
) -> anyhow::Result<Summary> {
    let algo = if guidance.active() { "SR-DQN" } else { "DQN" };
    let mut eval_env = env.clone();
    let name = env.spec().name.clone();
    let (mut output, resume) = if args.resume {
        let (state, rows) = load_checkpoint(out, config, env.spec())?;
        if state.step == 0 && rows.0 == 0 {
            bail!("{}: the checkpoint holds no progress", out.display());
        }
        let mut output = RunOutput::reopen(out, run.budget, args.quiet, rows)?;
        output.stop_at = args.stop_at_checkpoint;
        eprintln!(
            "resuming {algo} on {name} at step {} (episode {}) -> {}",
            state.step,
            state.episodes,
            out.display()
        );
        (output, Some(state))
    } else {
        let mut output = RunOutput::create(out, config, run.budget, args.force, args.quiet)?;
        output.stop_at = args.stop_at_checkpoint;
        eprintln!(
            "training {algo} on {name}, seed {}, {} -> {}",
            config.seed,
            describe(run.budget),
            out.display()
        );
        (output, None)
    };
    if let Some(state) = &resume {
        let complete = match run.budget {
            Budget::Timesteps(t) => state.step >= t,
            Budget::Episodes(e) => state.episodes >= e,
        };
        if complete {
            bail!("{}: the run is already complete", out.display());
        }
    }
    let summary = train(
        &mut env,
        &mut eval_env,
        &config.agent,
        run,
        guidance,
        &mut output,
        resume,
    )
    .map_err(|e| match e {
        TrainError::Output(m) => anyhow::anyhow!(m),
        other => anyhow::Error::new(other),
    })?;
    output.finish(&summary, &config.agent)?;
    Ok(summary)
}

fn describe(budget: Budget) -> String {
    match budget {
        Budget::Timesteps(t) => format!("{t} env steps"),
        Budget::Episodes(e) => format!("{e} episodes"),
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename, so a reader never sees a
/// half-written file and an earlier version survives a failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Counters of `state.json` in a checkpoint folder.
#[derive(serde::Serialize, serde::Deserialize)]
struct CheckpointMeta {
    step: u64,
    episodes: u64,
    gradient_steps: u64,
    epsilon: f64,
    checkpointed: u64,
    /// Rows of episodes.csv and evals.csv (after the header) written when it was taken.
    episode_rows: u64,
    eval_rows: u64,
    /// Whether the run was finished (the final state, possibly mid-episode).
    complete: bool,
}

/// Writes `state` as `dir/checkpoint/` (`state.json`, `online.bin` with the optimizer,
/// `target.bin`, `replay.bin`): built in `checkpoint.tmp/`, then swapped in by renames, so a
/// crash leaves the previous checkpoint intact.
fn write_checkpoint(
    dir: &Path,
    state: &TrainState,
    rows: (u64, u64),
    complete: bool,
) -> anyhow::Result<()> {
    let tmp = dir.join("checkpoint.tmp");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let meta = CheckpointMeta {
        step: state.step,
        episodes: state.episodes,
        gradient_steps: state.gradient_steps,
        epsilon: state.epsilon,
        checkpointed: state.checkpointed,
        episode_rows: rows.0,
        eval_rows: rows.1,
        complete,
    };
    std::fs::write(tmp.join("state.json"), serde_json::to_string_pretty(&meta)?)?;
    std::fs::write(
        tmp.join("online.bin"),
        srdqn_nn::encode(&state.online, Some(&state.adam)),
    )?;
    std::fs::write(
        tmp.join("target.bin"),
        srdqn_nn::encode(&state.target, None),
    )?;
    let replay = File::create(tmp.join("replay.bin"))?;
    let mut w = BufWriter::new(replay);
    state.buffer.write_to(&mut w)?;
    w.flush()?;
    let live = dir.join("checkpoint");
    let old = dir.join("checkpoint.old");
    if old.exists() {
        std::fs::remove_dir_all(&old)?;
    }
    if live.exists() {
        std::fs::rename(&live, &old)?;
    }
    std::fs::rename(&tmp, &live)?;
    if old.exists() {
        std::fs::remove_dir_all(&old)?;
    }
    Ok(())
}

/// Reads `dir/checkpoint/` back into a state for `config` on an environment with `spec`;
/// also returns the CSV row counts it recorded.
fn load_checkpoint(
    dir: &Path,
    config: &RunConfig,
    spec: &srdqn_env::EnvSpec,
) -> anyhow::Result<(TrainState, (u64, u64))> {
    let ck = dir.join("checkpoint");
    let read = |name: &str| -> anyhow::Result<Vec<u8>> {
        let path = ck.join(name);
        std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))
    };
    let meta: CheckpointMeta = serde_json::from_slice(&read("state.json")?)
        .with_context(|| format!("{}: bad state.json", ck.display()))?;
    if meta.complete {
        bail!("{}: the run is already complete", dir.display());
    }
    let net = net_config(&config.agent, spec)?;
    let mut online = QNetwork::zeroed(&net)?;
    let mut adam = Adam::new(
        online.num_params(),
        AdamConfig {
            lr: config.agent.learning_rate,
            ..AdamConfig::default()
        },
    );
    srdqn_nn::decode_into(&read("online.bin")?, &mut online, Some(&mut adam))
        .with_context(|| format!("{}/online.bin", ck.display()))?;
    let mut target = QNetwork::zeroed(&net)?;
    srdqn_nn::decode_into(&read("target.bin")?, &mut target, None)
        .with_context(|| format!("{}/target.bin", ck.display()))?;
    let buffer = ReplayBuffer::read_from(&mut read("replay.bin")?.as_slice())
        .with_context(|| format!("{}/replay.bin", ck.display()))?;
    let state = TrainState {
        step: meta.step,
        episodes: meta.episodes,
        gradient_steps: meta.gradient_steps,
        epsilon: meta.epsilon,
        checkpointed: meta.checkpointed,
        online,
        target,
        adam,
        buffer,
    };
    Ok((state, (meta.episode_rows, meta.eval_rows)))
}

/// Keeps the header and the first `rows` lines of a CSV file, and opens it for appending.
fn truncate_csv(path: &Path, rows: u64) -> anyhow::Result<BufWriter<File>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let kept: Vec<&str> = text.lines().take(rows as usize + 1).collect();
    if kept.len() != rows as usize + 1 {
        bail!(
            "{} has {} rows, fewer than the checkpoint's {rows}",
            path.display(),
            kept.len().saturating_sub(1)
        );
    }
    let mut body = kept.join("\n");
    body.push('\n');
    write_atomic(path, body.as_bytes())?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    Ok(BufWriter::new(file))
}

/// The observer that writes a run's folder and draws the progress bar.
struct RunOutput {
    dir: PathBuf,
    episodes: BufWriter<File>,
    evals: BufWriter<File>,
    bar: ProgressBar,
    budget: Budget,
    recent: VecDeque<f64>,
    curve: Vec<(u64, f64)>,
    eval_rows: Vec<EvalRow>,
    started: Instant,
    /// CSV rows written so far (after the headers), for checkpoints.
    rows: (u64, u64),
    checkpoints: u64,
    stop_at: Option<u64>,
}

impl RunOutput {
    fn create(
        dir: &Path,
        config: &RunConfig,
        budget: Budget,
        force: bool,
        quiet: bool,
    ) -> anyhow::Result<RunOutput> {
        let episodes_path = dir.join("episodes.csv");
        if episodes_path.exists() && !force {
            bail!(
                "{} already holds a run (episodes.csv); choose another --out or pass --force",
                dir.display()
            );
        }
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let resolved = toml::to_string(config).context("cannot print the resolved config")?;
        write_atomic(&dir.join("config.toml"), resolved.as_bytes())?;
        let open = |name: &str, header: &str| -> anyhow::Result<BufWriter<File>> {
            let path = dir.join(name);
            let mut w = BufWriter::new(
                File::create(&path).with_context(|| format!("cannot create {}", path.display()))?,
            );
            writeln!(w, "{header}")?;
            Ok(w)
        };
        Ok(RunOutput::new(
            dir,
            open("episodes.csv", EpisodeRow::CSV_HEADER)?,
            open("evals.csv", EvalRow::CSV_HEADER)?,
            budget,
            quiet,
            (0, 0),
        ))
    }

    /// Continues the folder of a checkpointed run: CSVs cut back to the checkpoint's rows.
    fn reopen(dir: &Path, budget: Budget, quiet: bool, rows: (u64, u64)) -> anyhow::Result<Self> {
        let episodes = truncate_csv(&dir.join("episodes.csv"), rows.0)?;
        let evals = truncate_csv(&dir.join("evals.csv"), rows.1)?;
        Ok(RunOutput::new(dir, episodes, evals, budget, quiet, rows))
    }

    fn new(
        dir: &Path,
        episodes: BufWriter<File>,
        evals: BufWriter<File>,
        budget: Budget,
        quiet: bool,
        rows: (u64, u64),
    ) -> RunOutput {
        let total = match budget {
            Budget::Timesteps(t) | Budget::Episodes(t) => t,
        };
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(total)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} {per_sec} eta {eta} {msg}",
            )
            .expect("static template")
            .progress_chars("=> "),
        );
        RunOutput {
            dir: dir.to_path_buf(),
            episodes,
            evals,
            bar,
            budget,
            recent: VecDeque::with_capacity(100),
            curve: Vec::new(),
            eval_rows: Vec::new(),
            started: Instant::now(),
            rows,
            checkpoints: 0,
            stop_at: None,
        }
    }

    fn finish(&mut self, summary: &Summary, agent: &DqnConfig) -> anyhow::Result<()> {
        self.bar.finish_and_clear();
        // Throughput over training alone: the final checkpoint (the replay buffer, ~5% of a
        // 300k-step run) is written after it.
        let seconds = summary.seconds;
        let sps = summary.steps as f64 / seconds.max(1e-9);
        let final_eval = summary.final_eval.as_ref();
        let json = serde_json::json!({
            "steps": summary.steps,
            "episodes": summary.episodes,
            "gradient_steps": summary.gradient_steps,
            "seconds": seconds,
            "steps_per_second": sps,
            "wall_seconds": self.started.elapsed().as_secs_f64(),
            "final_eval_mean_return": final_eval.map(|e| e.mean_return),
            "final_eval_success_rate": final_eval.map(|e| e.success_rate),
            "gamma": agent.gamma,
        });
        write_atomic(
            &self.dir.join("summary.json"),
            serde_json::to_string_pretty(&json)?.as_bytes(),
        )?;
        let stdout = std::io::stdout();
        writeln!(stdout.lock(), "{}", self.curve_summary(summary, seconds))?;
        Ok(())
    }

    /// The learning curve in ten windows of the budget, then the evaluations.
    fn curve_summary(&self, summary: &Summary, seconds: f64) -> String {
        let mut s = String::new();
        let total = summary.steps.max(1);
        s.push_str(&format!(
            "{} steps, {} episodes, {} gradient steps in {:.1} s ({:.0} steps/s)\n",
            summary.steps,
            summary.episodes,
            summary.gradient_steps,
            seconds,
            summary.steps as f64 / seconds.max(1e-9)
        ));
        s.push_str("training return by tenth of the run (mean over its episodes):\n");
        for w in 0..10u64 {
            let (lo, hi) = (total * w / 10, total * (w + 1) / 10);
            let window: Vec<f64> = self
                .curve
                .iter()
                .filter(|(step, _)| *step > lo && *step <= hi)
                .map(|(_, r)| *r)
                .collect();
            let mean = if window.is_empty() {
                "-".to_string()
            } else {
                format!("{:.3}", window.iter().sum::<f64>() / window.len() as f64)
            };
            s.push_str(&format!(
                "  steps {:>9}-{:<9} {:>6} episodes  return {mean}\n",
                lo,
                hi,
                window.len()
            ));
        }
        if !self.eval_rows.is_empty() {
            s.push_str("greedy evaluations (step: mean return, success rate):\n");
            for e in &self.eval_rows {
                s.push_str(&format!(
                    "  {:>9}: {:.3}  {:.0}%\n",
                    e.step,
                    e.mean_return,
                    100.0 * e.success_rate
                ));
            }
        }
        s.push_str(&format!("results in {}", self.dir.display()));
        s
    }
}

fn output_error(e: std::io::Error) -> TrainError {
    TrainError::Output(format!("writing results: {e}"))
}

impl Observer for RunOutput {
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), TrainError> {
        writeln!(self.episodes, "{}", row.csv()).map_err(output_error)?;
        if self.recent.len() == 100 {
            self.recent.pop_front();
        }
        self.recent.push_back(row.ret);
        self.curve.push((row.step, row.ret));
        self.rows.0 += 1;
        if let Budget::Episodes(_) = self.budget {
            self.bar.set_position(row.episode);
        }
        Ok(())
    }

    fn evaluation(&mut self, row: &EvalRow) -> Result<(), TrainError> {
        writeln!(self.evals, "{}", row.csv()).map_err(output_error)?;
        self.evals.flush().map_err(output_error)?;
        self.episodes.flush().map_err(output_error)?;
        self.eval_rows.push(row.clone());
        self.rows.1 += 1;
        Ok(())
    }

    fn progress(&mut self, step: u64, _episodes: u64) {
        if let Budget::Timesteps(_) = self.budget {
            self.bar.set_position(step);
        }
        if !self.recent.is_empty() {
            let mean = self.recent.iter().sum::<f64>() / self.recent.len() as f64;
            self.bar.set_message(format!("return(100) {mean:.3}"));
        }
    }

    fn checkpoint(&mut self, state: &TrainState) -> Result<(), TrainError> {
        self.episodes.flush().map_err(output_error)?;
        self.evals.flush().map_err(output_error)?;
        write_checkpoint(&self.dir, state, self.rows, false)
            .map_err(|e| TrainError::Output(format!("{e:#}")))?;
        self.checkpoints += 1;
        if self.stop_at == Some(self.checkpoints) {
            return Err(TrainError::Output(format!(
                "stopped after checkpoint {} at step {} (--stop-at-checkpoint)",
                self.checkpoints, state.step
            )));
        }
        Ok(())
    }

    fn finished(&mut self, state: &TrainState) -> Result<(), TrainError> {
        self.episodes.flush().map_err(output_error)?;
        self.evals.flush().map_err(output_error)?;
        let model = srdqn_nn::encode(&state.online, None);
        write_atomic(&self.dir.join("model.bin"), &model)
            .and_then(|()| write_checkpoint(&self.dir, state, self.rows, true))
            .map_err(|e| TrainError::Output(format!("{e:#}")))
    }
}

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
    Budget, DqnConfig, EpisodeRow, EvalRow, NoGuidance, Observer, RunSpec, Summary, TrainError,
    train,
};
use srdqn_env::{DoorKey, Environment, OfficeWorld};
use srdqn_nn::QNetwork;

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
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `srdqn train`.
pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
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
    let run = config.run_spec()?;
    let summary = match config.env_choice()? {
        EnvChoice::DoorKey(c) => {
            let env = DoorKey::new(c)?;
            execute(env, &config, &run, &out, &args)?
        }
        EnvChoice::Office(c) => {
            let env = OfficeWorld::new(c)?;
            execute(env, &config, &run, &out, &args)?
        }
    };
    let _ = summary;
    Ok(ExitCode::SUCCESS)
}

fn execute<E: Environment + Clone>(
    mut env: E,
    config: &RunConfig,
    run: &RunSpec,
    out: &Path,
    args: &TrainArgs,
) -> anyhow::Result<Summary> {
    let mut eval_env = env.clone();
    let name = env.spec().name.clone();
    let mut output = RunOutput::create(out, config, run.budget, args.force, args.quiet)?;
    eprintln!(
        "training DQN on {name}, seed {}, {} -> {}",
        config.seed,
        describe(run.budget),
        out.display()
    );
    let summary = train(
        &mut env,
        &mut eval_env,
        &config.agent,
        run,
        &mut NoGuidance,
        &mut output,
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

/// The observer that writes a run's folder and draws the progress bar.
struct RunOutput {
    dir: PathBuf,
    episodes: BufWriter<File>,
    evals: BufWriter<File>,
    bar: ProgressBar,
    budget: Budget,
    recent: VecDeque<f64>,
    rows: Vec<(u64, f64)>,
    eval_rows: Vec<EvalRow>,
    started: Instant,
    model: Option<Vec<u8>>,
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
        Ok(RunOutput {
            dir: dir.to_path_buf(),
            episodes: open("episodes.csv", EpisodeRow::CSV_HEADER)?,
            evals: open("evals.csv", EvalRow::CSV_HEADER)?,
            bar,
            budget,
            recent: VecDeque::with_capacity(100),
            rows: Vec::new(),
            eval_rows: Vec::new(),
            started: Instant::now(),
            model: None,
        })
    }

    fn finish(&mut self, summary: &Summary, agent: &DqnConfig) -> anyhow::Result<()> {
        self.bar.finish_and_clear();
        self.episodes.flush()?;
        self.evals.flush()?;
        if let Some(model) = self.model.take() {
            write_atomic(&self.dir.join("model.bin"), &model)?;
        }
        let seconds = self.started.elapsed().as_secs_f64();
        let sps = summary.steps as f64 / seconds.max(1e-9);
        let final_eval = summary.final_eval.as_ref();
        let json = serde_json::json!({
            "steps": summary.steps,
            "episodes": summary.episodes,
            "gradient_steps": summary.gradient_steps,
            "seconds": seconds,
            "steps_per_second": sps,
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
                .rows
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
        self.rows.push((row.step, row.ret));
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

    fn finished(&mut self, online: &QNetwork) -> Result<(), TrainError> {
        self.model = Some(srdqn_nn::encode(online, None));
        Ok(())
    }
}

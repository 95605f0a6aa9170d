//! `srdqn train`: train DQN or SR-DQN from a TOML config into a run folder.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::bail;
use clap::Args;
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use srdqn_run::report::RunReport;
use srdqn_run::{Progress, RunConfig, Start, TrainOptions, Trained};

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
    /// Replace an earlier run in the output folder (every file of it is removed first).
    #[arg(long)]
    force: bool,
    /// Refuse rules that cannot act as written (a body atom nothing defines, `do(c)` for no
    /// action `c`, no `do/1` at all) instead of training with a note: such a run would be
    /// plain DQN.
    #[arg(long)]
    strict: bool,
    /// Continue the run in `--out` from its last checkpoint (its own config.toml is used),
    /// to exactly the result of an uninterrupted run.
    #[arg(long, conflicts_with_all = ["config", "sets", "seed", "force"])]
    resume: bool,
    /// With --resume: train the run further, to this many env steps in all, keeping the
    /// schedule of its first budget (`[budget] schedule_timesteps`): the result is the run of
    /// that budget and schedule trained in one go.
    #[arg(
        long,
        value_name = "N",
        requires = "resume",
        conflicts_with = "episodes"
    )]
    total_timesteps: Option<u64>,
    /// With --resume: the same for a run whose budget is in episodes.
    #[arg(long, value_name = "N", requires = "resume")]
    episodes: Option<u64>,
    /// Testing aid: stop abruptly, as a crash would, right after writing checkpoint N.
    #[arg(long, hide = true, value_name = "N")]
    stop_at_checkpoint: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `srdqn train`.
pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    let (config, out, start) = if args.resume {
        let Some(out) = &args.out else {
            bail!("--resume needs --out DIR, the folder of the run to continue");
        };
        // The folder's own config is read by the runner; this one only labels messages.
        let config = RunConfig::parse(DEFAULT_CONFIG, "<built-in>", &[])?;
        (config, out.clone(), Start::Resume)
    } else {
        let (mut config, stem) = match &args.config {
            Some(path) => (
                RunConfig::load(path, &args.sets)?,
                path.file_stem()
                    .map_or("run".into(), |s| s.to_string_lossy().into_owned()),
            ),
            None => {
                let mut c =
                    RunConfig::parse(DEFAULT_CONFIG, "<built-in doorkey5_dqn.toml>", &args.sets)?;
                c.resolve_paths(Path::new("."))?;
                (c, "doorkey5_dqn".to_string())
            }
        };
        if let Some(seed) = args.seed {
            config.seed = seed;
        }
        let out = args
            .out
            .clone()
            .or_else(|| config.out.clone())
            .unwrap_or_else(|| PathBuf::from(format!("runs/{stem}-seed{}", config.seed)));
        (config, out, Start::Fresh { force: args.force })
    };
    let stop = crate::signals::stop_flag(crate::signals::Stopping::Run(out.clone()));
    let options = TrainOptions {
        start,
        stop: Some(stop),
        stop_after_checkpoint: args.stop_at_checkpoint,
        strict: args.strict,
    };
    let mut console = Console::new(args.quiet);
    let further = match (args.total_timesteps, args.episodes) {
        (Some(t), _) => Some(srdqn_dqn::Budget::Timesteps(t)),
        (None, Some(e)) => Some(srdqn_dqn::Budget::Episodes(e)),
        (None, None) => None,
    };
    let trained = match further {
        Some(budget) => srdqn_run::train_further(&out, budget, options, &mut console)?,
        None => srdqn_run::train(&config, &out, options, &mut console)?,
    };
    let Trained::Finished(summary) = trained else {
        unreachable!("only Start::Auto leaves a complete run as it is")
    };
    // Through `?`, so a closed pipe (`srdqn train | head`) is not a panic.
    let mut out_text = std::io::stdout().lock();
    writeln!(
        out_text,
        "{} steps, {} episodes, {} gradient steps in {:.1} s ({:.0} steps/s)",
        summary.steps,
        summary.episodes,
        summary.gradient_steps,
        summary.seconds,
        summary.steps as f64 / summary.seconds.max(1e-9)
    )?;
    write!(out_text, "{}", RunReport::read(&out)?.text())?;
    writeln!(out_text, "results in {}", out.display())?;
    Ok(ExitCode::SUCCESS)
}

/// The console side of a run: messages on stderr and a progress bar (hidden when quiet or
/// not on a terminal).
pub struct Console {
    bar: ProgressBar,
    episodes: bool,
}

impl Console {
    /// A console, quiet or not.
    pub fn new(quiet: bool) -> Console {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(0)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} {rate} eta {eta} {msg}",
            )
            .expect("static template")
            .with_key(
                "rate",
                |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = w.write_str(&per_second(state.per_sec()));
                },
            )
            .progress_chars("=> "),
        );
        Console {
            bar,
            episodes: false,
        }
    }
}

impl Progress for Console {
    fn start(&mut self, total: u64, done: u64, episodes: bool) {
        self.bar.set_length(total);
        self.bar.set_position(done);
        self.bar.reset_eta();
        self.episodes = episodes;
    }
    fn update(&mut self, step: u64, episodes: u64, recent: Option<f64>) {
        self.bar
            .set_position(if self.episodes { episodes } else { step });
        if let Some(r) = recent {
            self.bar.set_message(format!("return(100) {r:.3}"));
        }
    }
    fn message(&mut self, text: &str) {
        self.bar.suspend(|| eprintln!("{text}"));
    }
    fn checkpointed(&mut self, step: u64) {
        // For the message of a second Ctrl-C.
        crate::signals::checkpointed(step);
    }
    fn finish(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// A rate for the progress bar, rounded as a person reads it: `148,392/s`, `42/s`, `2.5/s`
/// (indicatif's `{per_sec}` prints four decimals, `148,391.7162/s`).
pub fn per_second(rate: f64) -> String {
    if !rate.is_finite() || rate <= 0.0 {
        return "0/s".into();
    }
    if rate < 9.95 {
        return format!("{rate:.1}/s");
    }
    let digits = format!("{:.0}", rate.round());
    let mut grouped = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            grouped.push(',');
        }
        grouped.push(c);
    }
    format!("{grouped}/s")
}

#[cfg(test)]
mod tests {
    use super::per_second;

    #[test]
    fn rates_are_rounded_and_grouped_by_thousands() {
        for (rate, text) in [
            (148_391.716_2, "148,392/s"),
            (1_234_567.4, "1,234,567/s"),
            (999.5, "1,000/s"),
            (100.0, "100/s"),
            (42.4, "42/s"),
            (9.96, "10/s"),
            (2.54, "2.5/s"),
            (0.04, "0.0/s"),
            (0.0, "0/s"),
            (f64::NAN, "0/s"),
            (f64::INFINITY, "0/s"),
        ] {
            assert_eq!(per_second(rate), text, "{rate}");
        }
    }
}

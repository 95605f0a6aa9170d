//! `srdqn reproduce`: every experiment file of the paper's reproduction, in order, through
//! the sweep library, then the report (`srdqn report`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use srdqn_paper::{Reproduction, Scale, plan_all};
use srdqn_run::sweep::{RunOutcome, execute, parse_shard, shard};

use super::sweep::Display;

/// Arguments of `srdqn reproduce`.
///
/// Runs experiments/paper/{tune_doorkey, tune_office, office, doorkey, ablation_components,
/// ablation_epsilon, ablation_rho}.toml in that order (every run's config is checked before
/// anything runs), each experiment's runs in OUT/<name>/ as `srdqn sweep` puts them (complete
/// runs skipped, checkpointed ones resumed: rerun the same command after any stop), then
/// writes the report into OUT/report/ (report.md, runs.csv, final_returns.csv, times.csv,
/// figures/).
///
/// --quick: a check of the whole machinery in about ten minutes on 2 cores — every
/// experiment file, figure and table — with every run's budget and evaluation period ÷ 10
/// (applied after the files' own settings and axes), at most 10 evaluation episodes, and the
/// first 2 seeds of each file; its runs go to runs/paper-quick, never mixed with real ones.
#[derive(Args)]
pub struct ReproduceArgs {
    /// The scaled-down check (budgets ÷ 10, 2 seeds; default folder runs/paper-quick).
    #[arg(long)]
    quick: bool,
    /// The tests' scale (1,000 steps per run, 1 seed; default folder runs/paper-tiny).
    #[arg(long, hide = true, conflicts_with = "quick")]
    tiny: bool,
    /// Runs at once, one thread each (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only the share I/N of each experiment's runs (as `srdqn sweep --shard`); gather
    /// the shards' folders, then `srdqn report --runs OUT`.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Where the runs go (default runs/paper; with --quick runs/paper-quick).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The experiment files' folder.
    #[arg(long, default_value = srdqn_paper::EXPERIMENTS_DIR)]
    experiments: PathBuf,
    /// No progress display.
    #[arg(long)]
    quiet: bool,
}

/// Runs `srdqn reproduce`.
pub fn run(args: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let scale = super::report::scale(args.quick, args.tiny);
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(match scale {
            Scale::Full => "runs/paper",
            Scale::Quick => "runs/paper-quick",
            Scale::Tiny => "runs/paper-tiny",
        })
    });
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    // Every run of every file planned and checked before anything runs.
    let plans = plan_all(&args.experiments, &out, scale)
        .map_err(|e| super::report::experiments_hint(e, &args.experiments))?;
    let stop = crate::signals::stop_flag(crate::signals::Stopping::Runs);
    let started = std::time::Instant::now();
    let (mut failed, mut interrupted) = (0, 0);
    for p in &plans {
        let all = p.runs.len();
        let runs = match args.shard {
            Some((i, n)) => shard(p.runs.clone(), i, n),
            None => p.runs.clone(),
        };
        eprintln!(
            "reproduce ({} scale) {}: {} runs{} on {jobs} threads -> {}",
            scale.name(),
            p.experiment.path.display(),
            runs.len(),
            args.shard
                .map_or(String::new(), |(i, n)| format!(" (shard {i}/{n} of {all})")),
            p.out.display()
        );
        let display = Display::new(&runs, args.quiet);
        let outcomes = execute(&runs, jobs, stop, &display);
        display.bar.finish_and_clear();
        // Each failed run was named as it ended (the display's `ended`), so only counted here.
        for outcome in &outcomes {
            match outcome {
                RunOutcome::Failed(_) => failed += 1,
                RunOutcome::Interrupted => interrupted += 1,
                _ => {}
            }
        }
        if interrupted > 0 {
            break;
        }
    }
    eprintln!(
        "runs: {failed} failed, {interrupted} not finished; {:.0} s",
        started.elapsed().as_secs_f64()
    );
    // The report of whatever is there: partial results are marked as such.
    let repro = Reproduction::gather(&args.experiments, &out, scale)
        .map_err(|e| super::report::experiments_hint(e, &args.experiments))?;
    super::report::write(&repro, &out.join("report"))?;
    if interrupted > 0 {
        eprintln!("stopped: rerun the same command to continue");
        return Ok(ExitCode::from(130));
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

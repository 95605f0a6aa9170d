//! `srdqn sweep`: a grid of runs from an experiment file, on every core, resumable after any
//! kill, shardable over a cluster (see `srdqn_run::sweep` for the file format).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use srdqn_dqn::Budget;
use srdqn_run::sweep::{
    Experiment, PlannedRun, RunOutcome, SweepObserver, execute, parse_shard, plan, shard,
};

/// Arguments of `srdqn sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// The experiment file (TOML: base, out, seeds, [set], [variants.NAME], [axes]).
    experiment: PathBuf,
    /// Where the runs go (default: the file's `out`, else runs/<file name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Runs at once, one thread each (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Refuse every run whose rules cannot act as written (as `train --strict`; an
    /// experiment file says it with `strict = true`).
    #[arg(long)]
    strict: bool,
    /// Print the runs (id and folder) without running them.
    #[arg(long)]
    plan: bool,
    /// Run only the share I/N of the runs (every N-th from the I-th), e.g. a Slurm array task.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// No progress display.
    #[arg(long)]
    quiet: bool,
}

/// Runs `srdqn sweep`.
pub fn run(args: SweepArgs) -> anyhow::Result<ExitCode> {
    let exp = Experiment::load(&args.experiment)?;
    let out = args.out.clone().unwrap_or_else(|| exp.out.clone());
    let mut runs = plan(&exp, &out)?;
    if args.strict {
        runs.iter_mut().for_each(|r| r.strict = true);
    }
    let all = runs.len();
    if let Some((i, n)) = args.shard {
        runs = shard(runs, i, n);
    }
    if args.plan {
        for r in &runs {
            // Through `?`, so a closed pipe (`srdqn sweep --plan | head`) is not a panic.
            writeln!(std::io::stdout().lock(), "{}\t{}", r.id, r.dir.display())?;
        }
        eprintln!(
            "{} runs{} of {} in {}",
            runs.len(),
            args.shard
                .map_or(String::new(), |(i, n)| format!(" (shard {i}/{n})")),
            all,
            exp.path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    eprintln!(
        "sweep {}: {} runs{} on {jobs} threads -> {}",
        exp.path.display(),
        runs.len(),
        args.shard
            .map_or(String::new(), |(i, n)| format!(" (shard {i}/{n} of {all})")),
        out.display()
    );
    let display = Display::new(&runs, args.quiet);
    let stop = crate::signals::stop_flag(crate::signals::Stopping::Runs);
    let outcomes = execute(&runs, jobs, stop, &display);
    display.bar.finish_and_clear();
    // Each failed run was named as it ended (`Display::ended`), so only counted here.
    let (mut trained, mut skipped, mut failed, mut interrupted) = (0, 0, 0, 0);
    for outcome in &outcomes {
        match outcome {
            RunOutcome::Trained(_) => trained += 1,
            RunOutcome::Skipped => skipped += 1,
            RunOutcome::Interrupted => interrupted += 1,
            RunOutcome::Failed(_) => failed += 1,
        }
    }
    eprintln!(
        "{trained} trained, {skipped} already complete, {failed} failed, {interrupted} not \
         finished; {:.0} s",
        display.started.elapsed().as_secs_f64()
    );
    if interrupted > 0 {
        eprintln!(
            "stopped: rerun the same command to continue (finished runs are kept, the others \
             resume from their checkpoints)"
        );
        return Ok(ExitCode::from(130));
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The sweep's progress line: runs done, running, left; env steps per second over all jobs;
/// the time left. Hidden when quiet or not on a terminal. Also `srdqn reproduce`'s.
pub(crate) struct Display {
    pub(crate) bar: ProgressBar,
    budgets: Vec<u64>,
    done: AtomicUsize,
    running: AtomicUsize,
    total: usize,
    steps: AtomicU64,
    pub(crate) started: Instant,
    last_draw: Mutex<Instant>,
}

impl Display {
    pub(crate) fn new(runs: &[PlannedRun], quiet: bool) -> Display {
        let budgets: Vec<u64> = runs
            .iter()
            .map(|r| match r.config.budget() {
                Ok(Budget::Timesteps(t)) => t,
                _ => 0,
            })
            .collect();
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            let b = ProgressBar::with_draw_target(
                Some(budgets.iter().sum()),
                ProgressDrawTarget::stderr(),
            );
            b.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {msg} eta {eta}")
                    .expect("static template")
                    .progress_chars("=> "),
            );
            b
        };
        Display {
            bar,
            budgets,
            done: AtomicUsize::new(0),
            running: AtomicUsize::new(0),
            total: runs.len(),
            steps: AtomicU64::new(0),
            started: Instant::now(),
            last_draw: Mutex::new(Instant::now()),
        }
    }

    fn redraw(&self) {
        let done = self.done.load(Ordering::Relaxed);
        let running = self.running.load(Ordering::Relaxed);
        let secs = self.started.elapsed().as_secs_f64().max(1e-9);
        let rate = self.steps.load(Ordering::Relaxed) as f64 / secs;
        self.bar.set_message(format!(
            "runs {done} done, {running} running, {} left | {rate:.0} env steps/s",
            self.total - done - running
        ));
    }
}

impl SweepObserver for Display {
    fn started(&self, _index: usize, _run: &PlannedRun) {
        self.running.fetch_add(1, Ordering::Relaxed);
        self.redraw();
    }
    fn steps(&self, n: u64) {
        self.steps.fetch_add(n, Ordering::Relaxed);
        self.bar.inc(n);
        // Redraw the message a few times a second at most.
        if let Ok(mut last) = self.last_draw.try_lock()
            && last.elapsed().as_millis() > 250
        {
            *last = Instant::now();
            self.redraw();
        }
    }
    fn resumed(&self, n: u64) {
        let len = self.bar.length().unwrap_or(0);
        self.bar.set_length(len.saturating_sub(n));
    }
    fn ended(&self, index: usize, run: &PlannedRun, outcome: &RunOutcome) {
        self.running.fetch_sub(1, Ordering::Relaxed);
        self.done.fetch_add(1, Ordering::Relaxed);
        match outcome {
            RunOutcome::Skipped => {
                let len = self.bar.length().unwrap_or(0);
                self.bar.set_length(len.saturating_sub(self.budgets[index]));
            }
            // The one line naming a failed run, as soon as it fails (the sweep's last line
            // counts them).
            RunOutcome::Failed(message) => self
                .bar
                .suspend(|| eprintln!("failed: {} ({}): {message}", run.id, run.dir.display())),
            _ => {}
        }
        self.redraw();
    }
}

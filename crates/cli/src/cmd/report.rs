//! `srdqn report`: the reproduction's report from run folders — figures (one per panel of the
//! paper, PNG and SVG), final-return tables with their statistics, the execution-time table
//! and a verdict per claim (`srdqn_paper`), written as `report.md` with CSV summaries.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use srdqn_paper::{FigureOutcome, Panel, Reproduction, Scale};
use srdqn_plot::{ChartOptions, Curve, Metric, PlotError, Run, draw_chart};
use srdqn_run::RunError;

/// Arguments of `srdqn report`.
#[derive(Args)]
pub struct ReportArgs {
    /// The runs' folder: each experiment's runs in RUNS/<experiment name>, as `srdqn
    /// reproduce` writes them.
    #[arg(long, default_value = "runs/paper")]
    runs: PathBuf,
    /// Where report.md, runs.csv, final_returns.csv, times.csv and figures/ go (default:
    /// RUNS/report).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The experiment files (the expected runs are their plans).
    #[arg(long, default_value = srdqn_paper::EXPERIMENTS_DIR)]
    experiments: PathBuf,
    /// The runs are `srdqn reproduce --quick`'s (2 seeds, budgets ÷ 10).
    #[arg(long)]
    quick: bool,
    /// The runs are the tests' tiny ones.
    #[arg(long, hide = true, conflicts_with = "quick")]
    tiny: bool,
    /// Also archive every complete run into DIR (same folders as under RUNS): its config,
    /// summary and evaluations, and its episodes condensed to 200 rows (`srdqn_run::archive`).
    /// A reproduction goes on from an archive: copy it into RUNS and rerun `srdqn reproduce`,
    /// which skips the archived runs.
    #[arg(long, value_name = "DIR")]
    archive: Option<PathBuf>,
}

/// The scale of `--quick` / `--tiny`.
pub fn scale(quick: bool, tiny: bool) -> Scale {
    if tiny {
        Scale::Tiny
    } else if quick {
        Scale::Quick
    } else {
        Scale::Full
    }
}

/// Runs `srdqn report`.
pub fn run(args: ReportArgs) -> anyhow::Result<ExitCode> {
    let scale = scale(args.quick, args.tiny);
    let repro = Reproduction::gather(&args.experiments, &args.runs, scale)
        .map_err(|e| experiments_hint(e, &args.experiments))?;
    let out = args.out.unwrap_or_else(|| args.runs.join("report"));
    write(&repro, &out)?;
    if let Some(archive) = &args.archive {
        let dirs: Vec<PathBuf> = repro.records.iter().map(|r| r.dir.clone()).collect();
        let archived = srdqn_run::archive::archive_runs(&args.runs, &dirs, archive)?;
        eprintln!(
            "archive: {} complete runs in {}",
            archived.len(),
            archive.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The library's error, and when it is an experiment file that cannot be read, where the
/// command looked for them and how to choose another folder (run outside the repository's
/// root, `experiments/paper` is not there).
pub fn experiments_hint(err: RunError, dir: &Path) -> anyhow::Error {
    if !matches!(&err, RunError::Io { path, .. } if path.starts_with(dir)) {
        return err.into();
    }
    let here = std::env::current_dir()
        .map(|d| format!(" (from {})", d.display()))
        .unwrap_or_default();
    anyhow::anyhow!(
        "{}; the experiment files are read from {}{here}: `--experiments DIR` chooses \
         another folder",
        srdqn_run::error_chain(&err),
        dir.display()
    )
}

/// Draws the figures and writes the report and its CSV files into `out`.
pub fn write(repro: &Reproduction, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out.join("figures"))
        .with_context(|| format!("cannot create {}", out.join("figures").display()))?;
    let panels = repro.panels();
    let figures: Vec<FigureOutcome> = panels.iter().map(|p| draw_panel(p, out)).collect();
    let drawn = figures.iter().filter(|f| f.is_none()).count();
    let files = [
        ("report.md", repro.markdown(&panels, &figures)),
        ("runs.csv", repro.runs_csv()),
        ("final_returns.csv", repro.groups_csv()),
        ("times.csv", repro.times_csv()),
    ];
    for (name, text) in files {
        let path = out.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    let complete = repro
        .records
        .iter()
        .filter(|r| r.status == srdqn_paper::RunStatus::Complete)
        .count();
    eprintln!(
        "report: {} ({complete} of {} planned runs complete; {drawn} of {} figures drawn)",
        out.join("report.md").display(),
        repro.records.len(),
        panels.len()
    );
    Ok(())
}

/// Draws a panel's three charts (training return discounted and undiscounted, smoothed; greedy
/// evaluations) as
/// PNG and SVG; `Some(reason)` when they could not all be drawn.
fn draw_panel(panel: &Panel, out: &Path) -> FigureOutcome {
    let mut notes = Vec::new();
    // One curve per line, even an empty one, so a method keeps its colour across figures.
    let curves: Vec<Curve> = panel
        .lines
        .iter()
        .map(|line| {
            let runs: Vec<Run> = line
                .dirs
                .iter()
                .filter(|d| d.join("evals.csv").is_file())
                .filter_map(|d| match Run::load(d) {
                    Ok(run) => Some(run),
                    Err(e) => {
                        notes.push(format!("{e}"));
                        None
                    }
                })
                .collect();
            // The chart's legend adds the number of runs drawn.
            Curve {
                label: line.label.clone(),
                runs,
            }
        })
        .collect();
    let mut failed = Vec::new();
    for (metric, name, title) in [
        (
            Metric::TrainDiscounted,
            "train",
            "training discounted return",
        ),
        (
            Metric::Train,
            "train_return",
            "training return (undiscounted)",
        ),
        (Metric::Eval, "eval", "greedy evaluation return"),
    ] {
        let series: Vec<_> = curves
            .iter()
            .map(|c| match metric {
                Metric::Eval => metric.series(c, 1),
                _ => metric.series(c, srdqn_plot::DEFAULT_BINS).smoothed(5),
            })
            .collect();
        let mut options = ChartOptions::for_metric(metric);
        options.title = format!("{}: {title}", panel.title);
        for ext in ["png", "svg"] {
            let path = out.join(panel.file(name, ext));
            match draw_chart(&series, &options, metric, &path) {
                Ok(()) => {}
                Err(PlotError::NoData { .. }) => {
                    failed.push(format!("no {title} yet"));
                    break;
                }
                Err(e) => {
                    failed.push(e.to_string());
                    break;
                }
            }
        }
    }
    for n in &notes {
        eprintln!("warning: {n}");
    }
    if failed.is_empty() {
        None
    } else {
        Some(failed.join("; "))
    }
}

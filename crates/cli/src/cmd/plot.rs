//! `srdqn plot`: learning curves of run folders (and SB3 evaluation CSVs) as PNG or SVG.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, ValueEnum};
use srdqn_plot::{Band, ChartOptions, Curve, CurveSpec, Metric, draw_chart};

/// Arguments of `srdqn plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// Output file, `.png` or `.svg`. With `--metric both`, `-eval` and `-train` are put before
    /// the extension.
    #[arg(long, default_value = "curves.png")]
    out: PathBuf,
    /// What to plot against env steps: greedy evaluation return, training episode return
    /// (binned by step), or both (two files).
    #[arg(long, value_enum, default_value_t = MetricArg::Eval)]
    metric: MetricArg,
    /// Chart title (with `--metric both`, the metric is added in parentheses).
    #[arg(long)]
    title: Option<String>,
    /// Band around the mean over runs: ± population std, min to max, or none.
    #[arg(long, value_enum, default_value_t = BandArg::Std)]
    band: BandArg,
    /// Also draw each run as a thin, light line.
    #[arg(long)]
    runs: bool,
    /// Number of step bins for training returns (at least 1).
    #[arg(long, default_value_t = srdqn_plot::DEFAULT_BINS, value_parser = at_least_one)]
    bins: usize,
    /// Chart width in pixels.
    #[arg(long, default_value_t = 900)]
    width: u32,
    /// Chart height in pixels.
    #[arg(long, default_value_t = 540)]
    height: u32,
    /// Curves: `LABEL=PATH[,PATH...]`, each PATH a run folder of `srdqn train` or an SB3
    /// evaluation CSV, or a pattern with `*` in any of its parts (quoted, so that the shell
    /// leaves it alone): `runs/x/srdqn/*/seed*` stands for every run it matches. Arguments
    /// with the same label are one curve.
    #[arg(required = true, value_name = "LABEL=PATH[,PATH...]")]
    curves: Vec<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MetricArg {
    Eval,
    Train,
    /// Training discounted return (the paper's metric).
    TrainDiscounted,
    Both,
    /// Eval, train and train-discounted.
    All,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum BandArg {
    Std,
    Minmax,
    None,
}

/// Runs `srdqn plot`.
pub fn run(args: PlotArgs) -> anyhow::Result<ExitCode> {
    let mut labelled = Vec::new();
    for arg in &args.curves {
        let spec = CurveSpec::parse(arg)?;
        for path in &spec.paths {
            let run = srdqn_plot::Run::load(path)?;
            labelled.push((spec.label.clone(), run));
        }
    }
    let curves = srdqn_plot::group_by_label(labelled);
    let metrics: &[Metric] = match args.metric {
        MetricArg::Eval => &[Metric::Eval],
        MetricArg::Train => &[Metric::Train],
        MetricArg::TrainDiscounted => &[Metric::TrainDiscounted],
        MetricArg::Both => &[Metric::Eval, Metric::Train],
        MetricArg::All => &[Metric::Eval, Metric::Train, Metric::TrainDiscounted],
    };
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    // Through `?`, so a closed pipe (`srdqn plot ... | head`) is not a panic.
    let mut stdout = std::io::stdout().lock();
    for &metric in metrics {
        let out = if metrics.len() > 1 {
            suffixed(&args.out, metric.name())
        } else {
            args.out.clone()
        };
        let mut options = ChartOptions::for_metric(metric);
        options.width = args.width;
        options.height = args.height;
        options.show_runs = args.runs;
        options.band = match args.band {
            BandArg::Std => Band::Std,
            BandArg::Minmax => Band::MinMax,
            BandArg::None => Band::None,
        };
        if let Some(title) = &args.title {
            options.title = if metrics.len() > 1 {
                match metric {
                    Metric::Eval => format!("{title} (greedy evaluation)"),
                    Metric::Train => format!("{title} (training episodes)"),
                    Metric::TrainDiscounted => format!("{title} (training, discounted)"),
                }
            } else {
                title.clone()
            };
        }
        let series: Vec<_> = curves.iter().map(|c| metric.series(c, args.bins)).collect();
        draw_chart(&series, &options, metric, &out)?;
        writeln!(stdout, "wrote {}", out.display())?;
        for (curve, s) in curves.iter().zip(&series) {
            writeln!(stdout, "  {}", summary(curve, s, metric))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `FILE.png` with `-eval` before the extension: `FILE-eval.png`.
fn suffixed(out: &Path, suffix: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match out.extension() {
        Some(ext) => format!("{stem}-{suffix}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{suffix}"),
    };
    out.with_file_name(name)
}

/// One line per curve: the last point every run reached, and the best mean.
fn summary(curve: &Curve, s: &srdqn_plot::Series, metric: Metric) -> String {
    let what = metric.y_label();
    let Some(last) = s.last_complete().or(s.points.last()) else {
        return format!("{}: {} runs, no {what} data", s.label, curve.runs.len());
    };
    let best = s
        .points
        .iter()
        .max_by(|a, b| a.mean.total_cmp(&b.mean))
        .unwrap_or(last);
    format!(
        "{}: {} runs; {what} at step {:.0}: {:.3} ± {:.3} (n={}); best mean {:.3} at step {:.0}",
        s.label,
        curve.runs.len(),
        last.step,
        last.mean,
        last.std,
        last.n,
        best.mean,
        best.step
    )
}

/// `--bins`: a whole number of at least 1.
fn at_least_one(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

//! Learning-curve plots of srdqn runs: "plots, not only numbers".
//!
//! This crate reads the run folders written by `srdqn train` (`evals.csv`, `episodes.csv`) and
//! the evaluation CSVs of `bench/sb3_dqn.py` (`step,mean_return,success_rate`), groups runs
//! (seeds) into labelled curves, reduces each curve to a mean over seeds with a band (mean ± std
//! or min to max) per env step, and draws one chart per metric to a PNG or SVG file. Text is
//! drawn with a bundled font (DejaVu Sans, via plotters' ab_glyph support), so no system font
//! library is needed.
//!
//! It is NOT for training, evaluating agents or reading `config.toml`: it only reads the CSV
//! files that training left behind, and it never changes them (running trainings may still be
//! appending to them; a half-written last line is skipped).
//!
//! Main types:
//! - [`Run`]: one run folder or CSV file, with its [`EvalPoint`]s and [`EpisodePoint`]s.
//! - [`Curve`]: labelled runs; [`group_by_label`] builds curves from labelled runs, and
//!   [`CurveSpec`] parses the command line's `LABEL=PATH[,PATH...]` (with `*` patterns).
//! - [`Series`] of [`BandPoint`]s: a curve reduced to one [`Metric`] by [`eval_series`] (greedy
//!   evaluation return per evaluation step) or [`train_series`] (training return, binned by step).
//! - [`draw_chart`] with [`ChartOptions`] writes the chart atomically; [`PlotError`] names the
//!   file and line of bad input.
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! use srdqn_plot::{ChartOptions, Curve, Metric, draw_chart};
//!
//! # fn main() -> Result<(), srdqn_plot::PlotError> {
//! let dqn = Curve::load("DQN", &[PathBuf::from("runs/srdqn_vs_dqn/dqn-seed0")])?;
//! let series = vec![Metric::Eval.series(&dqn, srdqn_plot::DEFAULT_BINS)];
//! let mut options = ChartOptions::for_metric(Metric::Eval);
//! options.title = "DoorKey-8x8, 2 keys".into();
//! draw_chart(&series, &options, Metric::Eval, Path::new("curves.svg"))?;
//! # Ok(())
//! # }
//! ```

#![forbid(unsafe_code)]

mod chart;
mod curve;
mod error;
mod run;
mod spec;

pub use chart::{Band, ChartOptions, Format, draw_chart};
pub use curve::{
    BandPoint, Curve, DEFAULT_BINS, Metric, Series, eval_series, group_by_label, train_series,
};
pub use error::PlotError;
pub use run::{EpisodePoint, EvalPoint, Run, parse_episodes, parse_evals};
pub use spec::CurveSpec;

//! Curves (runs grouped by label) and their statistics over seeds.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::{PlotError, Run};

/// Default number of step bins for training-episode returns.
pub const DEFAULT_BINS: usize = 100;

/// A labelled group of runs, usually one run per seed of one method.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The label shown in the legend.
    pub label: String,
    /// The runs, in the order given.
    pub runs: Vec<Run>,
}

impl Curve {
    /// Reads every path with [`Run::load`] into one curve.
    pub fn load(label: &str, paths: &[PathBuf]) -> Result<Curve, PlotError> {
        let runs = paths
            .iter()
            .map(|p| Run::load(p))
            .collect::<Result<_, _>>()?;
        Ok(Curve {
            label: label.to_string(),
            runs,
        })
    }
}

/// Groups labelled runs into curves: one curve per distinct label, in order of first appearance,
/// its runs in the order given.
pub fn group_by_label(runs: impl IntoIterator<Item = (String, Run)>) -> Vec<Curve> {
    let mut curves: Vec<Curve> = Vec::new();
    for (label, run) in runs {
        match curves.iter_mut().find(|c| c.label == label) {
            Some(curve) => curve.runs.push(run),
            None => curves.push(Curve {
                label,
                runs: vec![run],
            }),
        }
    }
    curves
}

/// What a chart shows against env steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Greedy evaluation mean return (`evals.csv`, SB3 evaluation CSVs).
    Eval,
    /// Training episode return (`episodes.csv`), mean per step bin.
    Train,
    /// Training episode discounted return (`episodes.csv`, the run's γ), mean per step bin:
    /// the paper's metric.
    TrainDiscounted,
}

impl Metric {
    /// Short name: "eval" or "train".
    pub fn name(self) -> &'static str {
        match self {
            Metric::Eval => "eval",
            Metric::Train => "train",
            Metric::TrainDiscounted => "train-discounted",
        }
    }

    /// The y-axis label: "greedy return" or "training return".
    pub fn y_label(self) -> &'static str {
        match self {
            Metric::Eval => "greedy return",
            Metric::Train => "training return",
            Metric::TrainDiscounted => "training discounted return",
        }
    }

    /// The series of a curve for this metric ([`eval_series`] or [`train_series`]).
    pub fn series(self, curve: &Curve, bins: usize) -> Series {
        match self {
            Metric::Eval => eval_series(curve),
            Metric::Train => train_series(curve, bins),
            Metric::TrainDiscounted => binned_series(curve, bins, |e| e.discounted_return),
        }
    }
}

/// Statistics over the runs of a curve at one x position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandPoint {
    /// Env steps (for training bins: the centre of the bin).
    pub step: f64,
    /// Mean over the runs that have a value here.
    pub mean: f64,
    /// Population standard deviation over those runs (0 for one run), as numpy's default and
    /// Python's `statistics.pstdev`.
    pub std: f64,
    /// Smallest value over those runs.
    pub min: f64,
    /// Largest value over those runs.
    pub max: f64,
    /// How many runs have a value here.
    pub n: usize,
}

impl BandPoint {
    /// The statistics of `values`; `None` when there are none.
    pub fn of(step: f64, values: &[f64]) -> Option<BandPoint> {
        if values.is_empty() {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        Some(BandPoint {
            step,
            mean,
            std: var.sqrt(),
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            n,
        })
    }
}

/// A curve reduced to one metric: mean and spread over its runs, by increasing step.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The curve's label.
    pub label: String,
    /// Number of runs in the curve (some may have no data for this metric).
    pub runs: usize,
    /// Points by increasing step; only steps where at least one run has a value.
    pub points: Vec<BandPoint>,
    /// Each run's own (step, value) points by increasing step, in the curve's run order (empty
    /// for a run without data for this metric).
    pub per_run: Vec<Vec<(f64, f64)>>,
}

impl Series {
    /// The last point that every run of the curve contributes to, if any.
    pub fn last_complete(&self) -> Option<&BandPoint> {
        self.points.iter().rev().find(|p| p.n == self.runs)
    }

    /// The series with each run's curve smoothed by a centred moving average over `window`
    /// of its own points (fewer at its ends, where the window is cut), and the statistics
    /// over runs recomputed from the smoothed curves at each step. A window of 0 or 1 leaves
    /// the values as they are.
    pub fn smoothed(&self, window: usize) -> Series {
        let half = window.max(1) / 2;
        let even = window.max(1).is_multiple_of(2);
        let per_run: Vec<Vec<(f64, f64)>> = self
            .per_run
            .iter()
            .map(|own| {
                (0..own.len())
                    .map(|i| {
                        // An even window takes one point more before than after.
                        let lo = i.saturating_sub(half);
                        let hi = (i + half + 1 - usize::from(even && half > 0)).min(own.len());
                        let slice = &own[lo..hi];
                        let mean = slice.iter().map(|p| p.1).sum::<f64>() / slice.len() as f64;
                        (own[i].0, mean)
                    })
                    .collect()
            })
            .collect();
        let mut by_step: BTreeMap<u64, (f64, Vec<f64>)> = BTreeMap::new();
        for own in &per_run {
            for &(step, v) in own {
                by_step
                    .entry(step.to_bits())
                    .or_insert_with(|| (step, Vec::new()))
                    .1
                    .push(v);
            }
        }
        Series {
            label: self.label.clone(),
            runs: self.runs,
            // Steps are never negative, so their bit patterns sort as the numbers do.
            points: by_step
                .into_values()
                .filter_map(|(step, vs)| BandPoint::of(step, &vs))
                .collect(),
            per_run,
        }
    }
}

/// Greedy evaluation mean return against env step: at each evaluation step, mean, std, min and
/// max over the runs evaluated at that step. A run that lists a step twice counts once, with its
/// last value.
pub fn eval_series(curve: &Curve) -> Series {
    let mut by_step: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    let mut per_run = Vec::with_capacity(curve.runs.len());
    for run in &curve.runs {
        let mut own: BTreeMap<u64, f64> = BTreeMap::new();
        for e in &run.evals {
            own.insert(e.step, e.mean_return);
        }
        per_run.push(own.iter().map(|(&s, &v)| (s as f64, v)).collect());
        for (step, v) in own {
            by_step.entry(step).or_default().push(v);
        }
    }
    Series {
        label: curve.label.clone(),
        runs: curve.runs.len(),
        points: by_step
            .into_iter()
            .filter_map(|(step, vs)| BandPoint::of(step as f64, &vs))
            .collect(),
        per_run,
    }
}

/// Training episode return against env step, smoothed: the steps `1..=S` (S the largest episode
/// end step of any run of the curve) are cut into `bins` equal bins; each run's episodes are
/// averaged per bin (by the step at which they ended), and then each bin's per-run means are
/// averaged over the runs that have episodes in it. Points sit at bin centres. Runs without
/// episodes (SB3 CSVs) contribute nothing; `bins` of 0 is taken as 1.
pub fn train_series(curve: &Curve, bins: usize) -> Series {
    binned_series(curve, bins, |e| Some(e.episode_return))
}

/// As [`train_series`] for any per-episode value (episodes without one are skipped).
pub fn binned_series(
    curve: &Curve,
    bins: usize,
    value: impl Fn(&crate::run::EpisodePoint) -> Option<f64>,
) -> Series {
    let bins = bins.max(1);
    let max_step = curve
        .runs
        .iter()
        .flat_map(|r| r.episodes.iter().map(|e| e.step))
        .max()
        .unwrap_or(0);
    let mut points = Vec::new();
    let mut per_run = vec![Vec::new(); curve.runs.len()];
    if max_step > 0 {
        let bin_of = |step: u64| -> usize {
            let s = step.max(1) - 1;
            ((s as u128 * bins as u128) / max_step as u128) as usize
        };
        let mut per_bin: Vec<Vec<f64>> = vec![Vec::new(); bins];
        // Weighted: a row of an archived run's condensed table stands for several episodes.
        let mut sums = vec![(0.0f64, 0.0f64); bins];
        let width = max_step as f64 / bins as f64;
        for (run, own) in curve.runs.iter().zip(&mut per_run) {
            sums.fill((0.0, 0.0));
            for e in &run.episodes {
                let Some(v) = value(e) else { continue };
                let b = bin_of(e.step);
                sums[b].0 += v * e.weight;
                sums[b].1 += e.weight;
            }
            for (b, &(sum, count)) in sums.iter().enumerate() {
                if count > 0.0 {
                    per_bin[b].push(sum / count);
                    own.push(((b as f64 + 0.5) * width, sum / count));
                }
            }
        }
        points = per_bin
            .iter()
            .enumerate()
            .filter_map(|(b, vs)| BandPoint::of((b as f64 + 0.5) * width, vs))
            .collect();
    }
    Series {
        label: curve.label.clone(),
        runs: curve.runs.len(),
        points,
        per_run,
    }
}

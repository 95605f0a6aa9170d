//! Summaries of run folders: the learning curve by tenth of the run, the greedy
//! evaluations, throughput and advisor time, per run and per group of runs (seeds).
//!
//! Read through the run-folder format ([`crate::folder`]): columns by name.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::RunError;
use crate::folder::{CsvTable, EPISODES_FILE, EVALS_FILE, SUMMARY_FILE};

/// One tenth of a run: mean discounted return and mean return of its training episodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tenth {
    /// Episodes that ended in this tenth.
    pub episodes: usize,
    /// Mean discounted return (the paper's metric).
    pub discounted: f64,
    /// Mean return.
    pub ret: f64,
}

/// What one run folder says.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The folder.
    pub dir: PathBuf,
    /// Env steps of the run (from `summary.json`, or the last episode of a running one).
    pub steps: u64,
    /// Whether `summary.json` exists.
    pub complete: bool,
    /// The ten tenths of `steps`; `None` where no episode ended.
    pub tenths: [Option<Tenth>; 10],
    /// Greedy evaluations: step, mean return, success rate.
    pub evals: Vec<(u64, f64, f64)>,
    /// Training throughput, from `summary.json`.
    pub steps_per_second: Option<f64>,
    /// Seconds of training, from `summary.json`.
    pub seconds: Option<f64>,
    /// Advisor time over training time (sum of `advisor_ms` / `seconds`).
    pub advisor_share: Option<f64>,
    /// Training episodes ended.
    pub episodes: usize,
}

impl RunReport {
    /// Reads the run folder `dir`.
    pub fn read(dir: &Path) -> Result<RunReport, RunError> {
        let episodes = CsvTable::read(&dir.join(EPISODES_FILE))?;
        let steps_col = episodes.numbers("step")?;
        let ret = episodes.numbers("return")?;
        let disc = episodes.numbers("discounted_return")?;
        let advisor_ms = episodes.numbers("advisor_ms").unwrap_or_default();
        // An archived run's condensed table: each row holds the means of `episodes` episodes
        // (and the sum of their advisor time); a run folder's own table has one per row.
        let weight = episodes
            .numbers(crate::archive::WEIGHT_COLUMN)
            .unwrap_or_else(|_| vec![1.0; steps_col.len()]);
        let summary: Option<serde_json::Value> = std::fs::read(dir.join(SUMMARY_FILE))
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok());
        let field = |k: &str| summary.as_ref().and_then(|s| s[k].as_f64());
        let steps = field("steps")
            .map(|s| s as u64)
            .unwrap_or_else(|| steps_col.last().copied().unwrap_or(0.0) as u64);
        let mut tenths = [None; 10];
        let total = steps.max(1);
        for (k, tenth) in tenths.iter_mut().enumerate() {
            let (lo, hi) = (total * k as u64 / 10, total * (k as u64 + 1) / 10);
            let picked: Vec<usize> = (0..steps_col.len())
                .filter(|&i| steps_col[i] as u64 > lo && steps_col[i] as u64 <= hi)
                .collect();
            if !picked.is_empty() {
                let n: f64 = picked.iter().map(|&i| weight[i]).sum();
                *tenth = Some(Tenth {
                    episodes: n.round() as usize,
                    discounted: picked.iter().map(|&i| weight[i] * disc[i]).sum::<f64>() / n,
                    ret: picked.iter().map(|&i| weight[i] * ret[i]).sum::<f64>() / n,
                });
            }
        }
        let evals_table = CsvTable::read(&dir.join(EVALS_FILE))?;
        let es = evals_table.numbers("step")?;
        let em = evals_table.numbers("mean_return")?;
        let esr = evals_table.numbers("success_rate")?;
        let evals = (0..es.len())
            .map(|i| (es[i] as u64, em[i], esr[i]))
            .collect();
        let seconds = field("seconds");
        let advisor_total: f64 = advisor_ms.iter().filter(|v| v.is_finite()).sum();
        Ok(RunReport {
            dir: dir.to_path_buf(),
            steps,
            complete: summary.is_some(),
            tenths,
            evals,
            steps_per_second: field("steps_per_second"),
            seconds,
            advisor_share: seconds.map(|s| advisor_total / 1000.0 / s.max(1e-9)),
            episodes: weight.iter().sum::<f64>().round() as usize,
        })
    }

    /// The last greedy evaluation's mean return.
    pub fn final_eval(&self) -> Option<f64> {
        self.evals.last().map(|e| e.1)
    }

    /// The run as `srdqn train` prints it at the end: the training return per tenth of the
    /// run, then the greedy evaluations.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let total = self.steps.max(1);
        s.push_str("training return by tenth of the run (mean over its episodes):\n");
        for (k, t) in self.tenths.iter().enumerate() {
            let (lo, hi) = (total * k as u64 / 10, total * (k as u64 + 1) / 10);
            let (n, mean) = match t {
                Some(t) => (t.episodes, format!("{:.3}", t.ret)),
                None => (0, "-".into()),
            };
            let _ = writeln!(s, "  steps {lo:>9}-{hi:<9} {n:>6} episodes  return {mean}");
        }
        if !self.evals.is_empty() {
            s.push_str("greedy evaluations (step: mean return, success rate):\n");
            for (step, mean, success) in &self.evals {
                let _ = writeln!(s, "  {step:>9}: {mean:.3}  {:.0}%", 100.0 * success);
            }
        }
        s
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// Groups of runs (label, runs) compared side by side: per tenth of the run the mean over
/// seeds of the training episodes' discounted return and return; the greedy evaluations
/// (mean ± std over seeds) at the steps every run has; per group the final greedy return per
/// seed, the median throughput and the advisor's share of the run time.
pub fn compare(groups: &[(String, Vec<RunReport>)]) -> String {
    let mut s = String::new();
    let width = groups
        .iter()
        .map(|(l, _)| l.len())
        .max()
        .unwrap_or(0)
        .max(17);
    let _ = writeln!(
        s,
        "training episodes: mean discounted return / return per tenth of the run (mean over seeds)"
    );
    let _ = write!(s, "{:>5}", "tenth");
    for (label, runs) in groups {
        let _ = write!(s, "  {:>width$}", format!("{label} ({})", runs.len()));
    }
    s.push('\n');
    for k in 0..10 {
        let _ = write!(s, "{:>5}", k + 1);
        for (_, runs) in groups {
            let d: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.tenths[k].map(|t| t.discounted))
                .collect();
            let u: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.tenths[k].map(|t| t.ret))
                .collect();
            let cell = if d.is_empty() {
                "-".to_string()
            } else {
                format!("{:.3} / {:.3}", mean(&d), mean(&u))
            };
            let _ = write!(s, "  {cell:>width$}");
        }
        s.push('\n');
    }
    // Evaluation steps that every run of every group has.
    let mut common: Option<Vec<u64>> = None;
    for (_, runs) in groups {
        for r in runs {
            let steps: Vec<u64> = r.evals.iter().map(|e| e.0).collect();
            common = Some(match common {
                None => steps,
                Some(c) => c.into_iter().filter(|x| steps.contains(x)).collect(),
            });
        }
    }
    let common = common.unwrap_or_default();
    if !common.is_empty() {
        let _ = writeln!(s, "greedy mean return (mean ± std over seeds)");
        let _ = write!(s, "{:>9}", "step");
        for (label, _) in groups {
            let _ = write!(s, "  {label:>width$}");
        }
        s.push('\n');
        for step in &common {
            let _ = write!(s, "{step:>9}");
            for (_, runs) in groups {
                let v: Vec<f64> = runs
                    .iter()
                    .filter_map(|r| r.evals.iter().find(|e| e.0 == *step).map(|e| e.1))
                    .collect();
                let _ = write!(
                    s,
                    "  {:>width$}",
                    format!("{:.3} ± {:.3}", mean(&v), std(&v))
                );
            }
            s.push('\n');
        }
    }
    for (label, runs) in groups {
        let finals: Vec<f64> = runs.iter().filter_map(RunReport::final_eval).collect();
        let sps: Vec<f64> = runs.iter().filter_map(|r| r.steps_per_second).collect();
        let adv: Vec<f64> = runs.iter().filter_map(|r| r.advisor_share).collect();
        let done = runs.iter().filter(|r| r.complete).count();
        // The advisor's share only where an advisor ran.
        let advisor = if adv.iter().any(|&a| a > 0.0) {
            format!("; advisor {:.2}% of run time", 100.0 * mean(&adv))
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "{label}: {done}/{} runs complete; final greedy return per run {}; mean {:.3}; \
             median throughput {:.0} steps/s{advisor}",
            runs.len(),
            finals
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            mean(&finals),
            median(&sps),
        );
    }
    s
}

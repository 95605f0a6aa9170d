//! Sweeps: an experiment file expanded to a grid of runs, run on N threads, sharded over a
//! cluster, resumable after any kill.
//!
//! ```toml
//! # experiments/example.toml
//! base = "../configs/doorkey5_dqn.toml"   # the base run config, relative to this file
//! out = "runs/example"                    # where the runs go (relative to the current folder);
//!                                         # default runs/<experiment file name>
//! seeds = 3                               # seeds 0, 1, 2; or a list: seeds = [0, 4]
//!
//! [set]                                   # overrides for every run (dotted config keys)
//! "budget.total_timesteps" = 20000
//!
//! [variants.dqn]                          # named methods, each a set of overrides
//! [variants.srdqn]
//! "advisor.mode" = "both"
//!
//! [axes]                                  # any config key → the values to try
//! "agent.gamma" = [0.95, 0.99]
//!
//! [axes."reward_machine.file"]            # or named values: the names label the folders
//! plain = "../machines/doorkey/key_door_goal.txt"
//! r0.1 = "rm_rewards/doorkey_key_door_goal_r0.1.txt"
//!
//! [axes.setting]                          # or named settings of several keys each: the axis
//! 8x8_1key = { "env.keys" = 1, "budget.total_timesteps" = 3000000 }   # name is then a label
//! 8x8_2keys = { "env.keys" = 2, "budget.total_timesteps" = 5000000 }
//! ```
//!
//! The runs are the cross product variants × axis values × seeds, in that order (variants and
//! axes sorted by name, values and seeds as written). A run's id and folder are
//! `OUT/<variant>/<key=value,...>/seed<N>/` (`OUT/<variant>/seed<N>/` without axes; a named
//! value appears as its name, and named values go in name order), so the
//! same file always gives the same folders. [`shard`] `I/N` takes every N-th run from the
//! I-th: shards are disjoint, together complete, and — each run being a pure function of its
//! config and seed — shards run apart and gathered give the folders of one sweep.
//!
//! [`execute`] runs them on `jobs` threads (one run per thread; runs share nothing). Each run
//! goes through [`crate::train`] with [`Start::Auto`]: a complete run is skipped, a
//! checkpointed one resumed (also after the sweep was killed with SIGKILL), any other started
//! afresh; each folder's lock keeps two sweeps from writing the same run. A failing run writes
//! its error to its `run.log` and the others go on.
//!
//! Rule paths in overrides are relative to the experiment file's folder; paths in the base
//! config to the base config's folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use serde::Deserialize;
use srdqn_dqn::Summary;

use crate::config::{RunConfig, set_key};
use crate::runner::{Progress, Start, TrainOptions, Trained};
use crate::{ConfigIssue, RunError};

/// An experiment file, read.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The file.
    pub path: PathBuf,
    /// The base run config.
    pub base: PathBuf,
    /// Where the runs go.
    pub out: PathBuf,
    /// Seeds of every setting.
    pub seeds: Vec<u64>,
    /// Overrides for every run.
    pub set: Vec<(String, toml::Value)>,
    /// Named variants (methods), each a list of overrides; sorted by name.
    pub variants: Vec<(String, Vec<(String, toml::Value)>)>,
    /// Variants with a base config of their own (`base = "…"` in the variant's table),
    /// instead of [`Experiment::base`]: an experiment across environments.
    pub variant_bases: Vec<(String, PathBuf)>,
    /// Refuse every run whose rules cannot act as written (see
    /// [`crate::TrainOptions::strict`]).
    pub strict: bool,
    /// Axes: a config key and its values, each with the label its folders carry; sorted by
    /// key.
    pub axes: Vec<(String, Vec<(String, toml::Value)>)>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    base: PathBuf,
    out: Option<PathBuf>,
    seeds: Seeds,
    #[serde(default)]
    strict: bool,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    variants: toml::Table,
    #[serde(default)]
    axes: toml::Table,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Seeds {
    Count(u64),
    List(Vec<u64>),
}

/// Flattens nested tables into dotted keys (`advisor.mode = "x"` and `"advisor.mode" = "x"`
/// mean the same), in key order.
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out),
            other => out.push((key, other.clone())),
        }
    }
}

impl Experiment {
    /// Reads an experiment file.
    pub fn load(path: &Path) -> Result<Experiment, RunError> {
        let text = crate::read_text(path)?;
        let name = path.display().to_string();
        let file: ExperimentFile =
            toml::from_str(&text).map_err(|e| ConfigIssue::from_toml(&e, &name, Some(&text)))?;
        let here = path.parent().unwrap_or(Path::new("."));
        let seeds = match file.seeds {
            Seeds::Count(0) => {
                return Err(no_seeds(&name));
            }
            Seeds::Count(n) => (0..n).collect(),
            Seeds::List(list) if list.is_empty() => {
                return Err(no_seeds(&name));
            }
            Seeds::List(list) => list,
        };
        let mut set = Vec::new();
        flatten("", &file.set, &mut set);
        let mut variants = Vec::new();
        let mut variant_bases = Vec::new();
        for (variant, overrides) in &file.variants {
            check_name(&name, "variants", variant)?;
            let toml::Value::Table(t) = overrides else {
                return Err(ConfigIssue::at_key(
                    format!("variants.{variant}"),
                    "expected a table of config overrides",
                )
                .in_source(&name)
                .into());
            };
            let mut t = t.clone();
            match t.remove("base") {
                None => {}
                Some(toml::Value::String(base)) => {
                    variant_bases.push((variant.clone(), here.join(base)));
                }
                Some(other) => {
                    return Err(ConfigIssue::at_key(
                        format!("variants.{variant}.base"),
                        format!("{other} is not a config file's path"),
                    )
                    .in_source(&name)
                    .into());
                }
            }
            let mut list = Vec::new();
            flatten("", &t, &mut list);
            variants.push((variant.clone(), list));
        }
        if variants.is_empty() {
            variants.push(("run".to_string(), Vec::new()));
        }
        let mut axes = Vec::new();
        for (key, values) in &file.axes {
            let labelled: Vec<(String, toml::Value)> = match values {
                toml::Value::Array(values) => values
                    .iter()
                    .map(|v| (folder_value(v), v.clone()))
                    .collect(),
                toml::Value::Table(named) => {
                    for label in named.keys() {
                        check_name(&name, &format!("axes.\"{key}\""), label)?;
                    }
                    named.iter().map(|(l, v)| (l.clone(), v.clone())).collect()
                }
                _ => {
                    return Err(ConfigIssue::at_key(
                        format!("axes.\"{key}\""),
                        "expected a list of values or a table of named values",
                    )
                    .in_source(&name)
                    .into());
                }
            };
            if labelled.is_empty() {
                return Err(ConfigIssue::at_key(format!("axes.\"{key}\""), "no values")
                    .in_source(&name)
                    .into());
            }
            axes.push((key.clone(), labelled));
        }
        let stem = path
            .file_stem()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        Ok(Experiment {
            path: path.to_path_buf(),
            base: here.join(&file.base),
            out: file.out.unwrap_or_else(|| PathBuf::from("runs").join(stem)),
            seeds,
            set,
            variants,
            variant_bases,
            axes,
            strict: file.strict,
        })
    }
}

fn check_name(file: &str, what: &str, name: &str) -> Result<(), RunError> {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        && !name.starts_with('.');
    if ok {
        Ok(())
    } else {
        Err(ConfigIssue::at_key(
            format!("{what}.{name}"),
            "a name of letters, digits, `-`, `_` and `.` (it names a folder)",
        )
        .in_source(file)
        .into())
    }
}

fn no_seeds(file: &str) -> RunError {
    ConfigIssue::at_key("seeds", "at least one seed")
        .in_source(file)
        .into()
}

/// One run of a sweep.
#[derive(Clone, Debug)]
pub struct PlannedRun {
    /// `<variant>/<key=value,...>/seed<N>`.
    pub id: String,
    /// Its folder.
    pub dir: PathBuf,
    /// Its configuration, resolved.
    pub config: RunConfig,
    /// Refused when its rules cannot act as written ([`crate::TrainOptions::strict`]).
    pub strict: bool,
}

/// A value as it appears in a folder name: strings bare, `/` replaced.
fn folder_value(v: &toml::Value) -> String {
    let s = match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    s.replace(['/', '\\'], "_")
}

/// Every run of the experiment, in order, each with its checked configuration.
pub fn plan(exp: &Experiment, out: &Path) -> Result<Vec<PlannedRun>, RunError> {
    // The experiment's base, and each variant's own, read once.
    let read_base = |path: &Path| -> Result<toml::Table, RunError> {
        let text = std::fs::read_to_string(path).map_err(|source| RunError::Io {
            path: path.to_path_buf(),
            action: "cannot read the base config",
            source,
        })?;
        toml::from_str(&text).map_err(|e| {
            ConfigIssue::from_toml(&e, &path.display().to_string(), Some(&text)).into()
        })
    };
    let base_table = read_base(&exp.base)?;
    let mut variant_bases = std::collections::BTreeMap::new();
    for (variant, path) in &exp.variant_bases {
        variant_bases.insert(variant.as_str(), (read_base(path)?, path.as_path()));
    }
    let here = exp.path.parent().unwrap_or(Path::new("."));
    let here = std::fs::canonicalize(here).unwrap_or_else(|_| here.to_path_buf());
    // Every combination of axis values, the first axis slowest.
    let mut combos: Vec<Vec<usize>> = vec![Vec::new()];
    for (_, values) in &exp.axes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                (0..values.len()).map(move |i| {
                    let mut c = c.clone();
                    c.push(i);
                    c
                })
            })
            .collect();
    }
    let exp_name = exp.path.display().to_string();
    let mut runs = Vec::new();
    for (variant, overrides) in &exp.variants {
        let (variant_base, base_path) = variant_bases
            .get(variant.as_str())
            .map_or((&base_table, exp.base.as_path()), |(t, p)| (t, *p));
        let base_dir = base_path.parent().unwrap_or(Path::new("."));
        for combo in &combos {
            let axis_values: Vec<(&str, &toml::Value)> = exp
                .axes
                .iter()
                .zip(combo)
                .map(|((k, vs), &i)| (k.as_str(), &vs[i].1))
                .collect();
            let setting = exp
                .axes
                .iter()
                .zip(combo)
                .map(|((k, vs), &i)| format!("{k}={}", vs[i].0))
                .collect::<Vec<_>>()
                .join(",");
            for &seed in &exp.seeds {
                let mut id = variant.clone();
                if !setting.is_empty() {
                    id = format!("{id}/{setting}");
                }
                id = format!("{id}/seed{seed}");
                let mut table = variant_base.clone();
                let all = exp
                    .set
                    .iter()
                    .map(|(k, v)| (k.as_str(), v))
                    .chain(overrides.iter().map(|(k, v)| (k.as_str(), v)))
                    .chain(axis_values.iter().copied());
                let mut pairs: Vec<(String, toml::Value)> = Vec::new();
                for (key, value) in all {
                    match value {
                        // A named setting: several overrides under one label.
                        toml::Value::Table(t) => flatten("", t, &mut pairs),
                        other => pairs.push((key.to_string(), other.clone())),
                    }
                }
                for (key, value) in pairs {
                    set_key(&mut table, &key, value, &here).map_err(|e| {
                        ConfigIssue::at_key(&key, e).in_source(format!("{exp_name}: run {id}"))
                    })?;
                }
                table.insert("seed".into(), toml::Value::Integer(seed as i64));
                table.remove("out");
                let context = format!("{exp_name}: run {id}");
                let mut config = RunConfig::from_table(table, &context)?;
                config.validate().map_err(|e| e.in_source(&context))?;
                config.resolve_paths(base_dir)?;
                runs.push(PlannedRun {
                    dir: out.join(&id),
                    id,
                    config,
                    strict: exp.strict,
                });
            }
        }
    }
    Ok(runs)
}

/// The share `index/count` of `runs`: every `count`-th run from the `index`-th.
pub fn shard(runs: Vec<PlannedRun>, index: usize, count: usize) -> Vec<PlannedRun> {
    runs.into_iter()
        .enumerate()
        .filter(|(i, _)| count > 0 && i % count == index)
        .map(|(_, r)| r)
        .collect()
}

/// Parses `I/N` (0 ≤ I < N).
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let parsed = text.split_once('/').and_then(|(i, n)| {
        Some((
            i.trim().parse::<usize>().ok()?,
            n.trim().parse::<usize>().ok()?,
        ))
    });
    match parsed {
        Some((i, n)) if n > 0 && i < n => Ok((i, n)),
        _ => Err(format!(
            "`{text}` is not I/N with 0 ≤ I < N (for example 0/4)"
        )),
    }
}

/// How one run of a sweep ended.
#[derive(Clone, Debug)]
pub enum RunOutcome {
    /// Trained to the end in this sweep.
    Trained(Summary),
    /// Already complete: left as it was.
    Skipped,
    /// Stopped as asked, with a checkpoint.
    Interrupted,
    /// Failed; the message is also in the run's `run.log`.
    Failed(String),
}

/// Receives a sweep's events, from its worker threads.
pub trait SweepObserver: Sync {
    /// Run `index` of the plan starts on a worker.
    fn started(&self, _index: usize, _run: &PlannedRun) {}
    /// `n` more env steps were done (over all runs).
    fn steps(&self, _n: u64) {}
    /// A resumed run had already done `n` env steps before this sweep.
    fn resumed(&self, _n: u64) {}
    /// Run `index` ended.
    fn ended(&self, _index: usize, _run: &PlannedRun, _outcome: &RunOutcome) {}
}

struct Counter<'a> {
    observer: &'a dyn SweepObserver,
    last: u64,
}

impl Progress for Counter<'_> {
    fn start(&mut self, _total: u64, done: u64, episodes: bool) {
        self.last = if episodes { 0 } else { done };
        if !episodes && done > 0 {
            self.observer.resumed(done);
        }
    }
    fn update(&mut self, step: u64, _episodes: u64, _recent: Option<f64>) {
        if step > self.last {
            self.observer.steps(step - self.last);
            self.last = step;
        }
    }
}

/// Runs `runs` on `jobs` threads; returns each run's outcome, in plan order. `stop` makes
/// every running run checkpoint at its next episode end and no new run start.
pub fn execute(
    runs: &[PlannedRun],
    jobs: usize,
    stop: &AtomicBool,
    observer: &dyn SweepObserver,
) -> Vec<RunOutcome> {
    let next = AtomicUsize::new(0);
    let outcomes: Vec<std::sync::Mutex<Option<RunOutcome>>> =
        runs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(runs.len().max(1)) {
            scope.spawn(|| {
                loop {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(run) = runs.get(i) else { break };
                    observer.started(i, run);
                    let outcome = run_one(run, stop, observer);
                    observer.ended(i, run, &outcome);
                    *outcomes[i].lock().expect("no panic holds it") = Some(outcome);
                }
            });
        }
    });
    outcomes
        .into_iter()
        .map(|m| {
            m.into_inner()
                .expect("no panic holds it")
                .unwrap_or(RunOutcome::Interrupted)
        })
        .collect()
}

fn run_one(run: &PlannedRun, stop: &AtomicBool, observer: &dyn SweepObserver) -> RunOutcome {
    let options = TrainOptions {
        start: Start::Auto,
        stop: Some(stop),
        stop_after_checkpoint: None,
        strict: run.strict,
    };
    let mut counter = Counter { observer, last: 0 };
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        crate::train(&run.config, &run.dir, options, &mut counter)
    }));
    let outcome = match result {
        Ok(Ok(Trained::Finished(summary))) => RunOutcome::Trained(summary),
        Ok(Ok(Trained::AlreadyComplete)) => RunOutcome::Skipped,
        Ok(Err(RunError::Interrupted { .. })) => RunOutcome::Interrupted,
        Ok(Err(e)) => RunOutcome::Failed(crate::error_chain(&e)),
        Err(panic) => RunOutcome::Failed(format!(
            "panicked: {}",
            panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)")
        )),
    };
    if let RunOutcome::Failed(message) = &outcome {
        // The folder's own log names the error next to the run's files (best effort: the
        // failure may be that the folder cannot be written).
        let _ = crate::folder::append_log(&run.dir, &format!("error: {message}"));
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_arguments_are_checked() {
        assert_eq!(parse_shard("1/4"), Ok((1, 4)));
        for bad in ["4/4", "1", "a/2", "0/0", "-1/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}

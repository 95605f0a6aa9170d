//! Per-step traces and the examples made from them.
//!
//! A trace file is JSON Lines, one step a line:
//!
//! ```text
//! {"episode": 0, "step": 3, "facts": ["key(key_red)", "front(key_red)", "notcarrying"],
//!  "action": "pickup", "reward": 0.0, "return": 0.82}
//! ```
//!
//! `facts` are the ground atoms of the state the action was taken in (through the domain's
//! feature map), `action` the action's name, `reward` the step's reward and `return` the
//! episode's (undiscounted) return, the same on each of its lines. Episodes are told apart by
//! file and `episode`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// A trace file that cannot be read, with where.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line is not a step.
    #[error("{path}:{line}: {message}")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Nothing to learn from.
    #[error("{0}")]
    Empty(String),
}

/// One step of a trace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// The episode (within its file).
    pub episode: u64,
    /// The step within the episode (from 0).
    pub step: u64,
    /// The facts of the state the action was taken in.
    pub facts: Vec<String>,
    /// The action's name.
    pub action: String,
    /// The step's reward.
    #[serde(default)]
    pub reward: f64,
    /// The episode's return.
    #[serde(rename = "return")]
    pub ret: f64,
    /// The file it came from (index into the files read), set when read.
    #[serde(skip)]
    pub file: usize,
}

/// An argument of a ground atom.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Arg {
    /// An integer.
    Int(i32),
    /// A constant.
    Const(String),
}

impl std::fmt::Display for Arg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Arg::Int(v) => write!(f, "{v}"),
            Arg::Const(c) => f.write_str(c),
        }
    }
}

/// A ground atom of a state.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Atom {
    /// The predicate.
    pub pred: String,
    /// The arguments.
    pub args: Vec<Arg>,
}

/// `p(a,1)` as an atom, or why not.
pub fn parse_atom(text: &str) -> Result<Atom, String> {
    let text = text.trim().trim_end_matches('.').trim();
    let (pred, args) = match text.split_once('(') {
        None => (text, None),
        Some((p, rest)) => (
            p.trim(),
            Some(
                rest.strip_suffix(')')
                    .ok_or_else(|| format!("fact {text:?} does not parse as p(a,1)"))?,
            ),
        ),
    };
    let constant = |s: &str| {
        let rest = s.trim_start_matches('_');
        let mut chars = rest.chars();
        matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '\'')
    };
    if !constant(pred) {
        return Err(format!("fact {text:?}: {pred:?} is not a predicate name"));
    }
    let mut out = Vec::new();
    if let Some(args) = args {
        for a in args.split(',') {
            let a = a.trim();
            if let Ok(v) = a.parse::<i32>() {
                out.push(Arg::Int(v));
            } else if constant(a) {
                out.push(Arg::Const(a.to_string()));
            } else {
                return Err(format!(
                    "fact {text:?}: argument {a:?} is neither a constant nor an integer"
                ));
            }
        }
    }
    Ok(Atom {
        pred: pred.to_string(),
        args: out,
    })
}

/// Reads trace files.
pub fn read(paths: &[PathBuf]) -> Result<Vec<Step>, TraceError> {
    let mut steps = Vec::new();
    for (file, path) in paths.iter().enumerate() {
        let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
            path: path.clone(),
            source,
        })?;
        steps.extend(parse(&text, path, file)?);
    }
    if steps.is_empty() {
        return Err(TraceError::Empty("the traces hold no step".into()));
    }
    Ok(steps)
}

/// The steps of one trace file's text (`path` names it in errors; `file` is its index).
pub fn parse(text: &str, path: &Path, file: usize) -> Result<Vec<Step>, TraceError> {
    let mut steps = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let at = |message: String| TraceError::Line {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let mut step: Step = serde_json::from_str(line).map_err(|e| at(e.to_string()))?;
        for fact in &step.facts {
            parse_atom(fact).map_err(at)?;
        }
        if !step.ret.is_finite() || !step.reward.is_finite() {
            return Err(at("`reward` and `return` must be finite".into()));
        }
        step.file = file;
        steps.push(step);
    }
    Ok(steps)
}

/// The distinct states of the examples, each with how often each action was taken there.
#[derive(Clone, Debug)]
pub struct Examples {
    /// The action names (`do(name)`), in id order.
    pub actions: Vec<String>,
    /// The states.
    pub states: Vec<Example>,
}

/// One distinct state and the actions taken in it.
#[derive(Clone, Debug)]
pub struct Example {
    /// Its facts, sorted.
    pub facts: Vec<Atom>,
    /// How often each action (by id) was taken in it.
    pub counts: Vec<u32>,
}

impl Examples {
    /// The number of steps (positive examples).
    pub fn positives(&self) -> u64 {
        self.states
            .iter()
            .map(|s| s.counts.iter().map(|&c| c as u64).sum::<u64>())
            .sum()
    }
}

/// The examples of `steps`: the steps of the episodes whose return is at least the mean
/// return of the episodes (all steps when `all`), grouped by state. `actions` names the
/// action ids; a step whose action is not among them is an error.
pub fn examples(steps: &[Step], actions: &[String], all: bool) -> Result<Examples, TraceError> {
    let mut returns: HashMap<(usize, u64), f64> = HashMap::new();
    for s in steps {
        returns.insert((s.file, s.episode), s.ret);
    }
    let mean = returns.values().sum::<f64>() / returns.len().max(1) as f64;
    let mut index: HashMap<Vec<Atom>, usize> = HashMap::new();
    let mut states: Vec<Example> = Vec::new();
    for s in steps {
        if !all && returns[&(s.file, s.episode)] < mean {
            continue;
        }
        let Some(a) = actions.iter().position(|n| *n == s.action) else {
            return Err(TraceError::Empty(format!(
                "episode {} step {}: action {:?} is not one of {}",
                s.episode,
                s.step,
                s.action,
                actions.join(", ")
            )));
        };
        let mut facts: Vec<Atom> = s
            .facts
            .iter()
            .map(|f| parse_atom(f).expect("checked when read"))
            .collect();
        facts.sort();
        facts.dedup();
        let k = *index.entry(facts.clone()).or_insert_with(|| {
            states.push(Example {
                facts,
                counts: vec![0; actions.len()],
            });
            states.len() - 1
        });
        states[k].counts[a] += 1;
    }
    if states.is_empty() {
        return Err(TraceError::Empty("no step left to learn from".into()));
    }
    Ok(Examples {
        actions: actions.to_vec(),
        states,
    })
}

/// The action names of `steps`, sorted.
pub fn action_names(steps: &[Step]) -> Vec<String> {
    let mut names: Vec<String> = steps.iter().map(|s| s.action.clone()).collect();
    names.sort();
    names.dedup();
    names
}

/// `steps` with a `fraction` of their actions replaced by one drawn uniformly from `actions`
/// (seeded: the same seed, the same replacements).
pub fn with_noise(steps: &[Step], actions: &[String], fraction: f64, seed: u64) -> Vec<Step> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    steps
        .iter()
        .map(|s| {
            let mut s = s.clone();
            if rng.random::<f64>() < fraction {
                s.action = actions[rng.random_range(0..actions.len())].clone();
            }
            s
        })
        .collect()
}

/// Splits `steps` by episode: every `k`-th episode (of each file, from the first) is held out.
pub fn split(steps: &[Step], k: u64) -> (Vec<Step>, Vec<Step>) {
    steps
        .iter()
        .cloned()
        .partition(|s| k == 0 || s.episode % k != 0)
}

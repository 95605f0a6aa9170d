//! The Rust advisor itself, as the Python class `Advisor`: A_π of a state given by its facts,
//! SR-Exploration's weights and SR-Exploitation's rescaled Q-values — what the Rust learner
//! computes at each step, for learners written in Python (`srdqn.sb3.SRDQN`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use srdqn_advisor::{Advisor as RustAdvisor, Mode};
use srdqn_dqn::Guidance;
use srdqn_env::EnvSpec;
use srdqn_run::domain::external::{ExternalFeatures, SharedFacts, Term};

use crate::reasoner::{Arg, Fact, extract_facts_list};

/// SR-DQN's advisor over rule files: the actions they entail in a state given by its facts.
///
/// ``sources`` are the rule files' ``(name, text)`` (the policy, then the action map);
/// ``action_names`` name the action ids in ``do(A)``; ``rho`` is ρ; ``mode`` one of ``"both"``,
/// ``"exploration"``, ``"exploitation"``. The facts of a state name the predicates the rules
/// read (``read_predicates``); answers are memoised by the facts, exactly as in the learner.
#[pyclass(module = "srdqn._srdqn", unsendable)]
pub struct Advisor {
    advisor: RustAdvisor<ExternalFeatures>,
    slot: SharedFacts,
    inputs: &'static [(&'static str, usize)],
    n_actions: usize,
}

impl Advisor {
    /// Puts `facts` in the slot and asks the advisor.
    fn advise(&mut self, facts: &Bound<'_, PyAny>) -> PyResult<()> {
        let facts = extract_facts_list(facts)?;
        let mut atoms = Vec::with_capacity(facts.len());
        for fact in facts {
            let (name, args) = match fact {
                Fact::Tuple(name, args) => (name, args),
                Fact::Text(text) => parse_text(&text)?,
            };
            let Some(index) = self
                .inputs
                .iter()
                .position(|&(n, a)| n == name && a == args.len())
            else {
                let read: Vec<String> = self
                    .inputs
                    .iter()
                    .map(|(n, a)| format!("{n}/{a}"))
                    .collect();
                return Err(PyValueError::new_err(format!(
                    "fact {name}/{}: no rule reads it; the rules read {}",
                    args.len(),
                    read.join(", ")
                )));
            };
            let terms = args
                .into_iter()
                .map(|a| match a {
                    Arg::Int(v) => Ok(Term::Int(v)),
                    Arg::Text(t) if crate::reasoner::is_constant(&t) => Ok(Term::Const(t)),
                    Arg::Text(t) => Err(PyValueError::new_err(format!(
                        "fact {name}: argument {t:?} is neither a plain constant nor an integer"
                    ))),
                })
                .collect::<PyResult<Vec<Term>>>()?;
            atoms.push((index, terms));
        }
        self.slot.lock().unwrap_or_else(|e| e.into_inner()).atoms = atoms;
        self.advisor.advise(&[]);
        Ok(())
    }
}

/// `p(a,1)` as (name, arguments).
fn parse_text(text: &str) -> PyResult<(String, Vec<Arg>)> {
    let text = text.trim().trim_end_matches('.').trim();
    let (name, args) = match text.split_once('(') {
        None => (text, ""),
        Some((name, rest)) => (
            name.trim(),
            rest.strip_suffix(')').ok_or_else(|| {
                PyValueError::new_err(format!("fact {text:?} does not parse as p(a,1)"))
            })?,
        ),
    };
    if !crate::reasoner::is_constant(name) {
        return Err(PyValueError::new_err(format!(
            "fact {text:?}: {name:?} is not a predicate name"
        )));
    }
    let args = if args.trim().is_empty() {
        Vec::new()
    } else {
        args.split(',')
            .map(|a| {
                let a = a.trim();
                match a.parse::<i32>() {
                    Ok(v) => Arg::Int(v),
                    Err(_) => Arg::Text(a.to_string()),
                }
            })
            .collect()
    };
    Ok((name.to_string(), args))
}

#[pymethods]
impl Advisor {
    #[new]
    #[pyo3(signature = (sources, action_names, rho = 0.8, mode = "both"))]
    fn new(
        py: Python<'_>,
        sources: Vec<(String, String)>,
        action_names: Vec<String>,
        rho: f64,
        mode: &str,
    ) -> PyResult<Self> {
        let mode = Mode::from_name(mode)
            .filter(|m| matches!(m, Mode::Both | Mode::Exploration | Mode::Exploitation))
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "mode {mode:?}: expected \"both\", \"exploration\" or \"exploitation\""
                ))
            })?;
        let read = crate::external::read_predicates(py, sources.clone())?;
        let inputs: Vec<(&'static str, usize)> = read
            .into_iter()
            .map(|(n, a, ..)| (&*Box::leak(n.into_boxed_str()), a))
            .collect();
        let inputs: &'static [(&'static str, usize)] = Box::leak(inputs.into_boxed_slice());
        let n_actions = action_names.len();
        let spec = EnvSpec {
            name: "the caller's environment".into(),
            obs_shape: vec![0],
            obs_high: 1,
            obs_highs: Vec::new(),
            action_names: action_names
                .into_iter()
                .map(|n| &*Box::leak(n.into_boxed_str()))
                .collect(),
        };
        let slot = SharedFacts::default();
        let refs: Vec<(&str, &str)> = sources
            .iter()
            .map(|(n, t)| (n.as_str(), t.as_str()))
            .collect();
        let advisor = RustAdvisor::new(
            ExternalFeatures::new(slot.clone(), inputs),
            &refs,
            &spec,
            rho,
            mode,
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Advisor {
            advisor,
            slot,
            inputs,
            n_actions,
        })
    }

    /// A_π of the state with ``facts``: the suggested action ids, ascending.
    fn suggested(&mut self, facts: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
        self.advise(facts)?;
        Ok(self.advisor.suggested().collect())
    }

    /// SR-Exploration's weights of the state (ρ for the suggested actions, 1 − ρ for the
    /// others), or ``None`` when it explores uniformly there (nothing suggested, or a mode
    /// without SR-Exploration).
    fn exploration_weights(&mut self, facts: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
        self.advise(facts)?;
        let mut w = vec![0.0; self.n_actions];
        Ok(self.advisor.exploration_weights(&mut w).then_some(w))
    }

    /// SR-Exploitation's Q-values of the state: ``q`` rescaled by 1 + ε·w_a (unchanged when
    /// nothing is suggested, or in a mode without SR-Exploitation).
    fn rescaled_q(
        &mut self,
        facts: &Bound<'_, PyAny>,
        q: Vec<f32>,
        epsilon: f64,
    ) -> PyResult<Vec<f32>> {
        if q.len() != self.n_actions {
            return Err(PyValueError::new_err(format!(
                "q has {} values for {} actions",
                q.len(),
                self.n_actions
            )));
        }
        self.advise(facts)?;
        let mut q = q;
        self.advisor.rescale_q(epsilon, &mut q);
        Ok(q)
    }

    /// A new episode (the advisor forgets the last state it answered).
    fn reset(&mut self) {
        self.advisor.on_reset(&[]);
    }
}

//! The user's Gymnasium environment as the learner's world: [`PyWorld`], over a Python
//! `srdqn.external.World` (which turns observations into bytes and checks the feature map's
//! facts), and `read_predicates`, what a feature map must write for a set of rule files.
//!
//! Every call into Python takes the GIL (the training thread runs without it). An exception
//! there is kept (the first one of the run), the run is asked to stop — it checkpoints at the
//! episode's end — and the episode is cut: `srdqn.train` then raises that exception, with its
//! traceback, once the checkpoint is written.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyInt, PyString, PyTuple};
use srdqn_env::{EnvSpec, Step};
use srdqn_run::domain::external::{ExternalWorld, SharedFacts, Term};

/// What every world of one run shares.
#[derive(Clone)]
pub struct Shared {
    spec: EnvSpec,
    inputs: &'static [(&'static str, usize)],
    facts: SharedFacts,
    /// The first exception of the user's environment or feature map.
    pub failure: Arc<Mutex<Option<PyErr>>>,
    stop: Arc<AtomicBool>,
}

/// `s`, for the rest of the process (an action or predicate name of a run's spec, which
/// `EnvSpec` and `FeatureMap::inputs` hold as `&'static str`: a few bytes per run).
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

impl Shared {
    /// Reads the spaces and the rules' predicates of `world` (a `srdqn.external.World`);
    /// `stop` is the run's stop flag.
    pub fn of(world: &Bound<'_, PyAny>, stop: Arc<AtomicBool>) -> PyResult<Shared> {
        let obs_highs = world
            .getattr("obs_highs")?
            .cast::<PyBytes>()?
            .as_bytes()
            .to_vec();
        let names: Vec<String> = world.getattr("action_names")?.extract()?;
        let name: String = world.getattr("name")?.extract()?;
        let inputs: Vec<(String, usize, String, u32, u32)> = world.getattr("inputs")?.extract()?;
        let inputs: Vec<(&'static str, usize)> =
            inputs.into_iter().map(|(n, a, ..)| (leak(n), a)).collect();
        let obs_high = obs_highs.iter().copied().max().unwrap_or(1).max(1);
        Ok(Shared {
            spec: EnvSpec {
                name,
                obs_shape: vec![obs_highs.len()],
                obs_high,
                obs_highs,
                action_names: names.into_iter().map(leak).collect(),
            },
            inputs: Box::leak(inputs.into_boxed_slice()),
            facts: SharedFacts::default(),
            failure: Arc::new(Mutex::new(None)),
            stop,
        })
    }

    /// The first failure, taken.
    pub fn take_failure(&self) -> Option<PyErr> {
        self.failure
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
    }
}

/// A `srdqn.external.World` stepped from Rust.
pub struct PyWorld {
    world: Py<PyAny>,
    shared: Shared,
    /// The last observation written (what a failed step repeats).
    last_obs: Vec<u8>,
    failed: bool,
}

impl PyWorld {
    /// The world over `world`.
    pub fn new(world: Py<PyAny>, shared: Shared) -> PyWorld {
        let len = shared.spec.obs_len();
        PyWorld {
            world,
            shared,
            last_obs: vec![0; len],
            failed: false,
        }
    }

    /// Keeps the run's first failure, asks the run to stop, and repeats the last observation.
    fn fail(&mut self, err: PyErr, obs: &mut [u8]) {
        let mut failure = self
            .shared
            .failure
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if failure.is_none() {
            *failure = Some(err);
        }
        drop(failure);
        self.shared.stop.store(true, Ordering::SeqCst);
        self.failed = true;
        obs.copy_from_slice(&self.last_obs);
        self.shared
            .facts
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .atoms
            .clear();
    }

    /// The observation `bytes` into `obs` (and kept), and `facts` (a list of `(index, args)`)
    /// into the slot.
    fn take(
        &mut self,
        bytes: &Bound<'_, PyAny>,
        facts: &Bound<'_, PyAny>,
        obs: &mut [u8],
    ) -> PyResult<()> {
        let bytes = bytes.cast::<PyBytes>()?.as_bytes();
        if bytes.len() != obs.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "the observation has {} bytes; the space has {}",
                bytes.len(),
                obs.len()
            )));
        }
        obs.copy_from_slice(bytes);
        self.last_obs.copy_from_slice(bytes);
        let mut slot = self.shared.facts.lock().unwrap_or_else(|e| e.into_inner());
        slot.atoms.clear();
        for item in facts.try_iter()? {
            let item = item?;
            let pair = item.cast::<PyTuple>()?;
            let index: usize = pair.get_item(0)?.extract()?;
            let args = pair.get_item(1)?;
            let mut terms = Vec::new();
            for a in args.cast::<PyTuple>()?.iter() {
                if a.is_instance_of::<PyInt>() {
                    terms.push(Term::Int(a.extract()?));
                } else {
                    terms.push(Term::Const(a.cast::<PyString>()?.to_cow()?.into_owned()));
                }
            }
            slot.atoms.push((index, terms));
        }
        Ok(())
    }

    fn try_reset(&mut self, py: Python<'_>, seed: Option<u64>, obs: &mut [u8]) -> PyResult<()> {
        let out = self.world.bind(py).call_method1("reset", (seed,))?;
        let out = out.cast::<PyTuple>()?;
        self.take(&out.get_item(0)?, &out.get_item(1)?, obs)
    }

    fn try_step(&mut self, py: Python<'_>, action: usize, obs: &mut [u8]) -> PyResult<Step> {
        let out = self.world.bind(py).call_method1("step", (action,))?;
        let out = out.cast::<PyTuple>()?;
        let step = Step {
            reward: out.get_item(1)?.extract()?,
            terminated: out.get_item(2)?.extract()?,
            truncated: out.get_item(3)?.extract()?,
        };
        self.take(&out.get_item(0)?, &out.get_item(4)?, obs)?;
        Ok(step)
    }
}

/// The step of a failed world: the episode is cut, nothing gained.
const CUT: Step = Step {
    reward: 0.0,
    terminated: false,
    truncated: true,
};

impl ExternalWorld for PyWorld {
    fn spec(&self) -> &EnvSpec {
        &self.shared.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        if self.failed {
            obs.copy_from_slice(&self.last_obs);
            return;
        }
        if let Err(e) = Python::attach(|py| self.try_reset(py, seed, obs)) {
            self.fail(e, obs);
        }
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        if self.failed {
            obs.copy_from_slice(&self.last_obs);
            return CUT;
        }
        match Python::attach(|py| self.try_step(py, action, obs)) {
            Ok(step) => step,
            Err(e) => {
                self.fail(e, obs);
                CUT
            }
        }
    }

    fn duplicate(&self) -> Box<dyn ExternalWorld> {
        match Python::attach(|py| {
            self.world
                .bind(py)
                .call_method0("duplicate")
                .map(|w| w.unbind())
        }) {
            Ok(world) => Box::new(PyWorld::new(world, self.shared.clone())),
            Err(e) => {
                // A world that fails at once: the run stops with this exception.
                let mut copy = PyWorld::new(
                    Python::attach(|py| self.world.clone_ref(py)),
                    self.shared.clone(),
                );
                let mut obs = vec![0; self.shared.spec.obs_len()];
                copy.fail(e, &mut obs);
                Box::new(copy)
            }
        }
    }

    fn inputs(&self) -> &'static [(&'static str, usize)] {
        self.shared.inputs
    }

    fn facts(&self) -> SharedFacts {
        self.shared.facts.clone()
    }

    fn render(&self) -> String {
        Python::attach(|py| {
            self.world
                .bind(py)
                .call_method0("render")
                .and_then(|s| s.extract::<String>())
                .unwrap_or_default()
        })
    }
}

/// A predicate the rules read: `(name, arity, file, line, column)` of its first read.
pub type ReadPredicateRow = (String, usize, String, u32, u32);

/// The predicates that rule files read and no rule defines, `(name, arity, file, line,
/// column)` of the first read, in that order: what a feature map must write for them.
#[pyfunction]
pub fn read_predicates(
    py: Python<'_>,
    sources: Vec<(String, String)>,
) -> PyResult<Vec<ReadPredicateRow>> {
    let refs: Vec<(&str, &str)> = sources
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let program =
        srdqn_asp::Program::parse(&refs).map_err(|e| crate::reasoner::asp_error(py, &e))?;
    Ok(srdqn_advisor::read_predicates(&program)
        .into_iter()
        .map(|p| (p.name, p.arity, p.file, p.line, p.col))
        .collect())
}

/// The predicates the rules of `config` read (`read_predicates` of its `[advisor]` files: the
/// policy, then the action map), when it is guided; none otherwise.
pub fn rule_inputs(
    py: Python<'_>,
    config: &srdqn_run::RunConfig,
) -> PyResult<Vec<ReadPredicateRow>> {
    let Some(advisor) = config.advisor.as_ref().filter(|_| config.guided()) else {
        return Ok(Vec::new());
    };
    let mut paths: Vec<std::path::PathBuf> = advisor.policy.clone().unwrap_or_default();
    paths.extend(advisor.action_map.clone());
    let mut sources = Vec::with_capacity(paths.len());
    for p in paths {
        let text = std::fs::read_to_string(&p).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!(
                "[advisor] cannot read {}: {e}",
                p.display()
            ))
        })?;
        sources.push((p.display().to_string(), text));
    }
    read_predicates(py, sources)
}

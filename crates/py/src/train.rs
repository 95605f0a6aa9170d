//! Training and trained policies, as the Python function `train` and the class `Policy`.
//!
//! `train` runs `srdqn_run::train` on a Rust thread with the GIL released; the calling thread
//! waits in a loop that, every 50 ms, takes the GIL briefly to run Python's signal handlers
//! (`check_signals`). When a handler raises (Ctrl-C: `KeyboardInterrupt`), the run's stop flag
//! is set, the run checkpoints at its next episode end, and the exception is raised once the
//! training thread is done, so the folder can be resumed. Every `RunError` becomes a Python
//! exception ([`run_error`]); a panic of the training thread becomes `RuntimeError`.

use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srdqn_nn::QNetwork;
use srdqn_run::domain::external::{ExternalWorld, Provider, with_provider};
use srdqn_run::{RunConfig, Silent, Start, TrainOptions, TrainedPolicy};

use crate::external::{PyWorld, Shared};

create_exception!(
    _srdqn,
    RunError,
    PyRuntimeError,
    "A run could not be trained or read: the folder is locked by another process, holds a run \
     (pass ``force=True``), is complete or has no checkpoint to resume, a checkpoint is \
     damaged, or training failed. ``kind`` names which (``\"locked\"``, ``\"exists\"``, \
     ``\"complete\"``, ``\"no_checkpoint\"``, ``\"checkpoint\"``, ``\"output\"``, \
     ``\"train\"``)."
);

create_exception!(
    _srdqn,
    ConfigError,
    PyValueError,
    "A configuration the run library rejects: the message names the source, line and key \
     (unknown keys, ill-typed values, wrong names), or a rule file that cannot be read. \
     ``key`` (dotted, ``\"env.size\"``), ``source``, ``line`` and ``column`` hold those parts, \
     each ``None`` where not known."
);

/// How often the waiting thread runs Python's signal handlers.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The Python exception for a `RunError`, its message the error and its causes.
pub fn run_error(e: &srdqn_run::RunError) -> PyErr {
    use srdqn_run::RunError as E;
    // The library states the facts; what to do about them is said in Python's terms.
    let hint = match e {
        E::Exists { .. } => "; give another out, or force=True to replace it".to_string(),
        E::NoCheckpoint { started: true, .. } | E::Checkpoint { .. } => {
            "; force=True starts it afresh".to_string()
        }
        E::Complete { dir } => format!(
            "; srdqn.train(out={:?}, resume=True, total_timesteps=N) trains it further",
            dir.display().to_string()
        ),
        E::Interrupted { dir, .. } => format!(
            "; srdqn.train(out={:?}, resume=True) continues it",
            dir.display().to_string()
        ),
        E::Output(message) => match message.rsplit_once(" is kept in ") {
            Some((_, dir)) => format!("; srdqn.train(out={dir:?}, resume=True) continues it"),
            None => String::new(),
        },
        _ => String::new(),
    };
    let message = format!("{}{hint}", srdqn_run::error_chain(e));
    let kind = match e {
        E::Config(issue) => return config_error(issue),
        E::Rules(_) => return config_error(&srdqn_run::ConfigIssue::new(message)),
        E::Export(_) => return PyValueError::new_err(message),
        E::Io { .. } => return PyOSError::new_err(message),
        E::Locked { .. } => "locked",
        E::Exists { .. } => "exists",
        E::Complete { .. } => "complete",
        E::NoCheckpoint { .. } => "no_checkpoint",
        E::Checkpoint { .. } => "checkpoint",
        E::Interrupted { .. } => "interrupted",
        E::Output(_) => "output",
        _ => "train",
    };
    let err = RunError::new_err(message);
    Python::attach(|py| {
        // Setting an attribute on a fresh exception cannot fail in practice; the message
        // carries everything anyway.
        let _ = err.value(py).setattr("kind", kind);
    });
    err
}

/// `ConfigError` for `issue`, its parts as attributes: `key` (dotted, `"env.size"`), `source`,
/// `line` and `column`, each `None` where not known.
pub fn config_error(issue: &srdqn_run::ConfigIssue) -> PyErr {
    let err = ConfigError::new_err(issue.to_string());
    Python::attach(|py| {
        let value = err.value(py);
        // Setting attributes on a fresh exception cannot fail in practice; the message
        // carries everything anyway.
        let _ = value.setattr("key", issue.key.clone());
        let _ = value.setattr("source", issue.source.clone());
        let _ = value.setattr("line", issue.line);
        let _ = value.setattr("column", issue.column);
    });
    err
}

fn current_dir() -> PyResult<PathBuf> {
    std::env::current_dir().map_err(|e| PyOSError::new_err(format!("current folder: {e}")))
}

/// The configuration from a file (`path`) or TOML text (`text`, named `name` in errors, rule
/// paths relative to the current folder), with `key=value` overrides.
fn load_config(
    path: Option<&str>,
    text: Option<&str>,
    name: &str,
    sets: &[String],
) -> PyResult<RunConfig> {
    match (path, text) {
        (Some(path), None) => RunConfig::load(Path::new(path), sets).map_err(|e| run_error(&e)),
        (None, Some(text)) => {
            let mut config = RunConfig::parse(text, name, sets).map_err(|e| run_error(&e))?;
            config
                .resolve_paths(&current_dir()?)
                .map_err(|e| run_error(&e))?;
            Ok(config)
        }
        _ => Err(PyValueError::new_err(
            "give exactly one of config_path and config_text",
        )),
    }
}

/// TOML text of a configuration given as JSON (the Python side's dict).
#[pyfunction]
pub fn json_to_toml(json: &str) -> PyResult<String> {
    let table: toml::Table = serde_json::from_str(json)
        .map_err(|e| ConfigError::new_err(format!("the config dict is not a TOML table: {e}")))?;
    toml::to_string(&table)
        .map_err(|e| ConfigError::new_err(format!("the config dict is not a TOML table: {e}")))
}

/// Trains one run into `out` (see `srdqn.train`); returns the run folder.
#[pyfunction]
#[pyo3(signature = (out, config_path = None, config_text = None, name = "<config>", sets = Vec::new(), force = false, resume = false, strict = false, total_timesteps = None, episodes = None, world = None))]
#[allow(clippy::too_many_arguments)]
pub fn train(
    py: Python<'_>,
    out: Option<PathBuf>,
    config_path: Option<&str>,
    config_text: Option<&str>,
    name: &str,
    sets: Vec<String>,
    force: bool,
    resume: bool,
    strict: bool,
    total_timesteps: Option<u64>,
    episodes: Option<u64>,
    world: Option<Py<PyAny>>,
) -> PyResult<PathBuf> {
    let further = match (total_timesteps, episodes) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give total_timesteps or episodes, not both",
            ));
        }
        (Some(t), None) => Some(srdqn_dqn::Budget::Timesteps(t)),
        (None, Some(e)) => Some(srdqn_dqn::Budget::Episodes(e)),
        (None, None) => None,
    };
    if further.is_some() && !resume {
        return Err(PyValueError::new_err(
            "total_timesteps and episodes train a run further: pass resume=True with them",
        ));
    }
    if resume && force {
        return Err(PyValueError::new_err(
            "resume=True continues the folder's run; force=True replaces it: not both",
        ));
    }
    let config = if resume && config_path.is_none() && config_text.is_none() {
        None
    } else {
        Some(load_config(config_path, config_text, name, &sets)?)
    };
    let dir = match (out, config.as_ref().and_then(|c| c.out.clone())) {
        (Some(dir), _) | (None, Some(dir)) => dir,
        (None, None) => {
            return Err(PyValueError::new_err(
                "no run folder: pass out=..., or set `out` in the config",
            ));
        }
    };
    let start = if resume {
        Start::Resume
    } else {
        Start::Fresh { force }
    };
    // With Start::Resume the folder's own config.toml is used; this one is never read.
    let config = match config {
        Some(c) => c,
        None => RunConfig::parse(
            "[env]\nname = \"officeworld\"\n",
            "<resume placeholder>",
            &[],
        )
        .map_err(|e| run_error(&e))?,
    };
    let stop = Arc::new(AtomicBool::new(false));
    // The user's own environment (`[env] name = "external"`): its worlds share the run's stop
    // flag, so that an exception in it stops the run with a checkpoint.
    let shared = match &world {
        Some(w) => {
            // The rules of the run (of the folder's own configuration when it resumes) say
            // which facts the feature map may write.
            let recorded;
            let rules_of = if resume {
                recorded = RunConfig::load_recorded(&dir.join("config.toml"))
                    .map_err(|e| run_error(&e))?;
                &recorded
            } else {
                &config
            };
            w.bind(py)
                .call_method1("set_inputs", (crate::external::rule_inputs(py, rules_of)?,))?;
            Some(Shared::of(w.bind(py), stop.clone())?)
        }
        None => None,
    };
    let (joined, signal) = py.detach(|| {
        std::thread::scope(|s| {
            let (done, wait) = mpsc::channel::<()>();
            let handle = s.spawn(|| {
                // Dropped when the thread ends, even by a panic: wakes the waiting thread.
                let _done = done;
                let options = TrainOptions {
                    start,
                    stop: Some(&*stop),
                    strict,
                    ..TrainOptions::default()
                };
                let run = || match further {
                    Some(budget) => srdqn_run::train_further(&dir, budget, options, &mut Silent),
                    None => srdqn_run::train(&config, &dir, options, &mut Silent),
                };
                match (&world, &shared) {
                    (Some(world), Some(shared)) => {
                        let (world, shared) =
                            (Python::attach(|py| world.clone_ref(py)), shared.clone());
                        let provider: Provider = Rc::new(move || -> Box<dyn ExternalWorld> {
                            let world = Python::attach(|py| world.clone_ref(py));
                            Box::new(PyWorld::new(world, shared.clone()))
                        });
                        with_provider(provider, run)
                    }
                    _ => run(),
                }
            });
            let mut signal: Option<PyErr> = None;
            while let Err(mpsc::RecvTimeoutError::Timeout) = wait.recv_timeout(SIGNAL_POLL) {
                if signal.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::SeqCst);
                    signal = Some(e);
                }
            }
            (handle.join(), signal)
        })
    });
    let result = joined.map_err(|panic| {
        let text = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        PyRuntimeError::new_err(format!("training panicked: {text}"))
    })?;
    let resume_hint = |step: u64| {
        format!(
            "stopped at step {step} with a checkpoint in {}; continue with \
             srdqn.train(out={:?}, resume=True)",
            dir.display(),
            dir.display().to_string()
        )
    };
    // An exception in the user's environment or feature map: raised as it was, with its
    // traceback, once the run has stopped (and checkpointed at the episode's end).
    if let Some(err) = shared.as_ref().and_then(Shared::take_failure) {
        let step = match &result {
            Err(srdqn_run::RunError::Interrupted { step, .. }) => Some(*step),
            _ => None,
        };
        if let Some(step) = step {
            // `add_note` is Python 3.11's; before it the exception goes as it came.
            let _ = err.value(py).call_method1(
                "add_note",
                (format!("srdqn: the run {}", resume_hint(step))
                    .replace("resume=True)", "env=..., resume=True)"),),
            );
        }
        return Err(err);
    }
    match (result, signal) {
        (Ok(_), None) => Ok(dir),
        (Err(srdqn_run::RunError::Interrupted { step, .. }), Some(sig)) => {
            if sig.is_instance_of::<PyKeyboardInterrupt>(py) {
                let err = PyKeyboardInterrupt::new_err(resume_hint(step));
                err.set_cause(py, Some(sig));
                Err(err)
            } else {
                Err(sig)
            }
        }
        // The run ended (complete, or with another error) before it reached an episode end.
        (Ok(_), Some(sig)) => Err(sig),
        (Err(e), _) => Err(run_error(&e)),
    }
}

/// The evaluation seed of episode `k` of a run with seed `seed` (`srdqn_dqn::eval_seed`).
#[pyfunction]
pub fn eval_seed(seed: u64, k: u64) -> u64 {
    srdqn_dqn::eval_seed(seed, k)
}

/// A trained Q-network with its run's configuration and environment spec.
#[pyclass(module = "srdqn._srdqn")]
pub struct Policy {
    trained: TrainedPolicy,
    net: QNetwork,
}

impl Policy {
    /// The network exported in the layout named `layout`.
    fn export_file(&self, layout: &str) -> PyResult<srdqn_run::export::WeightsFile> {
        use srdqn_run::export::Layout;
        let layout = Layout::from_name(layout).ok_or_else(|| {
            let names: Vec<String> = Layout::ALL
                .iter()
                .map(|l| format!("{:?}", l.name()))
                .collect();
            PyValueError::new_err(format!(
                "layout: {layout:?} is not one of {}",
                names.join(", ")
            ))
        })?;
        self.trained.export(layout).map_err(|e| run_error(&e))
    }
}

#[pymethods]
impl Policy {
    /// Loads the network of the run folder `run_dir` (its ``model.bin``), or of a checkpoint
    /// folder inside one (its ``online.bin``).
    #[new]
    #[pyo3(signature = (run_dir, model = None))]
    fn new(run_dir: PathBuf, model: Option<PathBuf>) -> PyResult<Self> {
        let loaded = match model {
            None => TrainedPolicy::load(&run_dir),
            Some(file) => TrainedPolicy::load_model(
                &run_dir.join(srdqn_run::folder::CONFIG_FILE),
                &run_dir.join(file),
            ),
        };
        let trained = loaded.map_err(|e| match e {
            srdqn_run::RunError::NoModel { .. } => {
                pyo3::exceptions::PyFileNotFoundError::new_err(e.to_string())
            }
            e => run_error(&e),
        })?;
        let net = trained.network();
        Ok(Policy { trained, net })
    }

    /// Returns of episodes ``first..first + n_episodes`` of the run's evaluation layouts,
    /// played in Rust on the environment the network was trained on (every wrapper its
    /// configuration asks for), with a random action at probability ``epsilon``: the run's
    /// own evaluations are ``first = 0``, ``n_episodes = n_eval_episodes``. Each episode as
    /// ``(return, discounted_return, length)``.
    #[pyo3(signature = (n_episodes, first = 0, epsilon = 0.0))]
    fn evaluate(
        &self,
        n_episodes: u64,
        first: u64,
        epsilon: f64,
    ) -> PyResult<Vec<(f64, f64, u64)>> {
        if !(0.0..=1.0).contains(&epsilon) {
            return Err(PyValueError::new_err(format!(
                "epsilon: {epsilon} is not a probability in [0, 1]"
            )));
        }
        let options = srdqn_run::EvalOptions {
            first,
            episodes: n_episodes,
            epsilon,
            seed: None,
        };
        let report = self.trained.evaluate(options).map_err(|e| run_error(&e))?;
        Ok(report
            .episodes
            .iter()
            .map(|e| (e.ret, e.discounted, e.length))
            .collect())
    }

    /// Q-values of a batch of flat observations, ``(n, obs_len)`` uint8 → ``(n, n_actions)``
    /// float32.
    fn q_values_batch<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, u8>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, len) = (obs.shape()[0], obs.shape()[1]);
        if len != self.trained.spec.obs_len() {
            return Err(PyValueError::new_err(format!(
                "observations of {len} entries; the network takes {} (shape {:?})",
                self.trained.spec.obs_len(),
                self.trained.spec.obs_shape
            )));
        }
        let actions = self.trained.spec.num_actions();
        let view = obs.as_array();
        let mut out = Array2::<f32>::zeros((n, actions));
        let mut row = vec![0u8; len];
        for i in 0..n {
            for (r, v) in row.iter_mut().zip(view.row(i).iter()) {
                *r = *v;
            }
            let q = self
                .net
                .q_values_one(&row)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            for (o, v) in out.row_mut(i).iter_mut().zip(q) {
                *o = *v;
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// The network's tensors as the ``state_dict`` of its PyTorch equivalent: names in
    /// ``layout`` (``"torch"``: an ``nn.Sequential``'s, ``"sb3"``: SB3's ``DQNPolicy``'s) →
    /// float32 arrays of PyTorch's shapes, in module order.
    #[pyo3(signature = (layout = "torch"))]
    fn weights<'py>(&self, py: Python<'py>, layout: &str) -> PyResult<Bound<'py, PyDict>> {
        let file = self.export_file(layout)?;
        let dict = PyDict::new(py);
        for t in file.tensors {
            let array =
                numpy::ndarray::ArrayD::from_shape_vec(numpy::ndarray::IxDyn(&t.shape), t.data)
                    .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", t.name)))?;
            dict.set_item(t.name, array.into_pyarray(py))?;
        }
        Ok(dict)
    }

    /// The ``"srdqn"`` metadata of the exported file in ``layout`` (JSON text): the modules,
    /// the input encoding, the action names.
    #[pyo3(signature = (layout = "torch"))]
    fn architecture(&self, layout: &str) -> PyResult<String> {
        Ok(self.export_file(layout)?.architecture.to_string())
    }

    /// Writes the network as a ``.safetensors`` file at ``path`` (atomically), its tensors
    /// named in ``layout``, with the metadata to rebuild the model; as ``srdqn export``.
    #[pyo3(signature = (path, layout = "torch"))]
    fn export(&self, path: PathBuf, layout: &str) -> PyResult<()> {
        self.export_file(layout)?
            .write(&path)
            .map_err(|e| run_error(&e))
    }

    /// The environment's name, e.g. ``DoorKey-8x8``.
    #[getter]
    fn name(&self) -> String {
        self.trained.spec.name.clone()
    }

    /// Shape of one observation the network was trained on.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.trained.spec.obs_shape.clone()
    }

    /// Largest value of an observation entry.
    #[getter]
    fn obs_high(&self) -> u8 {
        self.trained.spec.obs_high
    }

    /// One name per action id.
    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        self.trained.spec.action_names.clone()
    }

    /// The run's seed (its evaluation seeds are ``eval_seed(seed, k)``).
    #[getter]
    fn seed(&self) -> u64 {
        self.trained.config.seed
    }

    /// Greedy episodes of each evaluation of the run.
    #[getter]
    fn n_eval_episodes(&self) -> u64 {
        self.trained.config.eval.n_eval_episodes
    }

    /// Whether the run had a reward machine (its observations end with the machine state).
    #[getter]
    fn reward_machine(&self) -> bool {
        self.trained.config.reward_machine.is_some()
    }

    /// The model file read.
    #[getter]
    fn model_path(&self) -> PathBuf {
        self.trained.model_path.clone()
    }

    /// The run's configuration as ``config.toml`` records it.
    #[getter]
    fn config_toml(&self) -> PyResult<String> {
        self.trained.config.to_toml().map_err(|e| run_error(&e))
    }

    /// The run's configuration as JSON.
    #[getter]
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.trained.config)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot print the config: {e}")))
    }

    /// ``(kind, kwargs)``: the environment of the run as this package's environment classes
    /// take it (``"doorkey"`` → ``DoorKeyEnv``, ``"officeworld"`` → ``OfficeWorldEnv``).
    fn env_kwargs<'py>(&self, py: Python<'py>) -> PyResult<(&'static str, Bound<'py, PyDict>)> {
        use srdqn_run::domain::PyValue;
        let env = srdqn_run::domain::python_env(&self.trained.config).map_err(|e| run_error(&e))?;
        let kwargs = PyDict::new(py);
        for (key, value) in env.kwargs {
            match value {
                PyValue::Int(v) => kwargs.set_item(key, v)?,
                PyValue::Str(v) => kwargs.set_item(key, v)?,
                PyValue::None => kwargs.set_item(key, py.None())?,
            }
        }
        Ok((env.kind, kwargs))
    }
}

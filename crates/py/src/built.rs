//! The environment a run trained on, as its configuration builds it (stacked views, the object
//! memory, a reward machine's state included): the class `BuiltEnv`, behind
//! `srdqn.Policy.make_env` for runs whose environment the package's Gymnasium classes do not
//! make on their own.

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3, PyArrayDyn};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use srdqn_run::{BuiltEnv as Env, RunConfig};

use crate::env::{check_action, to_array};
use crate::train::run_error;

/// A run's environment built from its configuration (``config.toml`` text), stepped in Rust.
// `unsendable`: the built environment is `Send` but not known to be `Sync`; a Gymnasium
// environment lives on one thread.
#[pyclass(module = "srdqn._srdqn", unsendable)]
pub struct BuiltEnv {
    env: Box<dyn Env>,
    obs: Vec<u8>,
    started: bool,
    last_action: Option<usize>,
}

#[pymethods]
impl BuiltEnv {
    /// Builds the environment of ``config_toml`` (a run's ``config.toml``).
    #[new]
    fn new(config_toml: &str) -> PyResult<Self> {
        let config =
            RunConfig::parse(config_toml, "config.toml", &[]).map_err(|e| run_error(&e))?;
        let env = srdqn_run::build_env(&config).map_err(|e| run_error(&e))?;
        let obs = vec![0u8; env.spec().obs_len()];
        Ok(BuiltEnv {
            env,
            obs,
            started: false,
            last_action: None,
        })
    }

    /// The observation's shape.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.env.spec().obs_shape.clone()
    }

    /// Each observation entry's largest value, as bytes.
    #[getter]
    fn obs_highs(&self) -> Vec<u8> {
        self.env.spec().highs()
    }

    /// One name per action id.
    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        self.env.spec().action_names.clone()
    }

    /// The environment's name.
    #[getter]
    fn name(&self) -> String {
        self.env.spec().name.clone()
    }

    /// Resets (``seed``: the layout's seed) and returns the first observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArrayDyn<u8>> {
        self.env.reset(seed, &mut self.obs);
        self.started = true;
        self.last_action = None;
        self.observation(py)
    }

    /// Applies an action id; returns ``(obs, reward, terminated, truncated)``, the reward the
    /// environment's own (a reward machine's share left out, as evaluations count it).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArrayDyn<u8>>, f64, bool, bool)> {
        if !self.started {
            return Err(PyRuntimeError::new_err("step before the first reset"));
        }
        let action = check_action(action, self.env.spec().num_actions())?;
        let (reward, terminated, truncated) = self.env.step(action, &mut self.obs);
        self.last_action = Some(action);
        Ok((self.observation(py), reward, terminated, truncated))
    }

    /// The state as text.
    fn render(&self) -> String {
        self.env.render()
    }

    /// The state as an ``(height, width, 3)`` uint8 picture.
    fn picture<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let image = self.env.picture(self.last_action);
        let (w, h) = (image.width(), image.height());
        Array3::from_shape_vec((h, w, 3), image.rgb().to_vec())
            .unwrap_or_else(|_| Array3::zeros((h, w, 3)))
            .into_pyarray(py)
    }
}

impl BuiltEnv {
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<u8>> {
        to_array(py, &self.env.spec().obs_shape, &self.obs)
    }
}

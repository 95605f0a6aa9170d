//! `_srdqn`: the native core of the `srdqn` Python package (PyO3, an abi3 wheel for
//! Python ≥ 3.9, built with maturin).
//!
//! It exposes, to Python, the project's environments (`srdqn-env`: [`DoorKey`](env::DoorKey),
//! [`OfficeWorld`](env::OfficeWorld) and a batched [`VecEnv`](env::VecEnv) that steps N of them
//! into caller-owned NumPy arrays) and its ASP reasoner (`srdqn-asp`:
//! [`Reasoner`](reasoner::Reasoner)). The Gymnasium classes, their registration and the
//! rendering to RGB are pure Python, in `python/srdqn/`, on top of these classes.
//!
//! **What it is not.** It is not a Rust library: nothing here is meant to be called from Rust,
//! and it is built outside the main workspace (its own `[workspace]`), so that
//! `cargo test --workspace` needs no Python. It holds no environment or reasoning logic of its
//! own: every behaviour is the Rust crates', so that Python and Rust runs mean the same.
//!
//! # Brief overview
//!
//! - `env.rs`: `DoorKey`, `OfficeWorld`, `VecEnv`. Inputs are validated here (action ids,
//!   buffer shapes, layouts) so that no Rust panic crosses into Python: bad input raises
//!   `ValueError`.
//! - `reasoner.rs`: `Reasoner`, with `AspError` (a `ValueError` carrying `file`, `line`, `col`
//!   and every diagnostic) for syntax and safety errors.
//! - `train.rs`: `train` (the run library's trainer on a Rust thread, the GIL released, Python
//!   signals polled so Ctrl-C stops the run with a checkpoint), `Policy` (a run's trained
//!   network), `eval_seed`, and the `RunError` / `ConfigError` exceptions; with `world`, a
//!   run on the user's own Gymnasium environment.
//! - `external.rs`: `PyWorld`, that environment as the learner's world (a Python
//!   `srdqn.external.World` makes its observations bytes and checks its facts), and
//!   `read_predicates`.
//!
//! Design decision: single environments return fresh NumPy arrays (Gymnasium callers keep
//! observations), while `VecEnv` writes into arrays the Python side allocated once, so a batched
//! step copies nothing per environment beyond the observation bytes themselves.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use pyo3::prelude::*;

mod advisor;
mod built;
mod env;
mod external;
mod minigrid;
mod reasoner;
mod train;

/// The native module `srdqn._srdqn`.
#[pymodule]
fn _srdqn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<built::BuiltEnv>()?;
    m.add_class::<env::DoorKey>()?;
    m.add_class::<env::OfficeWorld>()?;
    m.add_class::<env::MiniGridFamily>()?;
    m.add_class::<env::VecEnv>()?;
    m.add_class::<reasoner::Reasoner>()?;
    m.add_class::<minigrid::MiniGridFacts>()?;
    m.add_class::<advisor::Advisor>()?;
    m.add("AspError", m.py().get_type::<reasoner::AspError>())?;
    m.add_class::<train::Policy>()?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::eval_seed, m)?)?;
    m.add_function(wrap_pyfunction!(train::json_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(external::read_predicates, m)?)?;
    m.add("RunError", m.py().get_type::<train::RunError>())?;
    let config_error = m.py().get_type::<train::ConfigError>();
    // Every ConfigError has these, `None` unless the error knows them (instances set theirs).
    for attribute in ["key", "source", "line", "column"] {
        config_error.setattr(attribute, m.py().None())?;
    }
    m.add("ConfigError", config_error)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

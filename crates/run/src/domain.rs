//! Environment families as plug-ins: a [`Domain`] is everything the rest of the house needs to
//! know about one family — which `[env]` keys it reads and how they become its environment, its
//! feature map, its shipped rules and reward machine, how it is drawn, how Python makes it, and
//! how an optimal agent searches it — and [`with_domain`] is the **one** place that matches on
//! `[env] name`. Everything else is generic over `D: Domain`: [`crate::build()`] applies the
//! wrappers (stacked views, the object memory, a reward machine) once for every domain and
//! hands the concrete types to its visitor, so the per-step path keeps static dispatch.
//!
//! A new environment is: its module in `srdqn-env`, its feature map in `srdqn-advisor`, one
//! `impl Domain` (a file under `crates/run/src/domain/`), and its registration in this file
//! (a variant of [`EnvName`] and an arm of [`with_domain`]).

use std::fmt::Debug;

use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use srdqn_advisor::FeatureMap;
use srdqn_dqn::Augmentation;
use srdqn_env::{Environment, FrameStack, Labelled};

use crate::RunError;
use crate::build::{Render, Sources};
use crate::ceiling::{LayoutCeiling, Settings};
use crate::config::{AdvisorSection, EnvSection, RunConfig};

pub mod doorkey;
pub mod officeworld;

/// `[env] name`: the registered domains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EnvName {
    /// MiniGrid DoorKey ([`doorkey::DoorKeyDomain`]).
    Doorkey,
    /// OfficeWorld ([`officeworld::OfficeDomain`]).
    Officeworld,
}

/// Receives the domain a configuration names, as a type.
pub trait DomainVisitor {
    /// What the visitor returns.
    type Output;
    /// Uses domain `D`.
    fn visit<D: Domain>(self) -> Self::Output;
}

/// Hands `visitor` the domain `name` registers: the one match on environments.
pub fn with_domain<V: DomainVisitor>(name: EnvName, visitor: V) -> V::Output {
    match name {
        EnvName::Doorkey => visitor.visit::<doorkey::DoorKeyDomain>(),
        EnvName::Officeworld => visitor.visit::<officeworld::OfficeDomain>(),
    }
}

/// A keyword argument of one of the Python package's environment classes.
#[derive(Clone, Debug, PartialEq)]
pub enum PyValue {
    /// An integer.
    Int(i64),
    /// A string.
    Str(&'static str),
    /// `None`.
    None,
}

/// How the Python package makes a domain's environment: its class (`"doorkey"` →
/// `DoorKeyEnv`, `"officeworld"` → `OfficeWorldEnv`) and keyword arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct PythonEnv {
    /// The class's key.
    pub kind: &'static str,
    /// Its keyword arguments.
    pub kwargs: Vec<(&'static str, PyValue)>,
}

/// One environment family (see the module documentation).
pub trait Domain: 'static {
    /// `[env] name`.
    const NAME: &'static str;
    /// The environment's own configuration, checked.
    type Config: Clone + Debug + PartialEq;
    /// The environment.
    type Env: Environment + Labelled + Render + Augmentation + Clone + Send + 'static;
    /// Its feature map (state → facts).
    type Features: FeatureMap + Send + 'static;
    /// The observation with the object memory (`[env] object_memory`) over a stack of views:
    /// built by [`Domain::remember`]. A domain without MiniGrid-coded views names
    /// `FrameStack<Self::Env>` here and refuses.
    type Remembered: Environment + Render + Augmentation + Clone + Send + 'static;

    /// The section's keys as this domain's configuration; an error names the key (`[env]
    /// size: …`), including keys of other domains.
    fn config(section: &EnvSection) -> Result<Self::Config, String>;
    /// The environment of a configuration.
    fn env(config: &Self::Config) -> Result<Self::Env, String>;
    /// The feature map for an environment (fixed maps are read once here).
    fn features(env: &Self::Env) -> Self::Features;
    /// The rule sources of `[advisor]`: its files, or the shipped ones for the environment.
    fn rules(advisor: &AdvisorSection, env: &Self::Env) -> Result<Sources, RunError>;
    /// The shipped reward machine of the environment (and task): (path, text).
    fn default_machine(env: &Self::Env) -> (&'static str, &'static str);
    /// The object memory over a stack of views, or why this domain has none.
    fn remember(env: FrameStack<Self::Env>) -> Result<Self::Remembered, String>;
    /// How the Python package makes this environment.
    fn python_env(config: &Self::Config) -> Result<PythonEnv, String>;
    /// When the observation itself holds the task's progress (so that CRM's counterfactual
    /// machine states would contradict it), the `[env]` setting that makes it so, in words.
    fn progress_in_observation(_config: &Self::Config) -> Option<&'static str> {
        None
    }
    /// The ceiling of one layout: the optimal agent by breadth-first search over this domain's
    /// states ([`crate::ceiling`]).
    fn layout_ceiling(start: &Self::Env, settings: &Settings, rng: &mut Pcg64Mcg) -> LayoutCeiling;
}

/// An error for any domain-specific key of `section` set outside `keys`, naming it (the keys
/// every domain reads — `name`, `max_steps`, `frame_stack`, `object_memory` — are checked in
/// [`check`]).
pub fn only_keys(section: &EnvSection, name: &str, keys: &[&str]) -> Result<(), String> {
    let set = [
        ("size", section.size.is_some()),
        ("keys", section.keys.is_some()),
        ("actions", section.actions.is_some()),
        ("observation", section.observation.is_some()),
        ("task", section.task.is_some()),
        ("map", section.map.is_some()),
    ];
    match set.iter().find(|(key, on)| *on && !keys.contains(key)) {
        Some((key, _)) => Err(format!("[env] `{key}` does not apply to `{name}`")),
        None => Ok(()),
    }
}

/// Checks `[env]`: the keys every domain reads, the domain's own, and that its environment
/// builds.
pub fn check(section: &EnvSection) -> Result<(), String> {
    if section.max_steps == Some(0) {
        return Err("[env] max_steps: must be at least 1".into());
    }
    if let Some(k) = section.frame_stack
        && !(1..=srdqn_env::frame_stack::MAX_FRAMES).contains(&k)
    {
        return Err(format!(
            "[env] frame_stack: {k} is not in 1..={}",
            srdqn_env::frame_stack::MAX_FRAMES
        ));
    }
    struct Check<'a>(&'a EnvSection);
    impl DomainVisitor for Check<'_> {
        type Output = Result<(), String>;
        fn visit<D: Domain>(self) -> Self::Output {
            D::env(&D::config(self.0)?).map(|_| ())
        }
    }
    with_domain(section.name, Check(section))
}

/// The configuration's environment, checked, as its `Debug` text (to tell two apart).
pub fn describe(config: &RunConfig) -> Result<String, RunError> {
    struct Describe<'a>(&'a EnvSection);
    impl DomainVisitor for Describe<'_> {
        type Output = Result<String, String>;
        fn visit<D: Domain>(self) -> Self::Output {
            D::config(self.0).map(|c| format!("{c:?}"))
        }
    }
    with_domain(config.env.name, Describe(&config.env)).map_err(RunError::Config)
}

/// How the Python package makes the configuration's environment.
pub fn python_env(config: &RunConfig) -> Result<PythonEnv, RunError> {
    struct Python<'a>(&'a EnvSection);
    impl DomainVisitor for Python<'_> {
        type Output = Result<PythonEnv, String>;
        fn visit<D: Domain>(self) -> Self::Output {
            D::python_env(&D::config(self.0)?)
        }
    }
    with_domain(config.env.name, Python(&config.env)).map_err(RunError::Config)
}

/// The `[env]` setting, in words, under which the observation holds the task's progress
/// ([`Domain::progress_in_observation`]); `None` when it does not.
pub fn progress_in_observation(section: &EnvSection) -> Result<Option<&'static str>, String> {
    struct Progress<'a>(&'a EnvSection);
    impl DomainVisitor for Progress<'_> {
        type Output = Result<Option<&'static str>, String>;
        fn visit<D: Domain>(self) -> Self::Output {
            Ok(D::progress_in_observation(&D::config(self.0)?))
        }
    }
    with_domain(section.name, Progress(section))
}

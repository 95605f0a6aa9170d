//! Environment families as plug-ins: a [`Domain`] is everything the rest of the house needs to
//! know about one family — which `[env]` keys it reads and how they become its environment, its
//! feature map, its shipped rules and reward machine, how it is drawn, how Python makes it, and
//! how an optimal agent searches it — and [`with_domain`] is the **one** place that matches on
//! `[env] name`. Everything else is generic over `D: Domain`: [`crate::build()`] applies the
//! wrappers (stacked views, the object memory, a reward machine) once for every domain and
//! hands the concrete types to its visitor, so the per-step path keeps static dispatch.
//!
//! A new environment is: its module in `srdqn-env`, its feature map in `srdqn-advisor`, one
//! `impl Domain` with its typed `[env]` section (a file under `crates/run/src/domain/`), and its
//! registration in this file (a variant of [`EnvName`] and an arm of [`with_domain`]).

use std::fmt::Debug;
use std::marker::PhantomData;

use rand_pcg::Pcg64Mcg;
use serde::de::{DeserializeOwned, IntoDeserializer, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use srdqn_advisor::FeatureMap;
use srdqn_dqn::TrainingEnv;
use srdqn_env::{Environment, FrameStack, Labelled};

use crate::assemble::{Render, Sources};
use crate::ceiling::{LayoutCeiling, Settings};
use crate::config::{AdvisorSection, EnvSection, RunConfig};
use crate::{ConfigIssue, RunError};

pub mod doorkey;
pub mod external;
pub mod minigrid;
pub mod officeworld;

/// `[env] name`: the registered domains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EnvName {
    /// MiniGrid DoorKey ([`doorkey::DoorKeyDomain`]).
    Doorkey,
    /// OfficeWorld ([`officeworld::OfficeDomain`]).
    Officeworld,
    /// MiniGrid's key/door/box/ball family ([`minigrid::MiniGridDomain`]).
    Minigrid,
    /// The user's own environment, given at run time ([`external::ExternalDomain`]).
    External,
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
        EnvName::Minigrid => visitor.visit::<minigrid::MiniGridDomain>(),
        EnvName::External => visitor.visit::<external::ExternalDomain>(),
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
    /// Its `[env]` keys besides `name`, typed (serde, `deny_unknown_fields`, every key
    /// optional): a key of another domain, or a misspelt one, is an error naming it and the
    /// accepted ones, with its line and column.
    type Section: Serialize + DeserializeOwned;
    /// The environment's own configuration, checked.
    type Config: Clone + Debug + PartialEq;
    /// The environment.
    type Env: Environment + Labelled + Render + TrainingEnv + Clone + Send + 'static;
    /// Its feature map (state → facts).
    type Features: FeatureMap + Send + 'static;
    /// The observation with the object memory (`[agent.extensions] object_memory`) over a stack
    /// of views:
    /// built by [`Domain::remember`]. A domain without MiniGrid-coded views names
    /// `FrameStack<Self::Env>` here and refuses.
    type Remembered: Environment + Render + TrainingEnv + Clone + Send + 'static;

    /// The section as this domain's configuration, checked; an error names the key
    /// (`env.size`).
    fn config(section: &Self::Section) -> Result<Self::Config, ConfigIssue>;
    /// The configuration of an `[env]` table that names this domain.
    fn read_config(env: &EnvSection) -> Result<Self::Config, ConfigIssue> {
        Self::config(&section::<Self>(env)?)
    }
    /// The environment of a configuration.
    fn env(config: &Self::Config) -> Result<Self::Env, ConfigIssue>;
    /// Checks a configuration: by default, that its environment builds. (A domain whose
    /// environment is given at run time checks what it can without it.)
    fn check(config: &Self::Config) -> Result<(), ConfigIssue> {
        Self::env(config).map(drop)
    }
    /// Whether an optimal agent can search its states ([`Domain::layout_ceiling`]).
    const SEARCHABLE: bool = true;
    /// The feature map for an environment (fixed maps are read once here).
    fn features(env: &Self::Env) -> Self::Features;
    /// The rule sources of `[advisor]`: its files, or the shipped ones for the environment.
    fn rules(advisor: &AdvisorSection, env: &Self::Env) -> Result<Sources, RunError>;
    /// The shipped reward machine of the environment (and task): (path, text).
    fn default_machine(env: &Self::Env) -> (&'static str, &'static str);
    /// The object memory over a stack of views, or why this domain has none.
    fn remember(env: FrameStack<Self::Env>) -> Result<Self::Remembered, ConfigIssue>;
    /// How the Python package makes this environment.
    fn python_env(config: &Self::Config) -> Result<PythonEnv, ConfigIssue>;
    /// When the observation itself holds the task's progress (so that CRM's counterfactual
    /// machine states would contradict it), the `[env]` setting that makes it so, in words.
    fn progress_in_observation(_config: &Self::Config) -> Option<&'static str> {
        None
    }
    /// The ceiling of one layout: the optimal agent by breadth-first search over this domain's
    /// states ([`crate::ceiling`]).
    fn layout_ceiling(start: &Self::Env, settings: &Settings, rng: &mut Pcg64Mcg) -> LayoutCeiling;
    /// Keys added to the section after runs were recorded without them (see [`AddedKey`]).
    const ADDED_KEYS: &'static [AddedKey] = &[];
}

/// A key of a domain's section that runs recorded before it existed lack, where its default
/// does not reproduce them: a recorded `config.toml` without it reads as `before`
/// ([`crate::RunConfig::load_recorded`]), and every `config.toml` written since records it,
/// so that a user's file without it keeps meaning `default`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AddedKey {
    /// The key.
    pub key: &'static str,
    /// The value that reproduces the runs recorded without it.
    pub before: &'static str,
    /// Its default.
    pub default: &'static str,
}

/// The keys added to `name`'s section since runs were first recorded.
pub fn added_keys(name: EnvName) -> &'static [AddedKey] {
    struct Added;
    impl DomainVisitor for Added {
        type Output = &'static [AddedKey];
        fn visit<D: Domain>(self) -> Self::Output {
            D::ADDED_KEYS
        }
    }
    with_domain(name, Added)
}

/// The `[env]` keys that no domain's section holds: `name`, and the wrappers' keys of
/// configurations written before they moved to `[agent.extensions]`
/// ([`crate::config::RunConfig`] moves those).
pub const COMMON_ENV_KEYS: [&str; 3] = ["name", "frame_stack", "object_memory"];

/// Domain `D`'s typed section of `env`; an error names the key.
pub fn section<D: Domain + ?Sized>(env: &EnvSection) -> Result<D::Section, ConfigIssue> {
    let table = toml::Value::Table(env.keys.clone());
    Section::<D::Section>::deserialize(table)
        .map(|s| s.0)
        .map_err(|e| ConfigIssue::new(e.message().trim_end()).under("env"))
}

/// Checks `[env]` of a configuration file's text against the section of the domain it names,
/// so that an error carries the key's line and column (a table already read has none), and
/// names `name` (the file).
pub fn check_text(env: EnvName, text: &str, name: &str) -> Result<(), ConfigIssue> {
    struct Text<'a>(&'a str, &'a str);
    impl DomainVisitor for Text<'_> {
        type Output = Result<(), ConfigIssue>;
        fn visit<D: Domain>(self) -> Self::Output {
            #[derive(Deserialize)]
            struct File<S> {
                env: Section<S>,
            }
            toml::from_str::<File<D::Section>>(self.0)
                .map(|file| drop(file.env.0))
                .map_err(|e| ConfigIssue::from_toml(&e, self.1, Some(self.0)))
        }
    }
    with_domain(env, Text(text, name))
}

/// A domain's section read from an `[env]` table, the [`COMMON_ENV_KEYS`] passed over: the
/// other keys go to the section's own deserialiser as they come, so toml keeps their
/// positions in its errors (buffering them, as `#[serde(flatten)]` would, loses them).
struct Section<S>(S);

impl<'de, S: Deserialize<'de>> Deserialize<'de> for Section<S> {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        struct Table<S>(PhantomData<S>);
        impl<'de, S: Deserialize<'de>> Visitor<'de> for Table<S> {
            type Value = S;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("the [env] table")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<S, A::Error> {
                S::deserialize(serde::de::value::MapAccessDeserializer::new(PassOver(map)))
            }
        }
        d.deserialize_map(Table(PhantomData)).map(Section)
    }
}

/// A map without its [`COMMON_ENV_KEYS`].
struct PassOver<A>(A);

impl<'de, A: MapAccess<'de>> MapAccess<'de> for PassOver<A> {
    type Error = A::Error;
    fn next_key_seed<K: serde::de::DeserializeSeed<'de>>(
        &mut self,
        mut seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        loop {
            // The key is read through the map's own key deserialiser, so that an unknown key
            // is reported at its position.
            match self.0.next_key_seed(KeySeed(seed))? {
                None => return Ok(None),
                Some(Ok(key)) => return Ok(Some(key)),
                Some(Err(unused)) => {
                    self.0.next_value::<serde::de::IgnoredAny>()?;
                    seed = unused;
                }
            }
        }
    }
    fn next_value_seed<V: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, A::Error> {
        self.0.next_value_seed(seed)
    }
}

/// A key for the section's seed, or the seed back when the key is one of
/// [`COMMON_ENV_KEYS`].
struct KeySeed<K>(K);

impl<'de, K: serde::de::DeserializeSeed<'de>> serde::de::DeserializeSeed<'de> for KeySeed<K> {
    type Value = Result<K::Value, K>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let key = String::deserialize(d)?;
        if COMMON_ENV_KEYS.contains(&key.as_str()) {
            return Ok(Err(self.0));
        }
        self.0.deserialize(key.into_deserializer()).map(Ok)
    }
}

/// `env`'s keys in the order and form of its domain's section (defaults left out, but for the
/// [`AddedKey`]s, always recorded), or as written when they are not a valid section (the error
/// is reported elsewhere).
pub fn canonical_keys(env: &EnvSection) -> toml::Table {
    struct Canonical<'a>(&'a EnvSection);
    impl DomainVisitor for Canonical<'_> {
        type Output = Option<toml::Table>;
        fn visit<D: Domain>(self) -> Self::Output {
            let mut keys = toml::Table::try_from(section::<D>(self.0).ok()?).ok()?;
            for added in D::ADDED_KEYS {
                keys.entry(added.key)
                    .or_insert_with(|| toml::Value::String(added.default.into()));
            }
            Some(keys)
        }
    }
    with_domain(env.name, Canonical(env)).unwrap_or_else(|| env.keys.clone())
}

/// Checks `[env]`: the domain's section, and that its environment builds.
pub fn check(section: &EnvSection) -> Result<(), ConfigIssue> {
    struct Check<'a>(&'a EnvSection);
    impl DomainVisitor for Check<'_> {
        type Output = Result<(), ConfigIssue>;
        fn visit<D: Domain>(self) -> Self::Output {
            D::check(&D::read_config(self.0)?)
        }
    }
    with_domain(section.name, Check(section))
}

/// The configuration's environment, checked, as its `Debug` text (to tell two apart).
pub fn describe(config: &RunConfig) -> Result<String, RunError> {
    struct Describe<'a>(&'a EnvSection);
    impl DomainVisitor for Describe<'_> {
        type Output = Result<String, ConfigIssue>;
        fn visit<D: Domain>(self) -> Self::Output {
            D::read_config(self.0).map(|c| format!("{c:?}"))
        }
    }
    with_domain(config.env.name, Describe(&config.env)).map_err(RunError::Config)
}

/// How the Python package makes the configuration's environment.
pub fn python_env(config: &RunConfig) -> Result<PythonEnv, RunError> {
    struct Python<'a>(&'a EnvSection);
    impl DomainVisitor for Python<'_> {
        type Output = Result<PythonEnv, ConfigIssue>;
        fn visit<D: Domain>(self) -> Self::Output {
            D::python_env(&D::read_config(self.0)?)
        }
    }
    with_domain(config.env.name, Python(&config.env)).map_err(RunError::Config)
}

/// The `[env]` setting, in words, under which the observation holds the task's progress
/// ([`Domain::progress_in_observation`]); `None` when it does not.
pub fn progress_in_observation(section: &EnvSection) -> Result<Option<&'static str>, ConfigIssue> {
    struct Progress<'a>(&'a EnvSection);
    impl DomainVisitor for Progress<'_> {
        type Output = Result<Option<&'static str>, ConfigIssue>;
        fn visit<D: Domain>(self) -> Self::Output {
            Ok(D::progress_in_observation(&D::read_config(self.0)?))
        }
    }
    with_domain(section.name, Progress(section))
}

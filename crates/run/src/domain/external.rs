//! The user's own environment as a [`Domain`] (`[env] name = "external"`): an environment
//! given at run time — from Python, any Gymnasium environment — not built from the
//! configuration, with the facts its own feature map writes. The configuration records what
//! it was (`[env] id`); the environment itself comes from a provider that the caller installs
//! around the run ([`with_provider`]), and again to resume it.
//!
//! The world ([`ExternalWorld`]) steps and writes each state's facts into a slot that every
//! world of the run shares with the run's feature map ([`ExternalFeatures`]): one world steps
//! at a time, and the advisor is asked right after the world it advises has stepped. Facts name
//! the predicates the rules read ([`srdqn_advisor::read_predicates`]) by index; their constants
//! are interned in the reasoner as they first come.

use std::cell::RefCell;
use std::sync::{Arc, Mutex};

use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use srdqn_advisor::{AdvisorError, Facts, FeatureMap};
use srdqn_asp::{PredId, Reasoner, Sym, Symbols};
use srdqn_env::{EnvSpec, Environment, FrameStack, Labelled, PlainEnvironment, Proposition, Step};
use srdqn_render::Image;

use super::{Domain, PythonEnv};
use crate::assemble::{Render, Sources, read};
use crate::ceiling::{LayoutCeiling, Settings};
use crate::config::AdvisorSection;
use crate::{ConfigIssue, RunError};

/// One argument of a fact a world writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Term {
    /// An integer.
    Int(i32),
    /// A constant (`key_red`).
    Const(String),
}

/// The facts of the state a world is in: (index into [`ExternalWorld::inputs`], arguments).
#[derive(Clone, Debug, Default)]
pub struct FactSlot {
    /// The facts, in the order the user's map gave them.
    pub atoms: Vec<(usize, Vec<Term>)>,
}

/// The slot a run's worlds and its feature map share.
pub type SharedFacts = Arc<Mutex<FactSlot>>;

/// An environment given at run time: Gymnasium's API over observations of bytes, the facts of
/// each state in its [`SharedFacts`].
///
/// A world that fails (an exception in the user's environment or feature map) keeps the
/// failure for its caller, asks the run to stop (the run checkpoints at the episode's end),
/// and ends the episode: that step, and every step after, is truncated with the last good
/// observation and no reward.
pub trait ExternalWorld: Send {
    /// Observation and action spaces.
    fn spec(&self) -> &EnvSpec;
    /// `reset(seed)`, its observation into `obs`, its facts into the slot.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]);
    /// `step(action)`, its observation into `obs`, its facts into the slot.
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step;
    /// A second world of the same environment (evaluation episodes run on it), sharing the
    /// slot.
    fn duplicate(&self) -> Box<dyn ExternalWorld>;
    /// The predicates its facts name, as the rules read them (name, arity).
    fn inputs(&self) -> &'static [(&'static str, usize)];
    /// The slot its facts go to.
    fn facts(&self) -> SharedFacts;
    /// The state as text (the environment's own rendering), or nothing.
    fn render(&self) -> String {
        String::new()
    }
}

/// What makes the worlds of a run (each time the run builds its environment).
pub type Provider = std::rc::Rc<dyn Fn() -> Box<dyn ExternalWorld>>;

thread_local! {
    /// The provider of the run on this thread (see [`with_provider`]).
    static PROVIDER: RefCell<Option<Provider>> = const { RefCell::new(None) };
}

/// Runs `f` with `provider` making the worlds of `[env] name = "external"` runs on this
/// thread (a run builds its environment more than once: to check it, then to train).
pub fn with_provider<T>(provider: Provider, f: impl FnOnce() -> T) -> T {
    /// Puts back the provider that was there, also when `f` unwinds.
    struct Restore(Option<Provider>);
    impl Drop for Restore {
        fn drop(&mut self) {
            PROVIDER.with(|p| *p.borrow_mut() = self.0.take());
        }
    }
    let _restore = Restore(PROVIDER.with(|p| p.borrow_mut().replace(provider)));
    f()
}

fn provide() -> Option<Box<dyn ExternalWorld>> {
    // Cloned out first: the provider may build a run's environment itself.
    let provider = PROVIDER.with(|p| p.borrow().clone())?;
    Some(provider())
}

/// A world as an [`Environment`].
pub struct ExternalEnv {
    world: Box<dyn ExternalWorld>,
}

impl ExternalEnv {
    /// The environment over `world`.
    pub fn new(world: Box<dyn ExternalWorld>) -> ExternalEnv {
        ExternalEnv { world }
    }
}

impl Clone for ExternalEnv {
    fn clone(&self) -> Self {
        ExternalEnv {
            world: self.world.duplicate(),
        }
    }
}

impl Environment for ExternalEnv {
    fn spec(&self) -> &EnvSpec {
        self.world.spec()
    }
    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        self.world.reset(seed, obs);
    }
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        self.world.step(action, obs)
    }
}

impl PlainEnvironment for ExternalEnv {}

/// No propositions: a reward machine has nothing to read (`[reward_machine]` is refused).
impl Labelled for ExternalEnv {
    fn propositions(&self) -> &'static [Proposition] {
        &[]
    }
    fn labels(&self) -> u32 {
        0
    }
}

impl Render for ExternalEnv {
    fn render(&self) -> String {
        self.world.render()
    }
    /// A blank tile: the world draws itself only as text.
    fn picture(&self, _last_action: Option<usize>) -> Image {
        Image::new(32, 32, [0, 0, 0])
    }
    fn status(&self) -> String {
        String::new()
    }
}

/// The feature map of an external run: the facts the world put in the slot.
pub struct ExternalFeatures {
    slot: SharedFacts,
    inputs: &'static [(&'static str, usize)],
    preds: Vec<Option<PredId>>,
    /// Constants interned so far, by name (so that [`FeatureMap::write`], which has no symbol
    /// table, can write the facts whose constants the reasoner knows).
    known: std::collections::HashMap<String, Sym>,
    ints: std::collections::HashMap<i32, Sym>,
    args: Vec<Sym>,
}

impl ExternalFeatures {
    /// The map of the facts put in `slot`, which name `inputs` by index.
    pub fn new(slot: SharedFacts, inputs: &'static [(&'static str, usize)]) -> ExternalFeatures {
        ExternalFeatures {
            slot,
            inputs,
            preds: Vec::new(),
            known: Default::default(),
            ints: Default::default(),
            args: Vec::new(),
        }
    }

    fn add_all(&mut self, facts: &mut Facts, mut symbols: Option<&mut Symbols>) {
        let slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        for (index, terms) in &slot.atoms {
            let Some(&pred) = self.preds.get(*index) else {
                continue;
            };
            self.args.clear();
            let mut complete = true;
            for t in terms {
                let sym = match (t, symbols.as_deref_mut()) {
                    (Term::Int(v), Some(s)) => *self.ints.entry(*v).or_insert_with(|| s.int(*v)),
                    (Term::Const(c), Some(s)) => match self.known.get(c) {
                        Some(&sym) => sym,
                        None => {
                            let sym = s.constant(c);
                            self.known.insert(c.clone(), sym);
                            sym
                        }
                    },
                    (Term::Int(v), None) => match self.ints.get(v) {
                        Some(&sym) => sym,
                        None => {
                            complete = false;
                            break;
                        }
                    },
                    (Term::Const(c), None) => match self.known.get(c) {
                        Some(&sym) => sym,
                        None => {
                            complete = false;
                            break;
                        }
                    },
                };
                self.args.push(sym);
            }
            if complete {
                facts.add(pred, &self.args);
            }
        }
    }
}

impl FeatureMap for ExternalFeatures {
    fn inputs(&self) -> &'static [(&'static str, usize)] {
        self.inputs
    }
    fn check(&self, _spec: &EnvSpec) -> Result<(), AdvisorError> {
        Ok(())
    }
    fn bind(&mut self, reasoner: &mut Reasoner) -> Result<(), AdvisorError> {
        self.preds = self
            .inputs
            .iter()
            .map(|&(name, arity)| reasoner.predicate(name, arity))
            .collect();
        Ok(())
    }
    fn reset(&mut self) {}
    fn write(&mut self, _obs: &[u8], facts: &mut Facts) {
        self.add_all(facts, None);
    }
    fn write_interning(&mut self, _obs: &[u8], facts: &mut Facts, symbols: &mut Symbols) {
        self.add_all(facts, Some(symbols));
    }
    /// The user's map may read `info`, or parts of the observation the bytes leave out.
    fn facts_follow_obs(&self) -> bool {
        false
    }
}

/// The user's own environment.
pub struct ExternalDomain;

/// `[env]` of an external run: what the environment was, for the record.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExternalSection {
    /// The environment's Gymnasium id, or its class's name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
}

/// An external run's environment: its name.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalConfig {
    /// `[env] id`, or `external`.
    pub id: String,
}

const FROM_PYTHON: &str = "the environment of an external run is given when it runs: \
     srdqn.train(env=...) from Python (also to resume it)";

impl Domain for ExternalDomain {
    const NAME: &'static str = "external";
    const SEARCHABLE: bool = false;
    type Section = ExternalSection;
    type Config = ExternalConfig;
    type Env = ExternalEnv;
    type Features = ExternalFeatures;
    type Remembered = FrameStack<ExternalEnv>;

    fn config(section: &ExternalSection) -> Result<ExternalConfig, ConfigIssue> {
        Ok(ExternalConfig {
            id: section.id.clone().unwrap_or_else(|| "external".into()),
        })
    }

    /// Checked without its environment: it is given when the run runs.
    fn check(_config: &ExternalConfig) -> Result<(), ConfigIssue> {
        Ok(())
    }

    fn env(_config: &ExternalConfig) -> Result<ExternalEnv, ConfigIssue> {
        provide()
            .map(ExternalEnv::new)
            .ok_or_else(|| ConfigIssue::at_key("env.name", FROM_PYTHON))
    }

    fn features(env: &ExternalEnv) -> ExternalFeatures {
        ExternalFeatures::new(env.world.facts(), env.world.inputs())
    }

    /// The configured files: there are no shipped rules for the user's environment; the
    /// action map is optional (rules may derive `do(A)` themselves).
    fn rules(advisor: &AdvisorSection, _env: &ExternalEnv) -> Result<Sources, RunError> {
        let Some(policy) = &advisor.policy else {
            return Err(ConfigIssue::at_key(
                "advisor.policy",
                "the user's own environment has no shipped rules: name the rule files",
            )
            .into());
        };
        let mut sources = read(policy)?;
        if let Some(map) = &advisor.action_map {
            sources.extend(read(std::slice::from_ref(map))?);
        }
        Ok(sources)
    }

    /// Never used: a reward machine is refused for an external run (it reports no
    /// propositions).
    fn default_machine(_env: &ExternalEnv) -> (&'static str, &'static str) {
        ("<the external environment has no reward machine>", "")
    }

    fn remember(_env: FrameStack<ExternalEnv>) -> Result<Self::Remembered, ConfigIssue> {
        Err(ConfigIssue::at_key(
            "agent.extensions.object_memory",
            "the object memory reads MiniGrid-coded views; the user's environment is not known \
             to have them",
        ))
    }

    fn python_env(_config: &ExternalConfig) -> Result<PythonEnv, ConfigIssue> {
        Err(ConfigIssue::at_key(
            "env.name",
            "the environment of an external run is the user's own: make it as it was made \
             for training",
        ))
    }

    /// Never called: `SEARCHABLE` is false (an opaque world cannot be searched), and the
    /// ceiling refuses such a domain before it gets here.
    fn layout_ceiling(
        _start: &ExternalEnv,
        _settings: &Settings,
        _rng: &mut Pcg64Mcg,
    ) -> LayoutCeiling {
        LayoutCeiling::unsolvable()
    }
}

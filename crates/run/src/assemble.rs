//! One `build`: a configuration becomes the environment and the advisor it asks for. Every
//! consumer (training, evaluation, explanation, the overhead measurement, sweeps) goes
//! through [`build`]; the environment-specific parts come from the configuration's
//! [`crate::domain::Domain`], and the wrappers are applied here, once, for every
//! domain.
//!
//! The environment and the feature map stay concrete types, so the per-step path keeps static
//! dispatch: [`build`] hands them to a [`WithRun`] visitor, generic over both.

use std::path::PathBuf;

use srdqn_advisor::{Advisor, FeatureMap, Mode};
use srdqn_dqn::{RewardMachineEnv, RmOptions, Shaping, TrainingEnv};
use srdqn_env::{Environment, FrameStack, Labelled, ObjectMemory};
use srdqn_render::Image;
use srdqn_rm::RewardMachine;

use crate::config::{AdvisorSection, RewardMachineSection, RunConfig};
use crate::domain::{Domain, DomainVisitor};
use crate::{ConfigIssue, RunError};

/// The shipped reward machines of `machines/`, embedded: (path, text).
pub mod machines {
    /// MiniGrid's Unlock: key → the locked door opened.
    pub const MINIGRID_UNLOCK: (&str, &str) = (
        "machines/minigrid/unlock.txt",
        include_str!("../../../machines/minigrid/unlock.txt"),
    );
    /// MiniGrid's pickup tasks: key → the locked door opened → the mission's object.
    pub const MINIGRID_KEY_DOOR_TARGET: (&str, &str) = (
        "machines/minigrid/key_door_target.txt",
        include_str!("../../../machines/minigrid/key_door_target.txt"),
    );
    /// DoorKey: key → door → goal.
    pub const DOORKEY: (&str, &str) = (
        "machines/doorkey/key_door_goal.txt",
        include_str!("../../../machines/doorkey/key_door_goal.txt"),
    );
    /// OfficeWorld DeliverCoffee.
    pub const OFFICE_DELIVER_COFFEE: (&str, &str) = (
        "machines/officeworld/deliver_coffee.txt",
        include_str!("../../../machines/officeworld/deliver_coffee.txt"),
    );
    /// OfficeWorld DeliverMail.
    pub const OFFICE_DELIVER_MAIL: (&str, &str) = (
        "machines/officeworld/deliver_mail.txt",
        include_str!("../../../machines/officeworld/deliver_mail.txt"),
    );
    /// OfficeWorld DeliverCoffeeAndMail.
    pub const OFFICE_DELIVER_COFFEE_AND_MAIL: (&str, &str) = (
        "machines/officeworld/deliver_coffee_and_mail.txt",
        include_str!("../../../machines/officeworld/deliver_coffee_and_mail.txt"),
    );
    /// OfficeWorld PatrolAB.
    pub const OFFICE_PATROL_AB: (&str, &str) = (
        "machines/officeworld/patrol_ab.txt",
        include_str!("../../../machines/officeworld/patrol_ab.txt"),
    );
    /// OfficeWorld PatrolABC.
    pub const OFFICE_PATROL_ABC: (&str, &str) = (
        "machines/officeworld/patrol_abc.txt",
        include_str!("../../../machines/officeworld/patrol_abc.txt"),
    );
    /// OfficeWorld PatrolABCD.
    pub const OFFICE_PATROL_ABCD: (&str, &str) = (
        "machines/officeworld/patrol_abcd.txt",
        include_str!("../../../machines/officeworld/patrol_abcd.txt"),
    );
}

/// The machine a `[reward_machine]` section asks for: its file, or `default` (shipped).
pub fn load_machine(
    section: &RewardMachineSection,
    default: (&str, &str),
) -> Result<RewardMachine, RunError> {
    let machine = match &section.file {
        Some(path) => RewardMachine::from_file(path),
        None => RewardMachine::parse(&format!("{} (built in)", default.0), default.1)
            .map_err(Into::into),
    };
    machine.map_err(|e| ConfigIssue::at_key("reward_machine", e.to_string()).into())
}

/// Wraps `env` in its reward machine.
fn with_machine<E: Environment + Labelled>(
    env: E,
    section: &RewardMachineSection,
    default: (&str, &str),
    gamma: f64,
) -> Result<RewardMachineEnv<E>, RunError> {
    let machine = load_machine(section, default)?;
    let options = RmOptions {
        crm: section.crm,
        shaping: section.shaping.then_some(Shaping {
            rs_gamma: section.rs_gamma,
            gamma,
        }),
    };
    RewardMachineEnv::new(env, machine, options)
        .map_err(|e| ConfigIssue::at_key("reward_machine", e.to_string()).into())
}

impl<E: Render> Render for RewardMachineEnv<E> {
    fn render(&self) -> String {
        format!(
            "{}machine state: {}\n",
            self.inner().render(),
            self.machine_state()
        )
    }

    fn picture(&self, last_action: Option<usize>) -> Image {
        self.inner().picture(last_action)
    }

    fn status(&self) -> String {
        format!(
            "{}  machine {}",
            self.inner().status(),
            self.machine_state()
        )
    }

    fn stage(&self) -> String {
        format!("{}  machine {}", self.inner().stage(), self.machine_state())
    }
}

trait MachineState {
    fn machine_state(&self) -> String;
}

impl<E> MachineState for RewardMachineEnv<E> {
    fn machine_state(&self) -> String {
        match self.state() {
            Some(u) => self.machine().state_number(u).to_string(),
            None => "fell off".to_string(),
        }
    }
}

/// Draws an environment's current state: as text (MiniGrid-style letters) or as a picture
/// (`srdqn_render::scene`).
pub trait Render {
    /// The state, one line per grid row.
    fn render(&self) -> String;
    /// The state as a MiniGrid-style picture; `last_action` is where the agent's triangle
    /// points in a world without headings (OfficeWorld), ignored where the agent has one.
    fn picture(&self, last_action: Option<usize>) -> Image;
    /// One line on what the picture does not show (what the agent carries, task flags).
    fn status(&self) -> String;
    /// The stage of the task: [`Render::status`] without what merely tells episodes apart
    /// (DoorKey: the colours); `srdqn eval` counts its loops by it.
    fn stage(&self) -> String {
        self.status()
    }
}

/// Observation wrappers look like the world inside them.
macro_rules! render_as_inner {
    ($($wrapper:ident),*) => {$(
        impl<E: Environment + Render> Render for $wrapper<E> {
            fn render(&self) -> String {
                self.inner().render()
            }

            fn picture(&self, last_action: Option<usize>) -> Image {
                self.inner().picture(last_action)
            }

            fn status(&self) -> String {
                self.inner().status()
            }

            fn stage(&self) -> String {
                self.inner().stage()
            }
        }
    )*};
}

render_as_inner!(FrameStack, ObjectMemory);

/// What a built environment can do: step (Gymnasium's API, with what a reward machine adds:
/// [`TrainingEnv`]), be cloned for evaluation, be drawn, and move to a worker thread of a
/// sweep.
pub trait RunEnv: TrainingEnv + Clone + Render + Send + 'static {}
impl<E: TrainingEnv + Clone + Render + Send + 'static> RunEnv for E {}

/// Rule sources: (name, text), in the order the advisor reads them.
pub type Sources = Vec<(String, String)>;

/// A built run: the environment and, when asked for, the advisor.
pub struct Built<E, F: FeatureMap> {
    /// The training environment (clone it for evaluation).
    pub env: E,
    /// The advisor (`None`: plain DQN).
    pub advisor: Option<Advisor<F>>,
    /// Clingo-style notes on the rules (body atoms nothing defines, `do(c)` for no action):
    /// the caller shows them.
    pub notes: Vec<String>,
}

/// Receives a [`Built`] run with its concrete environment and feature map.
pub trait WithRun {
    /// What the visitor returns.
    type Output;
    /// Uses the built run.
    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output;
}

/// Which advisor to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdvisorUse {
    /// None: plain DQN whatever the configuration says (greedy evaluation of the network).
    Never,
    /// The one the configuration asks for: none without `[advisor]` or with mode `none`.
    AsConfigured,
    /// Always one: the configuration's `[advisor]`, or the domain's defaults, with the mode
    /// replaced if given (evaluation with advice, explanation, the overhead measurement).
    Always(Option<Mode>),
}

/// Builds the environment and the advisor `config` asks for and hands them to `visitor`: the
/// domain `[env] name` registers ([`crate::domain::with_domain`]), its environment with every
/// wrapper the configuration asks for, applied here once for every domain — a reward machine
/// (RM-DQN, no advisor), or a stack of views and the object memory — and its feature map.
pub fn build<V: WithRun>(
    config: &RunConfig,
    advisor: AdvisorUse,
    visitor: V,
) -> Result<V::Output, RunError> {
    // A configuration read from a file is checked already; one made in code may not be.
    config.validate()?;
    let section = match advisor {
        AdvisorUse::Never => None,
        AdvisorUse::AsConfigured => config.advisor.clone().filter(|_| config.guided()),
        AdvisorUse::Always(mode) => {
            let mut s = config.advisor.clone().unwrap_or_default();
            if let Some(mode) = mode {
                s.mode = mode;
            }
            Some(s)
        }
    };
    crate::domain::with_domain(
        config.env.name,
        BuildDomain {
            config,
            section,
            visitor,
        },
    )
}

/// [`build`] for one domain.
struct BuildDomain<'a, V> {
    config: &'a RunConfig,
    section: Option<AdvisorSection>,
    visitor: V,
}

impl<V: WithRun> DomainVisitor for BuildDomain<'_, V> {
    type Output = Result<V::Output, RunError>;

    fn visit<D: Domain>(self) -> Self::Output {
        let BuildDomain {
            config,
            section,
            visitor,
        } = self;
        let env = D::env(&D::read_config(&config.env)?)?;
        let extensions = &config.agent.extensions;
        if let Some(rm) = &config.reward_machine {
            if section.is_some() {
                return Err(
                    ConfigIssue::at_key("reward_machine", "an RM-DQN run has no advisor").into(),
                );
            }
            let default = D::default_machine(&env);
            let env = with_machine(env, rm, default, config.agent.gamma)?;
            return Ok(visitor.run(without_advisor::<_, D::Features>(env)));
        }
        // The feature map reads the front of the observation: the newest view of a stack.
        let features = D::features(&env);
        let sources = match &section {
            Some(s) => Some(D::rules(s, &env)?),
            None => None,
        };
        let frames = extensions.frame_stack;
        let stacked = |env| {
            FrameStack::new(env, frames)
                .map_err(|e| ConfigIssue::at_key("agent.extensions.frame_stack", e.to_string()))
        };
        if extensions.object_memory {
            // Always over a stack (of one frame, a copy, when not asked for), so that one more
            // environment type is compiled, not two.
            let env = D::remember(stacked(env)?)?;
            return Ok(visitor.run(with_sources(env, features, sources, &section)?));
        }
        if frames > 1 {
            let env = stacked(env)?;
            return Ok(visitor.run(with_sources(env, features, sources, &section)?));
        }
        Ok(visitor.run(with_sources(env, features, sources, &section)?))
    }
}

fn with_sources<E: Environment, F: FeatureMap>(
    env: E,
    features: F,
    sources: Option<Sources>,
    section: &Option<AdvisorSection>,
) -> Result<Built<E, F>, RunError> {
    match (section, sources) {
        (Some(s), Some(sources)) => with_advisor(env, features, sources, s),
        _ => Ok(without_advisor(env)),
    }
}

fn without_advisor<E, F: FeatureMap>(env: E) -> Built<E, F> {
    Built {
        env,
        advisor: None,
        notes: Vec::new(),
    }
}

fn with_advisor<E: Environment, F: FeatureMap>(
    env: E,
    features: F,
    sources: Sources,
    section: &AdvisorSection,
) -> Result<Built<E, F>, RunError> {
    let refs: Vec<(&str, &str)> = sources
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let mut advisor = Advisor::new(features, &refs, env.spec(), section.rho, section.mode)
        .map_err(|e| RunError::Rules(e.to_string()))?;
    advisor.set_memo(section.memo);
    advisor.set_rescale(section.rescale);
    // As clingo: a body atom nothing defines makes its rule dead — most often a typo, so say
    // where, and what the feature map does write; likewise `do(c)` for no action `c`.
    let mut notes: Vec<String> = advisor.diagnostics().map(|d| d.to_string()).collect();
    if !advisor.reasoner().infos().is_empty() {
        let inputs: Vec<String> = advisor
            .features()
            .inputs()
            .iter()
            .map(|(name, arity)| format!("{name}/{arity}"))
            .collect();
        notes.push(format!(
            "note: the feature map writes {}",
            inputs.join(", ")
        ));
    }
    Ok(Built {
        env,
        advisor: Some(advisor),
        notes,
    })
}

pub(crate) fn read(paths: &[PathBuf]) -> Result<Sources, RunError> {
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).map_err(|source| RunError::Io {
                path: p.clone(),
                action: "[advisor] cannot read",
                source,
            })?;
            Ok((p.display().to_string(), text))
        })
        .collect()
}

pub(crate) fn builtin(name: &str, text: &str) -> (String, String) {
    (format!("{name} (built in)"), text.to_string())
}

/// The policy and action-map sources: the configured files, or the shipped defaults.
pub(crate) fn sources(
    section: &AdvisorSection,
    default_policy: Result<(String, String), RunError>,
    default_map: (String, String),
) -> Result<Sources, RunError> {
    let mut all = match &section.policy {
        Some(paths) => read(paths)?,
        None => vec![default_policy?],
    };
    match &section.action_map {
        Some(path) => all.extend(read(std::slice::from_ref(path))?),
        None => all.push(default_map),
    }
    Ok(all)
}

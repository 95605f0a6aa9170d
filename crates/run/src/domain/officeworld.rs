//! OfficeWorld as a [`Domain`]: `[env] task`, `map` (`paper` or `random:SEED`),
//! `observation` (`flags` or `position`); the DeliverCoffee and VisitAB policies (shipped, or
//! the paper's as printed); each task's machine of `machines/officeworld/`.

use rand_pcg::Pcg64Mcg;
use srdqn_advisor::{OfficeFeatures, rules};
use srdqn_env::officeworld::{MapSource, OfficeObservation, OfficeTask};
use srdqn_env::{FrameStack, OfficeWorld, OfficeWorldConfig};
use srdqn_render::{Image, scene};

use serde::{Deserialize, Serialize};

use super::{Domain, PyValue, PythonEnv};
use crate::assemble::{Render, Sources, builtin, machines, sources};
use crate::ceiling::{self, LayoutCeiling, Settings};
use crate::config::{AdvisorSection, RuleSet};
use crate::{ConfigIssue, RunError};

/// OfficeWorld (Toro Icarte et al.; ISA's variant and maps).
pub struct OfficeDomain;

/// OfficeWorld's `[env]` keys, each optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OfficeSection {
    /// The task (default `DeliverCoffee`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task: Option<TaskName>,
    /// The map: `paper` (the default) or `random:SEED`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapName>,
    /// What the agent observes (default `flags`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observation: Option<OfficeObservationName>,
    /// The step limit (default 250).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u32>,
}

/// `[env] observation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OfficeObservationName {
    /// The position and the task's flags.
    Flags,
    /// The position alone.
    Position,
}

impl Domain for OfficeDomain {
    const NAME: &'static str = "officeworld";
    type Section = OfficeSection;
    type Config = OfficeWorldConfig;
    type Env = OfficeWorld;
    type Features = OfficeFeatures;
    type Remembered = FrameStack<OfficeWorld>;

    fn config(e: &OfficeSection) -> Result<OfficeWorldConfig, ConfigIssue> {
        if e.max_steps == Some(0) {
            return Err(ConfigIssue::at_key("env.max_steps", "must be at least 1"));
        }
        Ok(OfficeWorldConfig {
            task: e.task.map_or(OfficeTask::DeliverCoffee, |t| t.0),
            map: match e.map {
                None | Some(MapName::Paper) => MapSource::Paper,
                Some(MapName::Random(seed)) => MapSource::Random(seed),
            },
            observation: match e.observation {
                None | Some(OfficeObservationName::Flags) => OfficeObservation::PositionAndFlags,
                Some(OfficeObservationName::Position) => OfficeObservation::Position,
            },
            max_steps: e.max_steps.unwrap_or(250),
        })
    }

    fn env(config: &OfficeWorldConfig) -> Result<OfficeWorld, ConfigIssue> {
        OfficeWorld::new(config.clone()).map_err(|e| ConfigIssue::at_key("env.map", e.to_string()))
    }

    fn features(env: &OfficeWorld) -> OfficeFeatures {
        OfficeFeatures::new(env.map())
    }

    /// The configured files, or the built-in ones of `[advisor] rules` — the DeliverCoffee
    /// policy for the delivery tasks with coffee, VisitAB for PatrolAB and PatrolABC (the
    /// paper's transfers), and the action map; `shipped` from `rules/officeworld/`, `paper`
    /// from `rules/officeworld/paper/` (the paper's rules as printed).
    fn rules(advisor: &AdvisorSection, env: &OfficeWorld) -> Result<Sources, RunError> {
        office_sources(advisor, env.task())
    }

    fn default_machine(env: &OfficeWorld) -> (&'static str, &'static str) {
        match env.task() {
            OfficeTask::DeliverCoffee => machines::OFFICE_DELIVER_COFFEE,
            OfficeTask::DeliverMail => machines::OFFICE_DELIVER_MAIL,
            OfficeTask::DeliverCoffeeAndMail => machines::OFFICE_DELIVER_COFFEE_AND_MAIL,
            OfficeTask::PatrolAB => machines::OFFICE_PATROL_AB,
            OfficeTask::PatrolABC => machines::OFFICE_PATROL_ABC,
            OfficeTask::PatrolABCD => machines::OFFICE_PATROL_ABCD,
        }
    }

    fn remember(_env: FrameStack<OfficeWorld>) -> Result<Self::Remembered, ConfigIssue> {
        Err(ConfigIssue::at_key(
            "agent.extensions.object_memory",
            "OfficeWorld has no MiniGrid-coded view to remember",
        ))
    }

    fn python_env(c: &OfficeWorldConfig) -> Result<PythonEnv, ConfigIssue> {
        Ok(PythonEnv {
            kind: "officeworld",
            kwargs: vec![
                ("task", PyValue::Str(c.task.name())),
                (
                    "map",
                    match c.map {
                        MapSource::Paper => PyValue::None,
                        MapSource::Random(seed) => PyValue::Int(seed as i64),
                        MapSource::Given(_) => {
                            return Err(ConfigIssue::at_key(
                                "env.map",
                                "the run's OfficeWorld map is not the paper's or a random one",
                            ));
                        }
                    },
                ),
                (
                    "observation",
                    PyValue::Str(match c.observation {
                        OfficeObservation::PositionAndFlags => "position_and_flags",
                        OfficeObservation::Position => "position",
                    }),
                ),
                ("max_steps", PyValue::Int(i64::from(c.max_steps))),
            ],
        })
    }

    fn progress_in_observation(c: &OfficeWorldConfig) -> Option<&'static str> {
        (c.observation == OfficeObservation::PositionAndFlags).then_some(
            "[env] observation = \"flags\" (the task flags: coffee, mail, rooms visited); the \
             reference's RM-DQN observes the position alone (observation = \"position\")",
        )
    }

    fn layout_ceiling(
        start: &OfficeWorld,
        settings: &Settings,
        rng: &mut Pcg64Mcg,
    ) -> LayoutCeiling {
        ceiling::layout_ceiling(start, office_state, settings, rng)
    }
}

/// The OfficeWorld rule sources for `task` (see [`OfficeDomain::rules`]).
pub fn office_sources(section: &AdvisorSection, task: OfficeTask) -> Result<Sources, RunError> {
    let paper = section.rules == RuleSet::Paper;
    let (coffee, visit, map) = if paper {
        (
            builtin(
                "rules/officeworld/paper/deliver_coffee.lp",
                rules::paper::OFFICE_DELIVER_COFFEE,
            ),
            builtin(
                "rules/officeworld/paper/visit_ab.lp",
                rules::paper::OFFICE_VISIT_AB,
            ),
            builtin(
                "rules/officeworld/paper/action_map.lp",
                rules::paper::OFFICE_ACTION_MAP,
            ),
        )
    } else {
        (
            builtin(
                "rules/officeworld/deliver_coffee.lp",
                rules::OFFICE_DELIVER_COFFEE,
            ),
            builtin("rules/officeworld/visit_ab.lp", rules::OFFICE_VISIT_AB),
            builtin("rules/officeworld/action_map.lp", rules::OFFICE_ACTION_MAP),
        )
    };
    let policy = match task {
        OfficeTask::DeliverCoffee | OfficeTask::DeliverCoffeeAndMail => Ok(coffee),
        OfficeTask::PatrolAB | OfficeTask::PatrolABC => Ok(visit),
        other => Err(ConfigIssue::at_key(
            "advisor.policy",
            format!(
                "no built-in policy for {} (rules = \"{}\"): name one with \
                 `policy = [\"FILE.lp\"]`",
                other.name(),
                if paper { "paper" } else { "shipped" }
            ),
        )
        .into()),
    };
    sources(section, policy, map)
}

impl Render for OfficeWorld {
    fn render(&self) -> String {
        OfficeWorld::render(self)
    }

    fn picture(&self, last_action: Option<usize>) -> Image {
        scene::officeworld(
            self,
            last_action,
            scene::tile_for(srdqn_env::officeworld::WIDTH),
        )
    }

    fn status(&self) -> String {
        scene::officeworld_status(self)
    }
}

/// `[env] task` (OfficeWorld), by [`OfficeTask::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskName(pub OfficeTask);

impl Serialize for TaskName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0.name())
    }
}

impl<'de> Deserialize<'de> for TaskName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<TaskName, D::Error> {
        const NAMES: [&str; 6] = [
            OfficeTask::ALL[0].name(),
            OfficeTask::ALL[1].name(),
            OfficeTask::ALL[2].name(),
            OfficeTask::ALL[3].name(),
            OfficeTask::ALL[4].name(),
            OfficeTask::ALL[5].name(),
        ];
        let name = String::deserialize(d)?;
        OfficeTask::from_name(&name)
            .map(TaskName)
            .ok_or_else(|| serde::de::Error::unknown_variant(&name, &NAMES))
    }
}

/// `[env] map` (OfficeWorld): `paper` or `random:SEED`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapName {
    /// The paper's map.
    Paper,
    /// A random map with ISA's rules, from this seed.
    Random(u64),
}

impl Serialize for MapName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            MapName::Paper => s.serialize_str("paper"),
            MapName::Random(seed) => s.serialize_str(&format!("random:{seed}")),
        }
    }
}

impl<'de> Deserialize<'de> for MapName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<MapName, D::Error> {
        let name = String::deserialize(d)?;
        if name == "paper" {
            return Ok(MapName::Paper);
        }
        match name.strip_prefix("random:").map(str::parse::<u64>) {
            Some(Ok(seed)) => Ok(MapName::Random(seed)),
            _ => Err(serde::de::Error::invalid_value(
                serde::de::Unexpected::Str(&name),
                &"`paper` or `random:SEED`",
            )),
        }
    }
}

/// OfficeWorld's state apart from the step count: the position and the task flags (coffee,
/// mail, rooms A–D).
type OfficeState = ((usize, usize), bool, bool, [bool; 4]);

fn office_state(env: &OfficeWorld) -> OfficeState {
    (
        env.agent_pos(),
        env.has_coffee(),
        env.has_mail(),
        env.visited(),
    )
}

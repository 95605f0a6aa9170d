//! MiniGrid's key/door/box/ball family as a [`Domain`]: `[env] id` (one of MiniGrid's ids,
//! `MiniGrid-KeyCorridorS3R1-v0`), `actions`, `observation` (`mission`: the view and the
//! mission's cell, the default; `image`: MiniGrid's image alone), `max_steps`; the shipped
//! partial policies of `rules/minigrid/` read through `MiniGridFeatures`; a key → door →
//! target machine; the object memory over the view.

use rand_pcg::Pcg64Mcg;
use srdqn_advisor::{MiniGridFeatures, rules};
use srdqn_env::family::{FamilyObservation, MiniGridId};
use srdqn_env::minigrid::{self, Cell};
use srdqn_env::{ActionSet, Environment, FamilyEnv, FrameStack, ObjectMemory};
use srdqn_render::{Image, scene};

use serde::{Deserialize, Serialize};

use super::doorkey::ActionsName;
use super::{Domain, PyValue, PythonEnv};
use crate::assemble::{Render, Sources, builtin, machines, sources};
use crate::ceiling::{self, LayoutCeiling, Settings};
use crate::config::AdvisorSection;
use crate::{ConfigIssue, RunError};

/// MiniGrid's key/door/box/ball tasks (`srdqn_env::FamilyEnv`).
pub struct MiniGridDomain;

/// The family's `[env]` keys; `id` is needed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MiniGridSection {
    /// MiniGrid's id, e.g. `MiniGrid-Unlock-v0`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// The action set (default `minigrid`, all seven: the pickup tasks need `drop`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actions: Option<ActionsName>,
    /// What the agent observes (default `mission`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observation: Option<MiniGridObservation>,
    /// The step limit (default MiniGrid's for the id).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u32>,
}

/// `[env] observation` of the family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MiniGridObservation {
    /// The 7×7 view, then the mission as a 50th cell (`[50, 3]`): what the feature map reads
    /// the mission from, and what the network sees too.
    Mission,
    /// MiniGrid's image alone (`[7, 7, 3]`); the advisor then cannot read the mission.
    Image,
}

/// A family environment's configuration, checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MiniGridConfig {
    /// The id.
    pub id: MiniGridId,
    /// The actions.
    pub actions: ActionSet,
    /// The observation.
    pub observation: FamilyObservation,
    /// The step limit, where not MiniGrid's.
    pub max_steps: Option<u32>,
}

impl Domain for MiniGridDomain {
    const NAME: &'static str = "minigrid";
    type Section = MiniGridSection;
    type Config = MiniGridConfig;
    type Env = FamilyEnv;
    type Features = MiniGridFeatures;
    type Remembered = ObjectMemory<FrameStack<FamilyEnv>>;

    fn config(e: &MiniGridSection) -> Result<MiniGridConfig, ConfigIssue> {
        let names = || {
            MiniGridId::ALL
                .iter()
                .map(|id| id.name())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let id = match &e.id {
            None => {
                return Err(ConfigIssue::at_key(
                    "env.id",
                    format!("name the task: one of {}", names()),
                ));
            }
            Some(name) => MiniGridId::from_name(name).map_err(|_| {
                ConfigIssue::at_key("env.id", format!("`{name}` is not one of {}", names()))
            })?,
        };
        if e.max_steps == Some(0) {
            return Err(ConfigIssue::at_key("env.max_steps", "must be at least 1"));
        }
        Ok(MiniGridConfig {
            id,
            actions: match e.actions {
                None | Some(ActionsName::Minigrid) => ActionSet::Minigrid,
                Some(ActionsName::Paper) => ActionSet::Paper,
            },
            observation: match e.observation {
                None | Some(MiniGridObservation::Mission) => FamilyObservation::ImageAndMission,
                Some(MiniGridObservation::Image) => FamilyObservation::Image,
            },
            max_steps: e.max_steps,
        })
    }

    fn env(c: &MiniGridConfig) -> Result<FamilyEnv, ConfigIssue> {
        let env = FamilyEnv::with_actions(c.id, c.actions).with_observation(c.observation);
        Ok(match c.max_steps {
            Some(m) => env.with_max_steps(m),
            None => env,
        })
    }

    fn features(env: &FamilyEnv) -> MiniGridFeatures {
        if env.observation() == FamilyObservation::ImageAndMission {
            MiniGridFeatures::with_mission()
        } else {
            MiniGridFeatures::new()
        }
    }

    /// The configured files, or the shipped policy of the task (`rules/minigrid/unlock.lp`
    /// for Unlock, `keycorridor.lp` for the KeyCorridors, `pickup.lp` for the other pickup
    /// tasks) with DoorKey's action map.
    fn rules(advisor: &AdvisorSection, env: &FamilyEnv) -> Result<Sources, RunError> {
        let policy = match env.id() {
            MiniGridId::Unlock => Ok(builtin("rules/minigrid/unlock.lp", rules::MINIGRID_UNLOCK)),
            MiniGridId::KeyCorridorS3R1
            | MiniGridId::KeyCorridorS3R2
            | MiniGridId::KeyCorridorS3R3
            | MiniGridId::KeyCorridorS4R3
            | MiniGridId::KeyCorridorS5R3
            | MiniGridId::KeyCorridorS6R3 => Ok(builtin(
                "rules/minigrid/keycorridor.lp",
                rules::MINIGRID_KEYCORRIDOR,
            )),
            MiniGridId::UnlockPickup
            | MiniGridId::BlockedUnlockPickup
            | MiniGridId::ObstructedMaze1Dl
            | MiniGridId::ObstructedMaze1Dlh
            | MiniGridId::ObstructedMaze1Dlhb => {
                Ok(builtin("rules/minigrid/pickup.lp", rules::MINIGRID_PICKUP))
            }
        };
        sources(
            advisor,
            policy,
            builtin("rules/doorkey/action_map.lp", rules::DOORKEY_ACTION_MAP),
        )
    }

    fn default_machine(env: &FamilyEnv) -> (&'static str, &'static str) {
        match env.id() {
            MiniGridId::Unlock => machines::MINIGRID_UNLOCK,
            _ => machines::MINIGRID_KEY_DOOR_TARGET,
        }
    }

    fn remember(env: FrameStack<FamilyEnv>) -> Result<Self::Remembered, ConfigIssue> {
        let view_cells = env.inner().spec().obs_len() / 3;
        ObjectMemory::new(env, view_cells)
            .map_err(|e| ConfigIssue::at_key("agent.extensions.object_memory", e.to_string()))
    }

    fn python_env(c: &MiniGridConfig) -> Result<PythonEnv, ConfigIssue> {
        // The package's class observes MiniGrid's image (and its mission as text), at
        // MiniGrid's step limit; a run of another form is played through its RunEnv.
        let other = if c.observation == FamilyObservation::ImageAndMission {
            Some("env.observation")
        } else if c.max_steps.is_some() {
            Some("env.max_steps")
        } else {
            None
        };
        if let Some(key) = other {
            return Err(ConfigIssue::at_key(
                key,
                "the Python class observes MiniGrid's image at MiniGrid's step limit; use the \
                 run's own environment (Policy.make_env)",
            ));
        }
        Ok(PythonEnv {
            kind: "minigrid_family",
            kwargs: vec![
                ("env_id", PyValue::Str(c.id.name())),
                (
                    "actions",
                    PyValue::Str(match c.actions {
                        ActionSet::Minigrid => "minigrid",
                        ActionSet::Paper => "paper",
                    }),
                ),
            ],
        })
    }

    fn layout_ceiling(start: &FamilyEnv, settings: &Settings, rng: &mut Pcg64Mcg) -> LayoutCeiling {
        ceiling::layout_ceiling(start, family_state, settings, rng)
    }
}

/// A family state apart from the step count: the pose, the carried object with its identity,
/// and every cell with its object's identity (drop can put an object anywhere, and success
/// is the identity of the object picked up).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct FamilyState {
    pos: (usize, usize),
    dir: u8,
    carrying: (Option<Cell>, u32),
    cells: Vec<(Cell, u32)>,
}

fn family_state(env: &FamilyEnv) -> FamilyState {
    let cells = (0..env.height() as i64)
        .flat_map(|y| (0..env.width() as i64).map(move |x| (x, y)))
        .map(|(x, y)| (env.cell(x, y), u32::from(env.object_id(x, y))))
        .collect();
    FamilyState {
        pos: env.agent_pos(),
        dir: env.agent_dir(),
        carrying: (env.carrying(), u32::from(env.carrying_id())),
        cells,
    }
}

impl Render for FamilyEnv {
    fn render(&self) -> String {
        FamilyEnv::render(self)
    }

    fn picture(&self, _last_action: Option<usize>) -> Image {
        scene::minigrid_picture(
            (self.width(), self.height()),
            |x, y| self.cell(x, y),
            self.agent_pos(),
            self.agent_dir(),
            scene::tile_for(self.width().max(self.height())),
        )
    }

    /// What the agent carries, and the mission: `carrying yellow key; pick up the blue ball`.
    fn status(&self) -> String {
        format!("{}; {}", scene::carried(self.carrying()), self.mission())
    }

    /// The status without colours: `carrying a key, a door locked`.
    fn stage(&self) -> String {
        let carried = match self.carrying() {
            Some(c) => format!(
                "carrying a {}",
                minigrid::OBJECT_NAMES
                    .get(c.object as usize)
                    .unwrap_or(&"?")
            ),
            None => "carrying nothing".into(),
        };
        let locked = (0..self.height() as i64)
            .flat_map(|y| (0..self.width() as i64).map(move |x| (x, y)))
            .map(|(x, y)| self.cell(x, y))
            .any(|c| c.object == minigrid::DOOR && c.state == minigrid::LOCKED);
        format!(
            "{carried}, {}",
            if locked {
                "a door locked"
            } else {
                "no door locked"
            }
        )
    }
}

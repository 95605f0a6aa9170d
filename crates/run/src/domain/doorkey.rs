//! MiniGrid DoorKey as a [`Domain`]: `[env] size`, `keys`, `actions`, `observation`
//! (`partial` or `full`); the paper's DoorKey rules; the key → door → goal machine; the object
//! memory over its MiniGrid-coded view.

use rand_pcg::Pcg64Mcg;
use srdqn_advisor::{DoorKeyFeatures, rules};
use srdqn_env::doorkey::DoorKeyError;
use srdqn_env::minigrid::{Action, Cell, DOOR};
use srdqn_env::{
    ActionSet, DoorKey, DoorKeyConfig, Environment, FrameStack, Layouts, ObjectMemory, Observation,
};
use srdqn_render::{Image, scene};

use serde::{Deserialize, Serialize};

use super::{AddedKey, Domain, PyValue, PythonEnv};
use crate::assemble::{Render, Sources, builtin, machines, sources};
use crate::ceiling::{self, LayoutCeiling, Settings};
use crate::config::{AdvisorSection, MAX_DOORKEY_SIZE};
use crate::{ConfigIssue, RunError};

/// MiniGrid DoorKey (one key, or several of distinct colours).
pub struct DoorKeyDomain;

/// DoorKey's `[env]` keys, each optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoorKeySection {
    /// The grid's side, walls included (5 to 64; default 8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size: Option<usize>,
    /// The number of keys (1 to 6; default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub keys: Option<usize>,
    /// The action set (default `paper`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actions: Option<ActionsName>,
    /// What the agent observes (default `partial`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observation: Option<DoorKeyObservation>,
    /// The step limit (default MiniGrid's 10·size²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u32>,
    /// Where the layouts come from (default `minigrid`: with one key, the layout MiniGrid
    /// builds for the same seed; `srdqn`: srdqn's own generator, as runs recorded before).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layouts: Option<LayoutsName>,
}

/// `[env] layouts`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LayoutsName {
    /// MiniGrid's (NumPy's generator) for one key.
    Minigrid,
    /// srdqn's generator for every layout.
    Srdqn,
}

/// `[env] actions`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionsName {
    /// The paper's five actions.
    Paper,
    /// MiniGrid's seven.
    Minigrid,
}

/// `[env] observation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DoorKeyObservation {
    /// The 7×7 egocentric view.
    Partial,
    /// The whole grid (`FullyObsWrapper`).
    Full,
}

impl Domain for DoorKeyDomain {
    const NAME: &'static str = "doorkey";
    type Section = DoorKeySection;
    type Config = DoorKeyConfig;
    type Env = DoorKey;
    type Features = DoorKeyFeatures;
    type Remembered = ObjectMemory<FrameStack<DoorKey>>;
    /// Runs recorded before `layouts` existed drew every layout from srdqn's generator.
    const ADDED_KEYS: &'static [AddedKey] = &[AddedKey {
        key: "layouts",
        before: "srdqn",
        default: "minigrid",
    }];

    fn config(e: &DoorKeySection) -> Result<DoorKeyConfig, ConfigIssue> {
        if e.max_steps == Some(0) {
            return Err(ConfigIssue::at_key("env.max_steps", "must be at least 1"));
        }
        let size = e.size.unwrap_or(8);
        if size > MAX_DOORKEY_SIZE {
            return Err(ConfigIssue::at_key(
                "env.size",
                format!("{size} is above the largest DoorKey side, {MAX_DOORKEY_SIZE}"),
            ));
        }
        Ok(DoorKeyConfig {
            size,
            n_keys: e.keys.unwrap_or(1),
            actions: match e.actions {
                None | Some(ActionsName::Paper) => ActionSet::Paper,
                Some(ActionsName::Minigrid) => ActionSet::Minigrid,
            },
            observation: match e.observation {
                None | Some(DoorKeyObservation::Partial) => Observation::Partial,
                Some(DoorKeyObservation::Full) => Observation::Full,
            },
            max_steps: e.max_steps,
            layouts: match e.layouts {
                None | Some(LayoutsName::Minigrid) => Layouts::MiniGrid,
                Some(LayoutsName::Srdqn) => Layouts::Srdqn,
            },
        })
    }

    fn env(config: &DoorKeyConfig) -> Result<DoorKey, ConfigIssue> {
        DoorKey::new(config.clone()).map_err(|e| {
            let key = match e {
                DoorKeyError::TooSmall { .. } | DoorKeyError::TooLarge { .. } => "env.size",
                DoorKeyError::NoKeys | DoorKeyError::TooManyKeys { .. } => "env.keys",
                _ => "env",
            };
            ConfigIssue::at_key(key, e.to_string())
        })
    }

    fn features(_env: &DoorKey) -> DoorKeyFeatures {
        DoorKeyFeatures::new()
    }

    /// The configured files, or the shipped defaults (the paper's policy, learned on 5x5 with
    /// one key).
    fn rules(advisor: &AdvisorSection, _env: &DoorKey) -> Result<Sources, RunError> {
        sources(
            advisor,
            Ok(builtin("rules/doorkey/policy.lp", rules::DOORKEY_POLICY)),
            builtin("rules/doorkey/action_map.lp", rules::DOORKEY_ACTION_MAP),
        )
    }

    fn default_machine(_env: &DoorKey) -> (&'static str, &'static str) {
        machines::DOORKEY
    }

    fn remember(env: FrameStack<DoorKey>) -> Result<Self::Remembered, ConfigIssue> {
        const KEY: &str = "agent.extensions.object_memory";
        if env.inner().config().observation == Observation::Full {
            return Err(ConfigIssue::at_key(
                KEY,
                "the full observation already shows every object; remember objects of the \
                 `partial` view",
            ));
        }
        let view_cells = env.inner().spec().obs_len() / 3;
        ObjectMemory::new(env, view_cells).map_err(|e| ConfigIssue::at_key(KEY, e.to_string()))
    }

    fn python_env(c: &DoorKeyConfig) -> Result<PythonEnv, ConfigIssue> {
        Ok(PythonEnv {
            kind: "doorkey",
            kwargs: vec![
                ("size", PyValue::Int(c.size as i64)),
                ("n_keys", PyValue::Int(c.n_keys as i64)),
                (
                    "actions",
                    PyValue::Str(match c.actions {
                        ActionSet::Minigrid => "minigrid",
                        ActionSet::Paper => "paper",
                    }),
                ),
                (
                    "observation",
                    PyValue::Str(match c.observation {
                        Observation::Partial => "partial",
                        Observation::Full => "full",
                    }),
                ),
                (
                    "max_steps",
                    c.max_steps
                        .map_or(PyValue::None, |m| PyValue::Int(m as i64)),
                ),
                (
                    "layouts",
                    PyValue::Str(match c.layouts {
                        Layouts::MiniGrid => "minigrid",
                        Layouts::Srdqn => "srdqn",
                    }),
                ),
            ],
        })
    }

    fn layout_ceiling(start: &DoorKey, settings: &Settings, rng: &mut Pcg64Mcg) -> LayoutCeiling {
        doorkey_ceiling(start, settings, rng)
    }
}

impl Render for DoorKey {
    fn render(&self) -> String {
        DoorKey::render(self)
    }

    fn picture(&self, _last_action: Option<usize>) -> Image {
        scene::doorkey(self, scene::tile_for(self.width().max(self.height())))
    }

    fn status(&self) -> String {
        scene::doorkey_status(self)
    }

    fn stage(&self) -> String {
        scene::doorkey_stage(self)
    }
}

/// [`ceiling::layout_ceiling`] of a DoorKey layout.
pub(crate) fn doorkey_ceiling(
    start: &DoorKey,
    settings: &Settings,
    rng: &mut Pcg64Mcg,
) -> LayoutCeiling {
    let grid = DoorKeyGrid::new(start);
    ceiling::layout_ceiling(start, |e| grid.state(e), settings, rng)
}

/// DoorKey's state apart from the step count: the agent's pose, what it carries and the grid.
/// The grid is kept as the cells that differ from the layout's start (`(y·width + x, cell)`),
/// which tells the grids of one layout apart as the whole grid would, at a fraction of the
/// hashing.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct DoorKeyState {
    pos: (usize, usize),
    dir: u8,
    carrying: Option<Cell>,
    changed: Vec<(u32, Cell)>,
}

/// The cells of a DoorKey layout that its actions can change, with their start content.
/// MiniGrid's actions write only the cell in front of the agent, in three ways
/// (`DoorKey::step_minigrid`): pickup empties a cell holding a pickable object, toggle changes
/// a door's state, drop puts the carried object on an empty cell. Without drop (the paper's
/// action set) only the start's pickable objects and doors can ever change, so only they are
/// compared; with it, every cell is.
pub(crate) struct DoorKeyGrid {
    watched: Vec<(u32, Cell)>,
}

impl DoorKeyGrid {
    pub(crate) fn new(start: &DoorKey) -> DoorKeyGrid {
        let can_drop = start.config().actions.actions().contains(&Action::Drop);
        let watched = start
            .layout()
            .cells
            .into_iter()
            .enumerate()
            .filter(|(_, cell)| can_drop || cell.can_pickup() || cell.object == DOOR)
            .map(|(i, cell)| (i as u32, cell))
            .collect();
        DoorKeyGrid { watched }
    }

    pub(crate) fn state(&self, env: &DoorKey) -> DoorKeyState {
        let width = env.width() as u32;
        let changed = self
            .watched
            .iter()
            .filter_map(|&(i, start)| {
                let now = env.cell((i % width) as i64, (i / width) as i64);
                (now != start).then_some((i, now))
            })
            .collect();
        DoorKeyState {
            pos: env.agent_pos(),
            dir: env.agent_dir(),
            carrying: env.carrying(),
            changed,
        }
    }
}

//! MiniGrid DoorKey as a [`Domain`]: `[env] size`, `keys`, `actions`, `observation`
//! (`partial` or `full`); the paper's DoorKey rules; the key → door → goal machine; the object
//! memory over its MiniGrid-coded view.

use rand_pcg::Pcg64Mcg;
use srdqn_advisor::{DoorKeyFeatures, rules};
use srdqn_env::{
    ActionSet, DoorKey, DoorKeyConfig, Environment, FrameStack, ObjectMemory, Observation,
};
use srdqn_render::{Image, scene};

use super::{Domain, PyValue, PythonEnv, only_keys};
use crate::RunError;
use crate::build::{Render, Sources, builtin, machines, sources};
use crate::ceiling::{self, LayoutCeiling, Settings};
use crate::config::{
    ActionsName, AdvisorSection, EnvSection, MAX_DOORKEY_SIZE, ObservationName, observation_name,
};

/// MiniGrid DoorKey (one key, or several of distinct colours).
pub struct DoorKeyDomain;

impl Domain for DoorKeyDomain {
    const NAME: &'static str = "doorkey";
    type Config = DoorKeyConfig;
    type Env = DoorKey;
    type Features = DoorKeyFeatures;
    type Remembered = ObjectMemory<FrameStack<DoorKey>>;

    fn config(e: &EnvSection) -> Result<DoorKeyConfig, String> {
        only_keys(e, Self::NAME, &["size", "keys", "actions", "observation"])?;
        let observation = match e.observation {
            None | Some(ObservationName::Partial) => Observation::Partial,
            Some(ObservationName::Full) => Observation::Full,
            Some(other) => {
                return Err(format!(
                    "[env] observation: `{}` is not `partial` or `full`",
                    observation_name(other)
                ));
            }
        };
        if e.object_memory == Some(true) && observation == Observation::Full {
            return Err(
                "[env] object_memory: the full observation already shows every object; \
                 remember objects of the `partial` view"
                    .into(),
            );
        }
        let size = e.size.unwrap_or(8);
        if size > MAX_DOORKEY_SIZE {
            return Err(format!(
                "[env] size: {size} is above the largest DoorKey side, {MAX_DOORKEY_SIZE}"
            ));
        }
        Ok(DoorKeyConfig {
            size,
            n_keys: e.keys.unwrap_or(1),
            actions: match e.actions {
                None | Some(ActionsName::Paper) => ActionSet::Paper,
                Some(ActionsName::Minigrid) => ActionSet::Minigrid,
            },
            observation,
            max_steps: e.max_steps,
        })
    }

    fn env(config: &DoorKeyConfig) -> Result<DoorKey, String> {
        DoorKey::new(config.clone()).map_err(|e| format!("[env] {e}"))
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

    fn remember(env: FrameStack<DoorKey>) -> Result<Self::Remembered, String> {
        let view_cells = env.inner().spec().obs_len() / 3;
        ObjectMemory::new(env, view_cells).map_err(|e| format!("[env] object_memory: {e}"))
    }

    fn python_env(c: &DoorKeyConfig) -> Result<PythonEnv, String> {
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
            ],
        })
    }

    fn layout_ceiling(start: &DoorKey, settings: &Settings, rng: &mut Pcg64Mcg) -> LayoutCeiling {
        ceiling::doorkey_ceiling(start, settings, rng)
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

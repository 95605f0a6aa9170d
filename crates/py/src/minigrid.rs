//! MiniGrid's feature map as a Python callable: `MiniGridFacts`, the facts of a `minigrid`
//! package observation (`image`, `mission`) as `srdqn_advisor::MiniGridFeatures` writes them
//! for the same state, so that rules written against `docs/minigrid-facts.md` advise a
//! MiniGrid environment made with `gym.make` exactly as they advise ours.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use srdqn_advisor::{Facts, FeatureMap, MiniGridFeatures};
use srdqn_asp::{Program, Reasoner};

/// MiniGrid's colour names, by code (`COLOR_TO_IDX`).
const COLORS: [&str; 6] = ["red", "green", "blue", "purple", "yellow", "grey"];

/// The three mission bytes `[verb, object, colour]` of a mission string, or `None` for a
/// mission the family's map does not read (DoorKey's). "open the door" names no colour: it is
/// `door_colour`, the colour of the locked door once one is in view (Unlock has one door).
fn mission_bytes(text: &str, door_colour: Option<u8>) -> Option<[u8; 3]> {
    if text == "open the door" {
        return door_colour.map(|c| [MiniGridFeatures::VERB_OPEN, srdqn_env::minigrid::DOOR, c]);
    }
    let rest = text.strip_prefix("pick up the ")?;
    let (colour, object) = rest.split_once(' ')?;
    let colour = COLORS.iter().position(|c| *c == colour)? as u8;
    let object = match object {
        "box" => srdqn_env::minigrid::BOX,
        "ball" => srdqn_env::minigrid::BALL,
        "key" => srdqn_env::minigrid::KEY,
        _ => return None,
    };
    Some([MiniGridFeatures::VERB_PICK_UP, object, colour])
}

/// The facts of MiniGrid observations, as `MiniGridFeatures` writes them (with the mission).
///
/// Call it as ``facts(obs, info)`` on an observation of a ``minigrid`` environment (a dict with
/// ``image``, a (7, 7, 3) uint8 array, and ``mission``): it returns the state's facts as
/// strings (``"key(key_red)"``), the static ``color/2`` facts included, and updates the
/// episode memory (``seen``, ``seen_locked``, ``unlocked``); ``reset()`` clears it (the
/// learner calls it at each episode start).
#[pyclass(module = "srdqn._srdqn")]
pub struct MiniGridFacts {
    with_mission: MiniGridFeatures,
    view_only: MiniGridFeatures,
    /// Interns the facts' symbols, to print them.
    reasoner: Reasoner,
    facts: Facts,
    obs: Vec<u8>,
    /// The static facts, one string each.
    statics: Vec<String>,
    /// The colour of the locked door seen in this episode ("open the door").
    door_colour: Option<u8>,
}

fn advisor_error(e: srdqn_advisor::AdvisorError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymethods]
impl MiniGridFacts {
    #[new]
    fn new() -> PyResult<Self> {
        let mut with_mission = MiniGridFeatures::with_mission();
        let mut view_only = MiniGridFeatures::new();
        let program =
            Program::parse_str("<facts>", "").map_err(|e| PyValueError::new_err(e.to_string()))?;
        let mut reasoner = Reasoner::new(&program, with_mission.inputs())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        with_mission.bind(&mut reasoner).map_err(advisor_error)?;
        view_only.bind(&mut reasoner).map_err(advisor_error)?;
        let statics = with_mission
            .static_facts()
            .lines()
            .map(|l| l.trim_end_matches('.').to_string())
            .filter(|l| !l.is_empty())
            .collect();
        Ok(MiniGridFacts {
            with_mission,
            view_only,
            reasoner,
            facts: Facts::default(),
            obs: vec![0; MiniGridFeatures::MISSION_AT + MiniGridFeatures::MISSION_LEN],
            statics,
            door_colour: None,
        })
    }

    /// A new episode: forgets what the last one showed.
    fn reset(&mut self) {
        self.with_mission.reset();
        self.view_only.reset();
        self.door_colour = None;
    }

    /// A fresh map (no episode memory): what each environment of a run gets.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::new()
    }

    /// The facts of ``obs`` (``info`` is not read).
    #[pyo3(signature = (obs, info = None))]
    fn __call__(
        &mut self,
        obs: &Bound<'_, PyAny>,
        info: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<String>> {
        let _ = info;
        let dict = obs.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err("a MiniGrid observation: a dict with `image` and `mission`")
        })?;
        let image = dict
            .get_item("image")?
            .ok_or_else(|| PyValueError::new_err("the observation has no `image`"))?;
        let bytes: Vec<u8> = obs
            .py()
            .import("numpy")?
            .call_method1("ascontiguousarray", (image, "uint8"))?
            .call_method0("tobytes")?
            .extract()?;
        let view = MiniGridFeatures::MISSION_AT;
        if bytes.len() != view {
            return Err(PyValueError::new_err(format!(
                "`image` has {} values; the 7x7x3 partial view has {view}",
                bytes.len()
            )));
        }
        self.obs[..view].copy_from_slice(&bytes);
        // The locked door in view, for "open the door" (its colour is the mission's).
        for cell in bytes.chunks_exact(3) {
            if cell[0] == srdqn_env::minigrid::DOOR && cell[2] == srdqn_env::minigrid::LOCKED {
                self.door_colour.get_or_insert(cell[1] % 6);
            }
        }
        let mission = match dict.get_item("mission")? {
            Some(m) => m
                .cast::<PyString>()
                .map_err(|_| PyTypeError::new_err("`mission` is a str"))?
                .to_cow()?
                .into_owned(),
            None => String::new(),
        };
        self.facts.clear();
        let symbols = self.reasoner.symbols_mut();
        // A family mission is read with the mission; any other (DoorKey's) with the view alone.
        match mission_bytes(&mission, self.door_colour) {
            Some(m) => {
                self.obs[view..].copy_from_slice(&m);
                self.with_mission
                    .write_interning(&self.obs, &mut self.facts, symbols);
            }
            None => self
                .view_only
                .write_interning(&self.obs[..view], &mut self.facts, symbols),
        }
        let mut out: Vec<String> = self.facts.texts(&self.reasoner).collect();
        out.extend(self.statics.iter().cloned());
        Ok(out)
    }
}

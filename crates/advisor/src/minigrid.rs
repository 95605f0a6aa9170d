//! One feature map for every MiniGrid task: DoorKey and the key/door/box/ball family (Unlock,
//! UnlockPickup, BlockedUnlockPickup, KeyCorridor, ObstructedMaze). It turns the agent's 7×7
//! view, an episode memory of what has been seen, and the mission (when the observation carries
//! one) into facts, so that rules for these tasks need no Rust.
//!
//! **What it is not.** It does not plan and knows nothing outside the current view but what its
//! memory keeps: which objects have been seen, not where. It reads MiniGrid-coded observations
//! only, and the mission only as the three bytes described below, never as text. The
//! vocabulary, with examples and example policies, is `docs/minigrid-facts.md`.
//!
//! # Vocabulary
//!
//! Objects are named by kind and colour: `key_red`, `door_yellow`, `ball_blue`, `box_grey`,
//! and `goal` (whatever its colour). Two objects of one kind and colour in view get the same
//! name, as DoorKey's keys do; their facts are then written once per object.
//!
//! DoorKey's predicates, with DoorKey's meanings (on a DoorKey observation [`MiniGridFeatures`]
//! writes exactly [`DoorKeyFeatures`](crate::DoorKeyFeatures)' facts for them):
//! * `key(X)`, `door(X)`, `goal(X)`, and now `ball(X)`, `box(X)`: X is in view, or carried
//!   (`key`, `ball`, `box`);
//! * `locked(X)`: door X in view is locked; also `closed(X)` (closed, not locked) and
//!   `isopen(X)` (open; not `open/1`, which the DoorKey rules derive as a high-level action);
//! * `samecolor(X,Y)`, both ways, for a key in view or carried and a door in view of one colour
//!   (keys and doors only, as DoorKey's);
//! * `carrying(X)` for the carried key, ball or box, else `notcarrying`;
//! * `front(X)`, `straight(X)`, `on_left(X)`, `on_right(X)` for every named object in view, and
//!   `blocked`, exactly DoorKey's; also `front_empty`: the cell ahead is empty, so a carried
//!   object can be dropped there (an open door is not blocked, but not empty either);
//! * `unlocked`: a door has been seen open in this episode (memory).
//!
//! Memory (this episode, cleared by [`FeatureMap::reset`]): `seen(X)`: X has been in view or
//! carried at some step of the episode, this one included; `seen_locked(X)`: door X has been
//! seen locked. It is one word (24 coloured objects, the goal, `unlocked`, 6 locked doors), so
//! it is bounded and costs no allocation.
//!
//! Mission (only [`MiniGridFeatures::with_mission`]): `wanted(X)` for the object the mission
//! names, and `mission_pickup` or `mission_open` for its verb.
//!
//! Static facts: `color(X,C)` for every name (`color(key_red,red)`, `color(goal,green)`), so
//! that rules can join colours, for instance of a key in view and a door seen earlier.
//!
//! # Observations
//!
//! The view comes first: 147 bytes, index `(i·7 + j)·3 + c`, the agent at view cell (3, 6)
//! showing the carried object. A mission-bearing observation appends the mission as 3 bytes at
//! [`MiniGridFeatures::MISSION_AT`]: `[verb, object, colour]`, verb
//! [`MiniGridFeatures::VERB_PICK_UP`] or [`MiniGridFeatures::VERB_OPEN`], object a MiniGrid
//! object code (door, key, ball, box; also the goal), colour a MiniGrid colour code (the
//! door's for "open the door"). [`FeatureMap::check`] recognises observations by shape
//! ([`MiniGridFeatures::mission_in`]):
//! * with a mission: `[150]` (flat) or `[50, 3]` (the mission as a 50th cell), a
//!   [`FrameStack`](srdqn_env::FrameStack) of either (`[k, 150]`, `[k, 50, 3]`: the newest frame
//!   first, so the current view and mission are still bytes 0..150), or an
//!   [`ObjectMemory`](srdqn_env::ObjectMemory) over the cell forms (`[50·k + 6, 3]`);
//! * without: DoorKey's `[7, 7, 3]`, `[k, 7, 7, 3]` and `[cells, 3]` (cells ≥ 49).
//!
//! [`MiniGridFeatures::new`] reads the view of any of these (ignoring a mission);
//! [`MiniGridFeatures::with_mission`] accepts only mission-bearing shapes.

use srdqn_asp::{PredId, Reasoner, Sym};
use srdqn_env::EnvSpec;
use srdqn_env::minigrid::{
    BALL, BOX, COLOR_NAMES, Cell, DOOR, GOAL, KEY, LOCKED, OPEN, VIEW, VIEW_LEN,
};
use srdqn_env::object_memory::KINDS;

use crate::doorkey::{FRONT, LEFT, ME, RIGHT, STRAIGHT, current_view, spatial};
use crate::{AdvisorError, Facts, FeatureMap, Signature};

/// The input predicates: DoorKey's first (same names, same meanings), then MiniGrid's other
/// objects and door states, the memory, and last the mission's (only with a mission).
const INPUTS: &[(&str, usize)] = &[
    ("door", 1),
    ("key", 1),
    ("goal", 1),
    ("locked", 1),
    ("unlocked", 0),
    ("samecolor", 2),
    ("carrying", 1),
    ("notcarrying", 0),
    ("front", 1),
    ("on_left", 1),
    ("on_right", 1),
    ("straight", 1),
    ("blocked", 0),
    ("ball", 1),
    ("box", 1),
    ("closed", 1),
    ("isopen", 1),
    ("front_empty", 0),
    ("seen", 1),
    ("seen_locked", 1),
    ("wanted", 1),
    ("mission_pickup", 0),
    ("mission_open", 0),
];
/// How many of [`INPUTS`] a map without a mission declares (all but the mission's three), so
/// that rules reading `wanted` without a mission get the reasoner's "occurs in no rule head".
const VIEW_INPUTS: usize = INPUTS.len() - 3;

/// Predicate ids, as [`INPUTS`] names them.
#[derive(Clone, Copy, Debug, Default)]
struct Preds {
    door: Option<PredId>,
    key: Option<PredId>,
    goal: Option<PredId>,
    locked: Option<PredId>,
    unlocked: Option<PredId>,
    samecolor: Option<PredId>,
    carrying: Option<PredId>,
    notcarrying: Option<PredId>,
    front: Option<PredId>,
    on_left: Option<PredId>,
    on_right: Option<PredId>,
    straight: Option<PredId>,
    blocked: Option<PredId>,
    ball: Option<PredId>,
    boxes: Option<PredId>,
    closed: Option<PredId>,
    isopen: Option<PredId>,
    front_empty: Option<PredId>,
    seen: Option<PredId>,
    seen_locked: Option<PredId>,
    wanted: Option<PredId>,
    mission_pickup: Option<PredId>,
    mission_open: Option<PredId>,
}

impl Preds {
    /// The kind predicate of a named object's code (`door`, `key`, `ball`, `box`, `goal`).
    fn kind(&self, object: u8) -> Option<PredId> {
        match object {
            DOOR => self.door,
            KEY => self.key,
            BALL => self.ball,
            BOX => self.boxes,
            _ => self.goal,
        }
    }
}

// A coloured object's kind index is its code minus DOOR's: door 0, key 1, ball 2, box 3.
const _: () = assert!(KEY == DOOR + 1 && BALL == DOOR + 2 && BOX == DOOR + 3);
/// Kinds named with a colour (door, key, ball, box).
const COLORED_KINDS: usize = 4;
/// MiniGrid's colours.
const COLORS: usize = COLOR_NAMES.len();

/// The kind index of a coloured object (door 0, key 1, ball 2, box 3), `None` for others.
fn colored_kind(object: u8) -> Option<usize> {
    (DOOR..=BOX)
        .contains(&object)
        .then(|| (object - DOOR) as usize)
}

// The episode memory is one word: bit `6·kind + colour` for each coloured object seen (24 bits),
// then the goal, then `unlocked`, then one bit per colour of a door seen locked.
/// Memory bit: the goal has been seen.
const GOAL_SEEN: u32 = 1 << (COLORED_KINDS * COLORS);
/// Memory bits of every object seen (the coloured ones and the goal).
const SEEN_BITS: u32 = (GOAL_SEEN << 1) - 1;
/// Memory bit: a door has been seen open (`unlocked`).
const UNLOCKED: u32 = GOAL_SEEN << 1;
/// Memory bit of the first colour of a door seen locked (`seen_locked`).
const SEEN_LOCKED_SHIFT: u32 = UNLOCKED.trailing_zeros() + 1;
const _: () = assert!(SEEN_LOCKED_SHIFT as usize + COLORS == 32);

/// The memory bit of a named object (coloured, or the goal), colour already reduced mod 6.
fn seen_bit(object: u8, color: u8) -> u32 {
    match colored_kind(object) {
        Some(kind) => 1 << (kind * COLORS + color as usize),
        None => GOAL_SEEN,
    }
}

/// 1 for the object codes that name an object (door, key, ball, box, goal), by code.
const NAMED: [u8; 256] = {
    let mut t = [0; 256];
    t[DOOR as usize] = 1;
    t[KEY as usize] = 1;
    t[BALL as usize] = 1;
    t[BOX as usize] = 1;
    t[GOAL as usize] = 1;
    t
};

/// The cells of the view, but the agent's, that hold a named object, as a bit set over cell
/// indices `i * VIEW + j` (in this order the facts and the signature list them).
fn named_cells(view: &[u8; VIEW_LEN]) -> u64 {
    let mut named = 0u64;
    for k in 0..VIEW * VIEW {
        named |= (NAMED[view[3 * k] as usize] as u64) << k;
    }
    named & !(1 << ME)
}

/// The carried object (shown at the agent's view cell) as (code, colour mod 6), when it is one
/// that can be carried (key, ball, box).
fn carried(view: &[u8; VIEW_LEN]) -> Option<(u8, u8)> {
    let object = view[3 * ME];
    matches!(object, KEY | BALL | BOX).then(|| (object, view[3 * ME + 1] % COLORS as u8))
}

/// A door's state as the facts see it ([`DOOR_OPEN`], [`DOOR_CLOSED`], [`DOOR_LOCKED`]): any
/// state code that is neither MiniGrid's open nor its locked reads as closed.
fn door_state(state: u8) -> u32 {
    match state {
        OPEN => DOOR_OPEN,
        LOCKED => DOOR_LOCKED,
        _ => DOOR_CLOSED,
    }
}
/// [`door_state`]: `isopen(X)` (and the memory's `unlocked`).
const DOOR_OPEN: u32 = 1;
/// [`door_state`]: `closed(X)`.
const DOOR_CLOSED: u32 = 2;
/// [`door_state`]: `locked(X)` (and the memory's `seen_locked(X)`).
const DOOR_LOCKED: u32 = 3;

/// The length of a flat mission-bearing observation: the view and the mission.
const MISSION_OBS: usize = VIEW_LEN + 3;
/// Cells of a mission-bearing observation in cell form: the view's 49 and the mission.
const MISSION_CELLS: usize = VIEW * VIEW + 1;

/// The MiniGrid feature map (see the module documentation).
#[derive(Clone, Debug)]
pub struct MiniGridFeatures {
    /// Whether observations carry the mission (bytes 147..150) and it is read.
    mission: bool,
    preds: Preds,
    /// Names of the coloured objects: `names[kind][colour]`, kind as [`colored_kind`].
    names: [[Sym; COLORS]; COLORED_KINDS],
    goal: Sym,
    /// The episode memory (see [`GOAL_SEEN`] and the bits after it).
    memory: u32,
}

impl Default for MiniGridFeatures {
    fn default() -> Self {
        Self::new()
    }
}

/// What one pass over the view finds (see [`MiniGridFeatures::scan`]).
struct Scan {
    /// Cells holding a named object ([`named_cells`]).
    named: u64,
    /// The cell ahead cannot be entered.
    blocked: bool,
    /// The cell ahead is empty (a carried object can be dropped there).
    front_empty: bool,
    /// Colours of the keys in view, as a bit set.
    key_colors: u8,
}

impl MiniGridFeatures {
    /// Where the mission starts in an observation that carries one: right after the view.
    pub const MISSION_AT: usize = VIEW_LEN;
    /// Bytes of the mission: verb, object code, colour code.
    pub const MISSION_LEN: usize = 3;
    /// The mission's verb "pick up" (as the family writes it).
    pub const VERB_PICK_UP: u8 = srdqn_env::family::MISSION_PICK_UP;
    /// The mission's verb "open" (as the family writes it).
    pub const VERB_OPEN: u8 = srdqn_env::family::MISSION_OPEN;

    /// A feature map of the view alone (DoorKey; any mission in the observation is ignored).
    pub fn new() -> Self {
        MiniGridFeatures {
            mission: false,
            preds: Preds::default(),
            names: [[Sym::default(); COLORS]; COLORED_KINDS],
            goal: Sym::default(),
            memory: 0,
        }
    }

    /// A feature map of the view and the mission (bytes 147..150): it also writes `wanted(X)`
    /// and the verb, and accepts only mission-bearing observations.
    pub fn with_mission() -> Self {
        MiniGridFeatures {
            mission: true,
            ..Self::new()
        }
    }

    /// Whether observations of `spec` carry the mission, by their shape (the module
    /// documentation lists the shapes): then [`MiniGridFeatures::with_mission`] reads them.
    pub fn mission_in(spec: &EnvSpec) -> bool {
        match spec.obs_shape[..] {
            [MISSION_OBS] | [MISSION_CELLS, 3] => true,
            [frames, MISSION_OBS] | [frames, MISSION_CELLS, 3] => frames >= 1,
            // An object memory over the cell form: 50 cells per frame, then one per kind.
            [cells, 3] => {
                cells > KINDS.len() && (cells - KINDS.len()).is_multiple_of(MISSION_CELLS)
            }
            _ => false,
        }
    }

    /// Whether `spec`'s observations are views without a mission that DoorKey's map reads.
    fn view_in(spec: &EnvSpec) -> bool {
        match spec.obs_shape[..] {
            [VIEW, VIEW, 3] | [_, VIEW, VIEW, 3] => true,
            [cells, 3] => cells >= VIEW * VIEW,
            _ => false,
        }
    }

    /// The name of a named object (colour already reduced mod 6; the goal's is ignored).
    fn name(&self, object: u8, color: u8) -> Sym {
        match colored_kind(object) {
            Some(kind) => self.names[kind][color as usize],
            None => self.goal,
        }
    }

    /// The named cells, `blocked`, `front_empty` and the key colours of `view`, updating the
    /// episode memory. Shared by `signature` and `write`; the memory only gains bits, so the
    /// update is idempotent and both may run on one view.
    fn scan(&mut self, view: &[u8; VIEW_LEN]) -> Scan {
        let named = named_cells(view);
        let mut memory = self.memory;
        let mut key_colors = 0u8;
        let mut cells = named;
        while cells != 0 {
            let k = cells.trailing_zeros() as usize;
            cells &= cells - 1;
            let (object, color, state) = (view[3 * k], view[3 * k + 1] % 6, view[3 * k + 2]);
            memory |= seen_bit(object, color);
            match object {
                DOOR if state == OPEN => memory |= UNLOCKED,
                DOOR if state == LOCKED => memory |= 1 << (SEEN_LOCKED_SHIFT + color as u32),
                KEY => key_colors |= 1 << color,
                _ => {}
            }
        }
        if let Some((object, color)) = carried(view) {
            memory |= seen_bit(object, color);
        }
        self.memory = memory;
        let front = 3 * (ME - 1);
        let ahead = Cell::new(view[front], view[front + 1], view[front + 2]);
        Scan {
            named,
            blocked: !ahead.can_overlap(),
            front_empty: ahead.is_empty(),
            key_colors,
        }
    }

    /// The mission's three bytes, when this map reads one and `obs` has it.
    fn mission_bytes(&self, obs: &[u8]) -> Option<[u8; 3]> {
        if !self.mission {
            return None;
        }
        obs.get(Self::MISSION_AT..Self::MISSION_AT + Self::MISSION_LEN)?
            .try_into()
            .ok()
    }
}

impl FeatureMap for MiniGridFeatures {
    fn inputs(&self) -> &'static [(&'static str, usize)] {
        if self.mission {
            INPUTS
        } else {
            &INPUTS[..VIEW_INPUTS]
        }
    }

    fn static_facts(&self) -> String {
        let mut s = String::new();
        for kind in ["door", "key", "ball", "box"] {
            for color in COLOR_NAMES {
                s.push_str(&format!("color({kind}_{color},{color}).\n"));
            }
        }
        s.push_str("color(goal,green).\n");
        s
    }

    fn check(&self, spec: &EnvSpec) -> Result<(), AdvisorError> {
        let with_mission = Self::mission_in(spec);
        if with_mission || (!self.mission && Self::view_in(spec)) {
            return Ok(());
        }
        Err(AdvisorError::Config(if self.mission {
            format!(
                "the MiniGrid advisor with a mission reads the 7x7x3 view followed by the mission \
                 (3 bytes): shape [150], [50, 3], a frame stack of either, or an object memory \
                 over [50, 3]; {} observes {:?}",
                spec.name, spec.obs_shape
            )
        } else {
            format!(
                "the MiniGrid advisor reads the 7x7x3 partial view; {} observes {:?} \
                 (set the observation to `partial`)",
                spec.name, spec.obs_shape
            )
        }))
    }

    fn bind(&mut self, r: &mut Reasoner) -> Result<(), AdvisorError> {
        let p = |name| {
            r.predicate(
                name,
                INPUTS.iter().find(|(n, _)| *n == name).map_or(0, |x| x.1),
            )
        };
        self.preds = Preds {
            door: p("door"),
            key: p("key"),
            goal: p("goal"),
            locked: p("locked"),
            unlocked: p("unlocked"),
            samecolor: p("samecolor"),
            carrying: p("carrying"),
            notcarrying: p("notcarrying"),
            front: p("front"),
            on_left: p("on_left"),
            on_right: p("on_right"),
            straight: p("straight"),
            blocked: p("blocked"),
            ball: p("ball"),
            boxes: p("box"),
            closed: p("closed"),
            isopen: p("isopen"),
            front_empty: p("front_empty"),
            seen: p("seen"),
            seen_locked: p("seen_locked"),
            // Without a mission these are not inputs: a rule may still mention them (then
            // the reasoner reports them), and the map writes none.
            wanted: if self.mission { p("wanted") } else { None },
            mission_pickup: if self.mission {
                p("mission_pickup")
            } else {
                None
            },
            mission_open: if self.mission {
                p("mission_open")
            } else {
                None
            },
        };
        for (kind, kind_name) in ["door", "key", "ball", "box"].iter().enumerate() {
            for (c, color) in COLOR_NAMES.iter().enumerate() {
                self.names[kind][c] = r.constant(&format!("{kind_name}_{color}"));
            }
        }
        self.goal = r.constant("goal");
        Ok(())
    }

    fn reset(&mut self) {
        self.memory = 0;
    }

    fn max_signature_words(&self) -> usize {
        // DoorKey's memo record (one 64-byte line) without a mission: 11 objects in view; with
        // one, two lines: 26 objects (the family's rooms hold a handful).
        if self.mission { 29 } else { 13 }
    }

    /// The facts, compactly: the carried object, `blocked` and `front_empty`; the memory after
    /// this view; the mission's bytes (with a mission); then per named object in view its
    /// kind, colour (not the goal's), door state and spatial class. `samecolor` follows from
    /// the kinds and colours. It shares `scan` and `spatial` with `write`, so it determines the
    /// facts, and for valid views (colours, states and missions in range) the facts, in the
    /// order written, determine it.
    fn signature(&mut self, obs: &[u8], key: &mut Signature) -> bool {
        let Some(view) = current_view(obs) else {
            return false;
        };
        let scan = self.scan(view);
        let carried =
            carried(view).map_or(0, |(object, color)| object as u32 | (color as u32) << 8);
        key.push(carried | (scan.blocked as u32) << 16 | (scan.front_empty as u32) << 17);
        key.push(self.memory);
        if self.mission {
            let Some([verb, object, color]) = self.mission_bytes(obs) else {
                return false;
            };
            key.push(u32::from_le_bytes([verb, object, color, 0]));
        }
        let mut cells = scan.named;
        while cells != 0 {
            let k = cells.trailing_zeros() as usize;
            cells &= cells - 1;
            let object = view[3 * k];
            let (color, state) = match object {
                GOAL => (0, 0),
                DOOR => (view[3 * k + 1] % 6, door_state(view[3 * k + 2])),
                _ => (view[3 * k + 1] % 6, 0),
            };
            key.push(
                object as u32
                    | (color as u32) << 8
                    | state << 16
                    | (spatial(k, scan.blocked) as u32) << 18,
            );
        }
        true
    }

    fn write(&mut self, obs: &[u8], facts: &mut Facts) {
        let Some(view) = current_view(obs) else {
            debug_assert!(false, "the observation's shape is checked by `check`");
            return;
        };
        let Scan {
            mut named,
            blocked,
            front_empty,
            mut key_colors,
        } = self.scan(view);
        let p = self.preds;
        // DoorKey's facts first, in DoorKey's order.
        match carried(view) {
            Some((object, color)) => {
                let x = self.name(object, color);
                facts.add(p.carrying, &[x]);
                facts.add(p.kind(object), &[x]);
                if object == KEY {
                    key_colors |= 1 << color;
                }
            }
            None => facts.add(p.notcarrying, &[]),
        }
        if self.memory & UNLOCKED != 0 {
            facts.add(p.unlocked, &[]);
        }
        if blocked {
            facts.add(p.blocked, &[]);
        }
        if front_empty {
            facts.add(p.front_empty, &[]);
        }
        if let Some([verb, object, color]) = self.mission_bytes(obs) {
            match verb {
                Self::VERB_PICK_UP => facts.add(p.mission_pickup, &[]),
                Self::VERB_OPEN => facts.add(p.mission_open, &[]),
                _ => {}
            }
            if colored_kind(object).is_some() || object == GOAL {
                facts.add(p.wanted, &[self.name(object, color % 6)]);
            }
        }
        let mut seen = self.memory & SEEN_BITS;
        while seen != 0 {
            let bit = seen.trailing_zeros() as usize;
            seen &= seen - 1;
            let x = match bit / COLORS {
                COLORED_KINDS => self.goal,
                kind => self.names[kind][bit % COLORS],
            };
            facts.add(p.seen, &[x]);
        }
        let mut seen_locked = self.memory >> SEEN_LOCKED_SHIFT;
        while seen_locked != 0 {
            let color = seen_locked.trailing_zeros() as usize;
            seen_locked &= seen_locked - 1;
            facts.add(p.seen_locked, &[self.names[0][color]]);
        }
        while named != 0 {
            let k = named.trailing_zeros() as usize;
            named &= named - 1;
            let (object, color, state) = (view[3 * k], view[3 * k + 1] % 6, view[3 * k + 2]);
            let x = self.name(object, color);
            facts.add(p.kind(object), &[x]);
            if object == DOOR {
                let state_pred = match door_state(state) {
                    DOOR_OPEN => p.isopen,
                    DOOR_LOCKED => p.locked,
                    _ => p.closed,
                };
                facts.add(state_pred, &[x]);
                // samecolor with the key of its colour, in view or carried (DoorKey's).
                if key_colors >> color & 1 != 0 {
                    let k = self.names[KEY as usize - DOOR as usize][color as usize];
                    facts.add(p.samecolor, &[k, x]);
                    facts.add(p.samecolor, &[x, k]);
                }
            }
            let class = spatial(k, blocked);
            for (bit, pred) in [
                (FRONT, p.front),
                (STRAIGHT, p.straight),
                (LEFT, p.on_left),
                (RIGHT, p.on_right),
            ] {
                if class & bit != 0 {
                    facts.add(pred, &[x]);
                }
            }
        }
    }
}

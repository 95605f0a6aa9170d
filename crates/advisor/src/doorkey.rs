//! DoorKey's feature map: the facts of the agent's 7×7 view (objects outside it are unknown).
//!
//! Objects are named by colour and kind (`key_red`, `door_yellow`, `goal`). Per step:
//! `key(X)`, `door(X)`, `goal(X)` for objects in view and `key(X)` for the carried key;
//! `locked(X)` for a locked door in view; `samecolor(X,Y)` in both directions for every key
//! (in view or carried) and door in view of one colour; `carrying(X)` or `notcarrying`;
//! `unlocked` once a door has been seen open in this episode (episode memory, cleared at reset).
//!
//! Spatial facts, from the view offset of X: `dx` to the right (negative: left) and `dy`
//! ahead (0: level with the agent):
//! * `front(X)`: X is in the cell ahead (`dx = 0, dy = 1`);
//! * `straight(X)`: X is ahead but not in front (`dy ≥ 1`, not `dx = 0, dy = 1`), so stepping
//!   forward brings the agent level with it or next to it;
//! * `on_left(X)` / `on_right(X)`: X is to the left / right and turning is the way to it —
//!   level with the agent (`dy = 0`), or ahead while the cell ahead is blocked;
//! * `blocked`: the cell ahead cannot be entered (wall, key, closed or locked door).

use srdqn_asp::{PredId, Reasoner, Sym};
use srdqn_env::EnvSpec;
use srdqn_env::minigrid::{COLOR_NAMES, Cell, DOOR, GOAL, KEY, LOCKED, OPEN, VIEW, VIEW_LEN};

use crate::{AdvisorError, Facts, FeatureMap, Signature};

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
];

/// Predicate ids, in [`INPUTS`] order (`None` where the rules never mention one).
#[derive(Clone, Copy, Default)]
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
}

/// The current view of an observation: the view itself, or the first (newest) of a stack.
pub(crate) fn current_view(obs: &[u8]) -> Option<&[u8; VIEW_LEN]> {
    obs.get(..VIEW_LEN)?.try_into().ok()
}

/// The agent's cell in the view (column 3, bottom row), as a cell index `i * VIEW + j`.
pub(crate) const ME: usize = (VIEW / 2) * VIEW + VIEW - 1;

/// The cells of the view, but the agent's, that hold a key, a door or the goal, as a bit set
/// over cell indices: a branch-free pass with a table lookup per cell.
fn named_cells(view: &[u8; VIEW_LEN]) -> u64 {
    let mut named = 0u64;
    for k in 0..VIEW * VIEW {
        named |= (NAMED[view[3 * k] as usize] as u64) << k;
    }
    named & !(1 << ME)
}

/// 1 for the object codes that name an object (key, door, goal), by code.
const NAMED: [u8; 256] = {
    let mut t = [0; 256];
    t[KEY as usize] = 1;
    t[DOOR as usize] = 1;
    t[GOAL as usize] = 1;
    t
};

/// The DoorKey feature map (see the module documentation).
#[derive(Clone)]
pub struct DoorKeyFeatures {
    preds: Preds,
    keys: [Sym; 6],
    doors: [Sym; 6],
    goal: Sym,
    unlocked: bool,
}

impl Default for DoorKeyFeatures {
    fn default() -> Self {
        Self::new()
    }
}

impl DoorKeyFeatures {
    /// A feature map for the 147-byte partial observation.
    pub fn new() -> Self {
        DoorKeyFeatures {
            preds: Preds::default(),
            keys: [Sym::default(); 6],
            doors: [Sym::default(); 6],
            goal: Sym::default(),
            unlocked: false,
        }
    }
}

/// What one pass over the view finds (see [`DoorKeyFeatures::scan`]).
struct Scan {
    /// Cells holding a key, a door or the goal ([`named_cells`]).
    named: u64,
    /// The cell ahead cannot be entered.
    blocked: bool,
    /// Colours of the keys in view, as a bit set.
    key_colors: u8,
}

impl DoorKeyFeatures {
    /// The named cells, `blocked` and the key colours of `view`, updating the episode memory
    /// (a door seen open: `unlocked`). Shared by `signature` and `write`, and idempotent, so
    /// that both may run on one view.
    fn scan(&mut self, view: &[u8; VIEW_LEN]) -> Scan {
        let named = named_cells(view);
        let mut key_colors = 0u8;
        let mut cells = named;
        while cells != 0 {
            let k = cells.trailing_zeros() as usize;
            cells &= cells - 1;
            match view[3 * k] {
                DOOR if view[3 * k + 2] == OPEN => self.unlocked = true,
                KEY => key_colors |= 1 << (view[3 * k + 1] % 6),
                _ => {}
            }
        }
        let front = 3 * (ME - 1);
        let blocked = !Cell::new(view[front], view[front + 1], view[front + 2]).can_overlap();
        Scan {
            named,
            blocked,
            key_colors,
        }
    }
}

/// [`spatial`] bits: `front(X)`, `straight(X)`, `on_left(X)`, `on_right(X)`.
pub(crate) const FRONT: u8 = 1;
pub(crate) const STRAIGHT: u8 = 2;
pub(crate) const LEFT: u8 = 4;
pub(crate) const RIGHT: u8 = 8;

/// Which spatial facts hold for an object in view cell `k` (see the module documentation),
/// as [`FRONT`] | [`STRAIGHT`] | [`LEFT`] | [`RIGHT`] bits.
pub(crate) fn spatial(k: usize, blocked: bool) -> u8 {
    // The offset from the agent (column 3, bottom row): dx to the right, dy ahead.
    let (dx, dy) = ((k / VIEW) as i32 - 3, (VIEW - 1) as i32 - (k % VIEW) as i32);
    let front = dx == 0 && dy == 1;
    let turn = dy == 0 || (dy >= 1 && dx != 0 && blocked);
    (front as u8 * FRONT)
        | ((dy >= 1 && !front) as u8 * STRAIGHT)
        | ((turn && dx < 0) as u8 * LEFT)
        | ((turn && dx > 0) as u8 * RIGHT)
}

impl FeatureMap for DoorKeyFeatures {
    fn inputs(&self) -> &'static [(&'static str, usize)] {
        INPUTS
    }

    fn check(&self, spec: &EnvSpec) -> Result<(), AdvisorError> {
        // The view, or a stack of views with the newest first (`FrameStack`), or either as
        // a list of cells followed by more (`ObjectMemory`): the rules speak of the current
        // view, the first 49 cells.
        match spec.obs_shape[..] {
            [VIEW, VIEW, 3] | [_, VIEW, VIEW, 3] => Ok(()),
            [cells, 3] if cells >= VIEW * VIEW => Ok(()),
            _ => Err(AdvisorError::Config(format!(
                "the DoorKey advisor reads the 7x7x3 partial view; {} observes {:?} \
                 (set the observation to `partial`)",
                spec.name, spec.obs_shape
            ))),
        }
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
        };
        for (c, color) in COLOR_NAMES.iter().enumerate() {
            self.keys[c] = r.constant(&format!("key_{color}"));
            self.doors[c] = r.constant(&format!("door_{color}"));
        }
        self.goal = r.constant("goal");
        Ok(())
    }

    fn reset(&mut self) {
        self.unlocked = false;
    }

    fn max_signature_words(&self) -> usize {
        13 // up to 12 objects in view: every DoorKey state with up to 6 keys
    }

    /// The facts, compactly: the carried object, `blocked` and the memory after this view,
    /// then per key, door or goal in view its kind, colour, whether locked, and its spatial
    /// class (`samecolor` follows from the kinds and colours). It shares the private `scan`
    /// of the view and `spatial` classification with `write`, so it determines the facts.
    fn signature(&mut self, obs: &[u8], key: &mut Signature) -> bool {
        let Some(view) = current_view(obs) else {
            return false;
        };
        let scan = self.scan(view);
        let carried = match view[3 * ME] {
            KEY => 1 + view[3 * ME + 1] as u32,
            _ => 0,
        };
        key.push(carried | (scan.blocked as u32) << 16 | (self.unlocked as u32) << 17);
        let mut cells = scan.named;
        while cells != 0 {
            let k = cells.trailing_zeros() as usize;
            cells &= cells - 1;
            key.push(
                view[3 * k] as u32
                    | (view[3 * k + 1] as u32) << 8
                    | ((view[3 * k + 2] == LOCKED) as u32) << 16
                    | (spatial(k, scan.blocked) as u32) << 17,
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
            mut key_colors,
        } = self.scan(view);
        let p = self.preds;
        let carried_key = (view[3 * ME] == KEY).then_some(view[3 * ME + 1] % 6);
        match carried_key {
            Some(color) => {
                let k = self.keys[color as usize];
                facts.add(p.carrying, &[k]);
                facts.add(p.key, &[k]);
                key_colors |= 1 << color;
            }
            None => facts.add(p.notcarrying, &[]),
        }
        if self.unlocked {
            facts.add(p.unlocked, &[]);
        }
        if blocked {
            facts.add(p.blocked, &[]);
        }
        while named != 0 {
            let k = named.trailing_zeros() as usize;
            named &= named - 1;
            let (object, color, state) = (view[3 * k], view[3 * k + 1] % 6, view[3 * k + 2]);
            let (x, kind) = match object {
                KEY => (self.keys[color as usize], p.key),
                DOOR => (self.doors[color as usize], p.door),
                _ => (self.goal, p.goal),
            };
            facts.add(kind, &[x]);
            if object == DOOR {
                if state == LOCKED {
                    facts.add(p.locked, &[x]);
                }
                // samecolor with the key of its colour, in view or carried.
                if key_colors >> color & 1 != 0 {
                    let k = self.keys[color as usize];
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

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

use srdqn_asp::{PredId, QueryError, Reasoner, Sym};
use srdqn_env::EnvSpec;
use srdqn_env::minigrid::{COLOR_NAMES, Cell, DOOR, GOAL, KEY, LOCKED, OPEN, VIEW, VIEW_LEN};

use crate::{AdvisorError, FeatureMap};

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

/// An object in view: its name and offset.
#[derive(Clone, Copy)]
struct Seen {
    object: u8,
    color: u8,
    dx: i8,
    dy: i8,
}

/// The DoorKey feature map (see the module documentation).
#[derive(Clone)]
pub struct DoorKeyFeatures {
    preds: Preds,
    keys: [Sym; 6],
    doors: [Sym; 6],
    goal: Sym,
    unlocked: bool,
    /// Objects in view this step (at most 48; kept to avoid allocating).
    seen: Vec<Seen>,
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
            seen: Vec::with_capacity(VIEW * VIEW),
        }
    }

    fn name(&self, object: u8, color: u8) -> Sym {
        match object {
            KEY => self.keys[color as usize % 6],
            DOOR => self.doors[color as usize % 6],
            _ => self.goal,
        }
    }
}

fn fact(r: &mut Reasoner, pred: Option<PredId>, args: &[Sym]) -> Result<(), QueryError> {
    match pred {
        Some(p) => r.add_fact(p, args),
        None => Ok(()),
    }
}

impl FeatureMap for DoorKeyFeatures {
    fn inputs(&self) -> &'static [(&'static str, usize)] {
        INPUTS
    }

    fn check(&self, spec: &EnvSpec) -> Result<(), AdvisorError> {
        if spec.obs_shape != [VIEW, VIEW, 3] {
            return Err(AdvisorError::Config(format!(
                "the DoorKey advisor reads the 7x7x3 partial view; {} observes {:?} \
                 (set the observation to `partial`)",
                spec.name, spec.obs_shape
            )));
        }
        Ok(())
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

    fn memory(&self) -> u64 {
        self.unlocked as u64
    }

    fn restore_memory(&mut self, memory: u64) {
        self.unlocked = memory != 0;
    }

    fn write(&mut self, obs: &[u8], r: &mut Reasoner) -> Result<(), QueryError> {
        debug_assert_eq!(obs.len(), VIEW_LEN, "checked by `check`");
        let cell = |i: usize, j: usize| {
            let at = (i * VIEW + j) * 3;
            Cell::new(obs[at], obs[at + 1], obs[at + 2])
        };
        let me = (VIEW / 2, VIEW - 1);
        let front = cell(me.0, me.1 - 1);
        let blocked = !front.can_overlap();
        self.seen.clear();
        for i in 0..VIEW {
            for j in 0..VIEW {
                if (i, j) == me {
                    continue;
                }
                let c = cell(i, j);
                if matches!(c.object, KEY | DOOR | GOAL) {
                    if c.object == DOOR && c.state == OPEN {
                        self.unlocked = true;
                    }
                    self.seen.push(Seen {
                        object: c.object,
                        color: c.color,
                        dx: i as i8 - me.0 as i8,
                        dy: me.1 as i8 - j as i8,
                    });
                }
            }
        }
        let p = self.preds;
        let carried = cell(me.0, me.1);
        let carried_key = (carried.object == KEY).then_some(carried.color);
        match carried_key {
            Some(color) => {
                let k = self.keys[color as usize % 6];
                fact(r, p.carrying, &[k])?;
                fact(r, p.key, &[k])?;
            }
            None => fact(r, p.notcarrying, &[])?,
        }
        if self.unlocked {
            fact(r, p.unlocked, &[])?;
        }
        if blocked {
            fact(r, p.blocked, &[])?;
        }
        for s in &self.seen {
            let x = self.name(s.object, s.color);
            let kind = match s.object {
                KEY => p.key,
                DOOR => p.door,
                _ => p.goal,
            };
            fact(r, kind, &[x])?;
            if s.object == DOOR {
                let state = obs[(((s.dx + 3) as usize) * VIEW + (6 - s.dy) as usize) * 3 + 2];
                if state == LOCKED {
                    fact(r, p.locked, &[x])?;
                }
                // samecolor with every key of its colour, in view or carried.
                let same_in_view = self
                    .seen
                    .iter()
                    .filter(|k| k.object == KEY && k.color == s.color)
                    .count();
                let carried_same = carried_key == Some(s.color);
                if same_in_view > 0 || carried_same {
                    let k = self.keys[s.color as usize % 6];
                    fact(r, p.samecolor, &[k, x])?;
                    fact(r, p.samecolor, &[x, k])?;
                }
            }
            let (dx, dy) = (s.dx, s.dy);
            if dx == 0 && dy == 1 {
                fact(r, p.front, &[x])?;
            } else if dy >= 1 {
                fact(r, p.straight, &[x])?;
            }
            let turn = dy == 0 || (dy >= 1 && dx != 0 && blocked);
            if turn && dx < 0 {
                fact(r, p.on_left, &[x])?;
            }
            if turn && dx > 0 {
                fact(r, p.on_right, &[x])?;
            }
        }
        Ok(())
    }
}

//! MiniGrid's world objects, their encoding tables and capabilities (`minigrid/core/constants.py`
//! and `world_object.py`), in one place.
//!
//! A grid cell is stored directly in MiniGrid's `(object, colour, state)` encoding, so writing an
//! observation is a copy. Behaviour is asked of the cell by capability (`can_overlap`,
//! `see_behind`, `can_pickup`), as MiniGrid's `step` does, rather than by matching on types.

/// `OBJECT_TO_IDX["unseen"]`: what an invisible view cell encodes as.
pub const UNSEEN: u8 = 0;
/// `OBJECT_TO_IDX["empty"]`.
pub const EMPTY: u8 = 1;
/// `OBJECT_TO_IDX["wall"]`.
pub const WALL: u8 = 2;
/// `OBJECT_TO_IDX["floor"]`.
pub const FLOOR: u8 = 3;
/// `OBJECT_TO_IDX["door"]`.
pub const DOOR: u8 = 4;
/// `OBJECT_TO_IDX["key"]`.
pub const KEY: u8 = 5;
/// `OBJECT_TO_IDX["ball"]`.
pub const BALL: u8 = 6;
/// `OBJECT_TO_IDX["box"]`.
pub const BOX: u8 = 7;
/// `OBJECT_TO_IDX["goal"]`.
pub const GOAL: u8 = 8;
/// `OBJECT_TO_IDX["lava"]`.
pub const LAVA: u8 = 9;
/// `OBJECT_TO_IDX["agent"]` (only in the fully observable encoding).
pub const AGENT: u8 = 10;

/// MiniGrid's object names, indexed by object code.
pub const OBJECT_NAMES: [&str; 11] = [
    "unseen", "empty", "wall", "floor", "door", "key", "ball", "box", "goal", "lava", "agent",
];

/// MiniGrid's colour names, indexed by `COLOR_TO_IDX`.
pub const COLOR_NAMES: [&str; 6] = ["red", "green", "blue", "purple", "yellow", "grey"];
/// `COLOR_TO_IDX["red"]`.
pub const RED: u8 = 0;
/// `COLOR_TO_IDX["green"]`.
pub const GREEN: u8 = 1;
/// `COLOR_TO_IDX["yellow"]`.
pub const YELLOW: u8 = 4;
/// `COLOR_TO_IDX["grey"]`.
pub const GREY: u8 = 5;

/// Door state `open` (`STATE_TO_IDX`).
pub const OPEN: u8 = 0;
/// Door state `closed`.
pub const CLOSED: u8 = 1;
/// Door state `locked`.
pub const LOCKED: u8 = 2;

/// One grid cell in MiniGrid's encoding. The empty cell is `(EMPTY, 0, 0)` — what MiniGrid's
/// `None` encodes to when visible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Cell {
    /// Object code (`OBJECT_TO_IDX`).
    pub object: u8,
    /// Colour code (`COLOR_TO_IDX`).
    pub color: u8,
    /// State code; only doors use it (open 0, closed 1, locked 2).
    pub state: u8,
}

impl Cell {
    /// The empty cell.
    pub const EMPTY: Cell = Cell::new(EMPTY, 0, 0);
    /// A grey wall, as MiniGrid's `Wall()` and as every cell outside the map.
    pub const WALL: Cell = Cell::new(WALL, GREY, 0);
    /// The green goal.
    pub const GOAL: Cell = Cell::new(GOAL, GREEN, 0);

    /// A cell from its three codes.
    pub const fn new(object: u8, color: u8, state: u8) -> Cell {
        Cell {
            object,
            color,
            state,
        }
    }

    /// A key of `color`.
    pub const fn key(color: u8) -> Cell {
        Cell::new(KEY, color, 0)
    }

    /// A door of `color` in `state` (open, closed or locked).
    pub const fn door(color: u8, state: u8) -> Cell {
        Cell::new(DOOR, color, state)
    }

    /// The three codes, as they appear in an observation.
    pub const fn encode(self) -> [u8; 3] {
        [self.object, self.color, self.state]
    }

    /// `WorldObj.can_overlap`: the agent may stand here (empty, open door, goal, floor, lava).
    #[inline]
    pub fn can_overlap(self) -> bool {
        match self.object {
            EMPTY | FLOOR | GOAL | LAVA => true,
            DOOR => self.state == OPEN,
            _ => false,
        }
    }

    /// `WorldObj.see_behind`: light passes (everything but walls and doors that are not open).
    #[inline]
    pub fn see_behind(self) -> bool {
        match self.object {
            WALL => false,
            DOOR => self.state == OPEN,
            _ => true,
        }
    }

    /// `WorldObj.can_pickup`: keys, balls and boxes.
    #[inline]
    pub fn can_pickup(self) -> bool {
        matches!(self.object, KEY | BALL | BOX)
    }

    /// Whether this is the empty cell (MiniGrid's `None`).
    #[inline]
    pub fn is_empty(self) -> bool {
        self.object == EMPTY
    }

    /// A human-readable name such as `yellow key` or `locked yellow door`.
    pub fn describe(self) -> String {
        let object = OBJECT_NAMES
            .get(self.object as usize)
            .copied()
            .unwrap_or("?");
        let color = COLOR_NAMES.get(self.color as usize).copied().unwrap_or("?");
        match self.object {
            EMPTY | UNSEEN => object.to_string(),
            DOOR => {
                let state = ["open", "closed", "locked"]
                    .get(self.state as usize)
                    .copied()
                    .unwrap_or("?");
                format!("{state} {color} door")
            }
            _ => format!("{color} {object}"),
        }
    }
}

/// `DIR_TO_VEC`: 0 = +x (right), 1 = +y (down), 2 = −x (left), 3 = −y (up); y grows downwards.
pub const DIR_TO_VEC: [(i32, i32); 4] = [(1, 0), (0, 1), (-1, 0), (0, -1)];

/// The agent's right-hand direction for heading `dir`: `(−dy, dx)`, as MiniGrid's `right_vec`.
pub const fn right_vec(dir: u8) -> (i32, i32) {
    let (dx, dy) = DIR_TO_VEC[dir as usize & 3];
    (-dy, dx)
}

/// MiniGrid's primitive actions (`core/actions.py`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Action {
    /// Turn left.
    Left = 0,
    /// Turn right.
    Right = 1,
    /// Move forward.
    Forward = 2,
    /// Pick up an object.
    Pickup = 3,
    /// Drop the carried object.
    Drop = 4,
    /// Toggle (open, close, unlock) the object in front.
    Toggle = 5,
    /// Done: a no-op.
    Done = 6,
}

impl Action {
    /// All seven, in id order.
    pub const ALL: [Action; 7] = [
        Action::Left,
        Action::Right,
        Action::Forward,
        Action::Pickup,
        Action::Drop,
        Action::Toggle,
        Action::Done,
    ];

    /// MiniGrid's name of the action.
    pub const fn name(self) -> &'static str {
        match self {
            Action::Left => "left",
            Action::Right => "right",
            Action::Forward => "forward",
            Action::Pickup => "pickup",
            Action::Drop => "drop",
            Action::Toggle => "toggle",
            Action::Done => "done",
        }
    }

    /// The action with MiniGrid id `id`, if any.
    pub fn from_id(id: u8) -> Option<Action> {
        Action::ALL.get(id as usize).copied()
    }
}

/// Side of the egocentric view (MiniGrid's default `agent_view_size`).
pub const VIEW: usize = 7;
/// Length of the flat egocentric observation, 7·7·3.
pub const VIEW_LEN: usize = VIEW * VIEW * 3;

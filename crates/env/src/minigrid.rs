//! MiniGrid's world objects, their encoding tables and capabilities (`minigrid/core/constants.py`
//! and `world_object.py`), in one place.
//!
//! A grid cell is stored directly in MiniGrid's `(object, colour, state)` encoding, so writing an
//! observation is a copy. Behaviour is asked of the cell by capability (`can_overlap`,
//! `see_behind`, `can_pickup`), as MiniGrid's `step` does, rather than by matching on types.
//!
//! What every MiniGrid environment of this crate shares also lives here: the [`ActionSet`]s,
//! the wall-padded grid with MiniGrid's 7×7 egocentric view and its visibility propagation
//! (`Grid.process_vis`), the success reward and the text rendering of cells, so that
//! [`DoorKey`](crate::DoorKey) and the [`family`](crate::family) read the world the same way.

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
/// `COLOR_TO_IDX["blue"]`.
pub const BLUE: u8 = 2;
/// `COLOR_TO_IDX["purple"]`.
pub const PURPLE: u8 = 3;
/// `COLOR_TO_IDX["yellow"]`.
pub const YELLOW: u8 = 4;
/// `COLOR_TO_IDX["grey"]`.
pub const GREY: u8 = 5;

/// MiniGrid's `COLOR_NAMES` list, which is **sorted by name** (blue, green, grey, purple, red,
/// yellow), as colour codes: the list its random colour draws (`_rand_color`, `_rand_elem`,
/// `_rand_subset`) index. Not the encoding order of [`COLOR_NAMES`].
pub const COLORS_BY_NAME: [u8; 6] = [BLUE, GREEN, GREY, PURPLE, RED, YELLOW];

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

    /// A ball of `color`.
    pub const fn ball(color: u8) -> Cell {
        Cell::new(BALL, color, 0)
    }

    /// A box of `color` (what it holds is not part of the encoding).
    pub const fn box_of(color: u8) -> Cell {
        Cell::new(BOX, color, 0)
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

/// Which primitive actions the agent has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ActionSet {
    /// All seven MiniGrid actions, ids as MiniGrid.
    #[default]
    Minigrid,
    /// The paper's five: left, right, forward, pickup, toggle (the paper's "open").
    Paper,
}

impl ActionSet {
    /// The MiniGrid action behind each of this set's action ids.
    pub const fn actions(self) -> &'static [Action] {
        match self {
            ActionSet::Minigrid => &Action::ALL,
            ActionSet::Paper => &[
                Action::Left,
                Action::Right,
                Action::Forward,
                Action::Pickup,
                Action::Toggle,
            ],
        }
    }

    /// The set's name as written in configs: `minigrid` or `paper`.
    pub const fn name(self) -> &'static str {
        match self {
            ActionSet::Minigrid => "minigrid",
            ActionSet::Paper => "paper",
        }
    }
}

/// MiniGrid's `_reward()` on success: `1 − 0.9·(step_count / max_steps)` in binary64, in that
/// order (divide, multiply, subtract), with the step count that includes the rewarded step.
#[inline]
pub fn success_reward(step_count: u32, max_steps: u32) -> f64 {
    1.0 - 0.9 * (f64::from(step_count) / f64::from(max_steps))
}

/// The largest value of each entry of the 7×7×3 view: object (up to the agent, 10), colour (up
/// to grey, 5), state (door states, up to locked, 2), repeated for the 49 cells.
pub fn view_highs() -> Vec<u8> {
    [AGENT, GREY, LOCKED].repeat(VIEW * VIEW)
}

/// Cells of wall padding around a [`PaddedGrid`]: the view reaches 6 cells ahead and 3 to each
/// side, so it reads outside the map without bounds checks.
pub(crate) const PAD: usize = VIEW - 1;

/// A MiniGrid grid stored with [`PAD`] cells of wall around it, as MiniGrid's `Grid.slice`
/// sees outside the map, and the padded-index offsets of every view cell for each heading.
#[derive(Clone, Debug)]
pub(crate) struct PaddedGrid {
    width: usize,
    height: usize,
    stride: usize,
    /// `(height + 2·PAD) × stride` cells, row-major; the padding is wall.
    cells: Vec<Cell>,
    /// For each heading, the padded-grid offset of view cell `(i, j)` from the agent's cell, at
    /// index `i·7 + j` (MiniGrid's `gen_obs_grid` slice and rotation, precomputed).
    view_offsets: [[isize; VIEW * VIEW]; 4],
}

impl PaddedGrid {
    /// A `width × height` grid of walls (the only allocation: reused for every layout).
    pub(crate) fn new(width: usize, height: usize) -> PaddedGrid {
        let stride = width + 2 * PAD;
        PaddedGrid {
            width,
            height,
            stride,
            cells: vec![Cell::WALL; stride * (height + 2 * PAD)],
            view_offsets: view_offsets(stride),
        }
    }

    /// Columns of the map.
    pub(crate) fn width(&self) -> usize {
        self.width
    }

    /// Rows of the map.
    pub(crate) fn height(&self) -> usize {
        self.height
    }

    /// Number of padded cells (the length a per-cell side table needs).
    pub(crate) fn padded_len(&self) -> usize {
        self.cells.len()
    }

    /// The padded index of map cell `(x, y)`.
    #[inline]
    pub(crate) fn index(&self, x: usize, y: usize) -> usize {
        (y + PAD) * self.stride + x + PAD
    }

    /// The cell at map position `(x, y)`, which must be inside the padded area.
    #[inline]
    pub(crate) fn get(&self, x: usize, y: usize) -> Cell {
        self.cells[self.index(x, y)]
    }

    /// The cell at a padded index, if the index is in range.
    #[inline]
    pub(crate) fn at(&self, index: usize) -> Option<Cell> {
        self.cells.get(index).copied()
    }

    /// The cell at `(x, y)`; outside the map, a wall.
    pub(crate) fn get_or_wall(&self, x: i64, y: i64) -> Cell {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return Cell::WALL;
        }
        self.get(x as usize, y as usize)
    }

    /// Puts `cell` at map position `(x, y)`.
    #[inline]
    pub(crate) fn set(&mut self, x: usize, y: usize, cell: Cell) {
        let i = self.index(x, y);
        self.cells[i] = cell;
    }

    /// The map position in front of `agent` facing `dir` (inside the padding when the agent
    /// is on the map).
    #[inline]
    pub(crate) fn front(agent: (usize, usize), dir: u8) -> (usize, usize) {
        let (dx, dy) = DIR_TO_VEC[dir as usize & 3];
        (
            agent.0.wrapping_add_signed(dx as isize),
            agent.1.wrapping_add_signed(dy as isize),
        )
    }

    /// MiniGrid's `gen_obs` image: gather the rotated 7×7 window, propagate visibility
    /// (`Grid.process_vis`: walls and doors that are not open hide what is behind them), encode,
    /// and show the carried object (or nothing) at the agent's cell `(3, 6)`.
    ///
    /// # Panics
    /// If `obs` is not [`VIEW_LEN`] long.
    pub(crate) fn write_view(
        &self,
        agent: (usize, usize),
        dir: u8,
        carrying: Option<Cell>,
        obs: &mut [u8],
    ) {
        assert_eq!(obs.len(), VIEW_LEN, "observation buffer length");
        let base = self.index(agent.0, agent.1) as isize;
        let offsets = &self.view_offsets[dir as usize & 3];
        let mut view = [Cell::WALL; VIEW * VIEW];
        for (cell, &offset) in view.iter_mut().zip(offsets) {
            *cell = self.cells[(base + offset) as usize];
        }
        let mut mask = [false; VIEW * VIEW];
        let at = |i: usize, j: usize| i * VIEW + j;
        mask[at(VIEW / 2, VIEW - 1)] = true;
        for j in (0..VIEW).rev() {
            for i in 0..VIEW - 1 {
                if mask[at(i, j)] && view[at(i, j)].see_behind() {
                    mask[at(i + 1, j)] = true;
                    if j > 0 {
                        mask[at(i + 1, j - 1)] = true;
                        mask[at(i, j - 1)] = true;
                    }
                }
            }
            for i in (1..VIEW).rev() {
                if mask[at(i, j)] && view[at(i, j)].see_behind() {
                    mask[at(i - 1, j)] = true;
                    if j > 0 {
                        mask[at(i - 1, j - 1)] = true;
                        mask[at(i, j - 1)] = true;
                    }
                }
            }
        }
        for ((out, cell), visible) in obs.chunks_exact_mut(3).zip(&view).zip(&mask) {
            let code = if *visible { cell.encode() } else { [0; 3] };
            out.copy_from_slice(&code);
        }
        let me = at(VIEW / 2, VIEW - 1) * 3;
        obs[me..me + 3].copy_from_slice(&carrying.unwrap_or(Cell::EMPTY).encode());
    }

    /// The map as text, one row per line, two characters a cell ([`glyph`]), the agent as an
    /// arrow.
    pub(crate) fn render_rows(&self, agent: (usize, usize), dir: u8, out: &mut String) {
        for y in 0..self.height {
            for x in 0..self.width {
                if (x, y) == agent {
                    out.push_str([">>", "vv", "<<", "^^"][dir as usize & 3]);
                } else {
                    out.extend(glyph(self.get(x, y)));
                }
            }
            out.push('\n');
        }
    }
}

/// For each heading, the offset (in a grid of row length `stride`) of every view cell `(i, j)`
/// from the agent, at index `i·7 + j`: view cell `(i, j)` is world `agent + (6 − j)·dir_vec +
/// (i − 3)·right_vec`.
fn view_offsets(stride: usize) -> [[isize; VIEW * VIEW]; 4] {
    let mut view_offsets = [[0isize; VIEW * VIEW]; 4];
    for (dir, offsets) in view_offsets.iter_mut().enumerate() {
        let (fx, fy) = DIR_TO_VEC[dir];
        let (rx, ry) = right_vec(dir as u8);
        for i in 0..VIEW {
            for j in 0..VIEW {
                let ahead = (VIEW - 1 - j) as i32;
                let side = i as i32 - (VIEW / 2) as i32;
                let dx = ahead * fx + side * rx;
                let dy = ahead * fy + side * ry;
                offsets[i * VIEW + j] = dy as isize * stride as isize + dx as isize;
            }
        }
    }
    view_offsets
}

/// A cell as two characters of text: `##` wall, `G ` goal, `. ` empty (and anything else
/// without a letter), and the object's letter followed by the colour's for keys `K`, balls
/// `A` (MiniGrid's own letter), boxes `B` and doors (`D` locked, `d` closed, `_` open).
/// Colour letters: `r`ed, `g`reen, `b`lue, `p`urple, `y`ellow and gr`a`y — grey is `a`, so that
/// it differs from green (MiniGrid's own text rendering gives both `G`).
pub fn glyph(cell: Cell) -> [char; 2] {
    // One letter per colour, in COLOR_NAMES' order.
    let color = ['r', 'g', 'b', 'p', 'y', 'a'][cell.color as usize % 6];
    match cell.object {
        WALL => ['#', '#'],
        GOAL => ['G', ' '],
        KEY => ['K', color],
        BALL => ['A', color],
        BOX => ['B', color],
        DOOR => [['_', 'd', 'D'][cell.state as usize % 3], color],
        _ => ['.', ' '],
    }
}

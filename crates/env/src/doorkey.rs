//! MiniGrid's DoorKey (`minigrid/envs/doorkey.py` on `minigrid/minigrid_env.py`), extended to
//! several keys.
//!
//! # Layout generation (MiniGrid's `_gen_grid`, in its order of random draws)
//! 1. Border walls; the goal at `(W−2, H−2)`.
//! 2. `split ∈ [2, W−3]` uniformly; a wall column at `x = split`.
//! 3. The agent uniformly on an empty cell left of the wall, then a uniform heading.
//! 4. `door_y ∈ [1, W−3]` uniformly; a locked door at `(split, door_y)` (MiniGrid uses the width
//!    here; DoorKey is square).
//! 5. The key uniformly on an empty left cell other than the agent's.
//!
//! With one key the door and key are yellow, as MiniGrid, and every layout is solvable; with
//! [`Layouts::MiniGrid`] (the default) the draws come from NumPy's generator seeded as
//! Gymnasium seeds it ([`crate::np_random`]), so `reset(Some(s))` builds the very layout
//! MiniGrid builds for `reset(seed=s)`; [`Layouts::Srdqn`] draws the same distribution from
//! srdqn's own generator (the layouts of runs recorded before MiniGrid's were matched). With `n > 1` keys (the paper's multi-key DoorKey) the door
//! colour is uniform over MiniGrid's six colours, the matching key is placed first and the other
//! keys, of distinct other colours, after it the same way; a layout in which the matching key
//! cannot be reached and picked up, or the cell in front of the door reached, without picking up
//! another key is thrown away and generated again (all draws anew).
//!
//! # Observation
//! [`Observation::Partial`] is MiniGrid's `image`: the 7×7 egocentric view, visibility
//! propagated as `Grid.process_vis` (walls and closed doors hide what is behind them), encoded
//! `(object, colour, state)` and flattened `(i·7 + j)·3 + c` with `i` the view column (0 = far
//! left) and `j` the view row (0 = farthest, 6 = the agent's row); the agent's cell `(3, 6)` shows
//! the carried object. [`Observation::Full`] is `FullyObsWrapper`: the whole grid, flat
//! `(x·H + y)·3 + c`, the agent's cell replaced by `(agent, red, heading)`.

use std::collections::VecDeque;
use std::fmt;

use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use crate::minigrid::{
    self, Action, CLOSED, COLOR_NAMES, Cell, DIR_TO_VEC, DOOR, EMPTY, GOAL, KEY, LOCKED, OPEN,
    PaddedGrid, VIEW, WALL, YELLOW, success_reward,
};
use crate::{EnvSpec, Environment, Labelled, Proposition, Step, label_bit, np_random, seeded_rng};

pub use crate::minigrid::ActionSet;

/// What the agent observes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Observation {
    /// MiniGrid's 7×7×3 egocentric `image` (147 bytes).
    #[default]
    Partial,
    /// `FullyObsWrapper`: the whole W×H×3 grid with the agent drawn in.
    Full,
}

/// Where DoorKey's layouts come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Layouts {
    /// MiniGrid's for one key: NumPy's generator (`np_random`, seeded as Gymnasium seeds it),
    /// so a seed gives MiniGrid's layout; srdqn's generator for several keys, which MiniGrid
    /// does not have.
    #[default]
    MiniGrid,
    /// srdqn's generator for every layout (`Pcg64Mcg`): the same distribution, other layouts
    /// per seed; the layouts of runs recorded before MiniGrid's were matched.
    Srdqn,
}

/// The generator of the current layout.
#[derive(Clone, Debug)]
enum LayoutRng {
    Srdqn(Pcg64Mcg),
    NumPy(np_random::Pcg64),
}

impl LayoutRng {
    /// The generator `config` asks for, seeded with `seed`.
    fn new(config: &DoorKeyConfig, seed: u64) -> LayoutRng {
        if config.layouts == Layouts::MiniGrid && config.n_keys == 1 {
            LayoutRng::NumPy(np_random::Pcg64::from_seed(u128::from(seed)))
        } else {
            LayoutRng::Srdqn(seeded_rng(seed))
        }
    }
}

/// How to build a [`DoorKey`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DoorKeyConfig {
    /// Grid side, walls included (MiniGrid's `size`); at least 5. The paper uses 5, 8 and 16.
    pub size: usize,
    /// Number of keys of distinct colours; one opens the door. 1 is MiniGrid's DoorKey.
    pub n_keys: usize,
    /// The agent's actions.
    pub actions: ActionSet,
    /// The agent's observation.
    pub observation: Observation,
    /// Step limit; `None` is MiniGrid's `10·size²`.
    pub max_steps: Option<u32>,
    /// Where the layouts come from.
    pub layouts: Layouts,
}

impl Default for DoorKeyConfig {
    fn default() -> Self {
        DoorKeyConfig {
            size: 8,
            n_keys: 1,
            actions: ActionSet::Minigrid,
            observation: Observation::Partial,
            max_steps: None,
            layouts: Layouts::MiniGrid,
        }
    }
}

/// The largest grid side: a MiniGrid episode lasts up to 10·size² steps (40,960 at 64), and
/// the grid, the view and a replay buffer of full observations stay small.
pub const MAX_SIZE: usize = 64;

/// Why a DoorKey configuration or layout was rejected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DoorKeyError {
    /// The grid is smaller than 5×5.
    #[error("grid is {width}x{height}: DoorKey needs at least 5x5")]
    TooSmall {
        /// Width given.
        width: usize,
        /// Height given.
        height: usize,
    },
    /// The grid is larger than [`MAX_SIZE`] on a side.
    #[error("grid is {width}x{height}: DoorKey is at most {MAX_SIZE}x{MAX_SIZE}")]
    TooLarge {
        /// Width given.
        width: usize,
        /// Height given.
        height: usize,
    },
    /// Zero keys asked for.
    #[error("n_keys is 0: DoorKey needs at least the key that opens the door")]
    NoKeys,
    /// More keys than distinct colours or than the largest left room holds beside the agent.
    #[error(
        "{n_keys} keys do not fit DoorKey-{size}x{size}: at most {max} (keys have distinct colours, \
         and the largest left room, {room} cells, must also hold the agent)"
    )]
    TooManyKeys {
        /// Keys asked for.
        n_keys: usize,
        /// Grid side.
        size: usize,
        /// The most this size allows.
        max: usize,
        /// Cells of the largest left room.
        room: usize,
    },
    /// The cell list does not have `width·height` entries.
    #[error("layout has {got} cells, expected {expected} ({width}x{height})")]
    CellCount {
        /// Cells given.
        got: usize,
        /// `width·height`.
        expected: usize,
        /// Width given.
        width: usize,
        /// Height given.
        height: usize,
    },
    /// A cell holds an object DoorKey does not have.
    #[error(
        "cell ({x},{y}): object code {code} is not a DoorKey object (empty 1, wall 2, door 4, key 5, goal 8)"
    )]
    UnknownObject {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// Object code found.
        code: u8,
    },
    /// A colour code outside MiniGrid's six.
    #[error("cell ({x},{y}): colour code {code} is not a MiniGrid colour (0..=5: {COLOR_NAMES:?})")]
    UnknownColor {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// Colour code found.
        code: u8,
    },
    /// A state code that the object cannot have.
    #[error(
        "cell ({x},{y}): state {state} is invalid for {object} (doors: 0 open, 1 closed, 2 locked; others 0)"
    )]
    BadState {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// The object's name.
        object: &'static str,
        /// State code found.
        state: u8,
    },
    /// No goal cell.
    #[error("layout has no goal")]
    NoGoal,
    /// The agent is outside the map or on its outer ring.
    #[error("agent at ({x},{y}) must be strictly inside the {width}x{height} map")]
    AgentOutside {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// Map width.
        width: usize,
        /// Map height.
        height: usize,
    },
    /// The agent stands on a cell it could not enter.
    #[error("agent at ({x},{y}) is inside a {what}")]
    AgentBlocked {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// What is there.
        what: String,
    },
    /// A heading outside 0..=3.
    #[error("agent direction {0} is not 0 (+x), 1 (+y), 2 (-x) or 3 (-y)")]
    BadDirection(u8),
    /// The agent carries something that is not a key.
    #[error("agent can only carry a key, not object code {0}")]
    BadCarrying(u8),
}

/// An explicit DoorKey world: the grid, the agent's pose and what it carries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Columns, walls included.
    pub width: usize,
    /// Rows, walls included.
    pub height: usize,
    /// Row-major cells, index `y·width + x`; the agent is not in them.
    pub cells: Vec<Cell>,
    /// Agent column and row (x right, y down).
    pub agent_pos: (usize, usize),
    /// Agent heading: 0 = +x, 1 = +y, 2 = −x, 3 = −y.
    pub agent_dir: u8,
    /// The carried key, if any.
    pub carrying: Option<Cell>,
}

impl Layout {
    /// Checks that this is a world DoorKey can run: size, codes, a goal, the agent's pose.
    pub fn validate(&self) -> Result<(), DoorKeyError> {
        let (width, height) = (self.width, self.height);
        if width < 5 || height < 5 {
            return Err(DoorKeyError::TooSmall { width, height });
        }
        if width > MAX_SIZE || height > MAX_SIZE {
            return Err(DoorKeyError::TooLarge { width, height });
        }
        if self.cells.len() != width * height {
            return Err(DoorKeyError::CellCount {
                got: self.cells.len(),
                expected: width * height,
                width,
                height,
            });
        }
        for (index, cell) in self.cells.iter().enumerate() {
            let (x, y) = (index % width, index / width);
            validate_cell(*cell, x, y)?;
        }
        if !self.cells.iter().any(|c| c.object == GOAL) {
            return Err(DoorKeyError::NoGoal);
        }
        let (x, y) = self.agent_pos;
        if x == 0 || y == 0 || x + 1 >= width || y + 1 >= height {
            return Err(DoorKeyError::AgentOutside {
                x,
                y,
                width,
                height,
            });
        }
        let under = self.cells[y * width + x];
        if !under.can_overlap() {
            return Err(DoorKeyError::AgentBlocked {
                x,
                y,
                what: under.describe(),
            });
        }
        if self.agent_dir > 3 {
            return Err(DoorKeyError::BadDirection(self.agent_dir));
        }
        if let Some(carried) = self.carrying {
            if carried.object != KEY {
                return Err(DoorKeyError::BadCarrying(carried.object));
            }
            validate_cell(carried, x, y)?;
        }
        Ok(())
    }
}

fn validate_cell(cell: Cell, x: usize, y: usize) -> Result<(), DoorKeyError> {
    let object = match cell.object {
        EMPTY => "empty",
        WALL => "wall",
        DOOR => "door",
        KEY => "key",
        GOAL => "goal",
        code => return Err(DoorKeyError::UnknownObject { x, y, code }),
    };
    if cell.color as usize >= COLOR_NAMES.len() {
        return Err(DoorKeyError::UnknownColor {
            x,
            y,
            code: cell.color,
        });
    }
    let max_state = if cell.object == DOOR { LOCKED } else { 0 };
    if cell.state > max_state {
        return Err(DoorKeyError::BadState {
            x,
            y,
            object,
            state: cell.state,
        });
    }
    Ok(())
}

/// Cells of the largest left room of DoorKey-`size` (wall at `x = size − 3`).
fn largest_room(size: usize) -> usize {
    size.saturating_sub(4) * size.saturating_sub(2)
}

/// The most keys DoorKey-`size` can hold: keys have distinct colours (MiniGrid has six), and the
/// largest left room must keep a cell for the agent. Layouts whose wall position leaves too
/// small a room for the keys are drawn again.
pub fn max_keys(size: usize) -> usize {
    COLOR_NAMES.len().min(largest_room(size).saturating_sub(1))
}

/// MiniGrid's DoorKey environment (see the module documentation).
#[derive(Clone, Debug)]
pub struct DoorKey {
    config: DoorKeyConfig,
    spec: EnvSpec,
    fixed: Option<Layout>,
    rng: LayoutRng,
    width: usize,
    height: usize,
    /// The map, padded with walls for the view.
    grid: PaddedGrid,
    agent: (usize, usize),
    dir: u8,
    carrying: Option<Cell>,
    step_count: u32,
    max_steps: u32,
    /// Scratch for the solvability check of multi-key layouts (kept to avoid allocating).
    queue: VecDeque<usize>,
    seen: Vec<bool>,
    /// Padded-grid index of the door (the first in row-major order), `usize::MAX` if none: the
    /// reference of the `k` and `o` labels.
    door: usize,
}

impl DoorKey {
    /// A DoorKey that generates a new layout at every reset.
    pub fn new(config: DoorKeyConfig) -> Result<DoorKey, DoorKeyError> {
        let size = config.size;
        if size < 5 {
            return Err(DoorKeyError::TooSmall {
                width: size,
                height: size,
            });
        }
        if size > MAX_SIZE {
            return Err(DoorKeyError::TooLarge {
                width: size,
                height: size,
            });
        }
        if config.n_keys == 0 {
            return Err(DoorKeyError::NoKeys);
        }
        if config.n_keys > max_keys(size) {
            return Err(DoorKeyError::TooManyKeys {
                n_keys: config.n_keys,
                size,
                max: max_keys(size),
                room: largest_room(size),
            });
        }
        Ok(DoorKey::build(config, size, size, None))
    }

    /// A DoorKey that starts every episode from `layout` (for tests, replays and hand-made
    /// maps). `config.size` and `config.n_keys` are ignored; the layout decides.
    pub fn from_layout(config: DoorKeyConfig, layout: Layout) -> Result<DoorKey, DoorKeyError> {
        layout.validate()?;
        let (width, height) = (layout.width, layout.height);
        let mut env = DoorKey::build(config, width, height, Some(layout));
        env.load_fixed();
        Ok(env)
    }

    fn build(config: DoorKeyConfig, width: usize, height: usize, fixed: Option<Layout>) -> Self {
        let obs_shape = match config.observation {
            Observation::Partial => vec![VIEW, VIEW, 3],
            Observation::Full => vec![width, height, 3],
        };
        let keys = fixed.as_ref().map_or(config.n_keys, |l| {
            l.cells.iter().filter(|c| c.object == KEY).count() + l.carrying.iter().count()
        });
        let mut name = format!("DoorKey-{width}x{height}");
        if keys != 1 {
            name.push_str(&format!("-{keys}keys"));
        }
        // Object (up to the agent, 10), colour (up to grey, 5), state (door states up to
        // locked, 2; the full view also writes the agent's direction, up to 3).
        let state_high = match config.observation {
            Observation::Partial => 2,
            Observation::Full => 3,
        };
        let obs_highs = [minigrid::AGENT, minigrid::GREY, state_high]
            .repeat(obs_shape.iter().product::<usize>() / 3);
        let spec = EnvSpec {
            name,
            obs_shape,
            obs_high: 10,
            obs_highs,
            action_names: config.actions.actions().iter().map(|a| a.name()).collect(),
        };
        let max_steps = config
            .max_steps
            .unwrap_or(10 * (width * height) as u32)
            .max(1);
        DoorKey {
            spec,
            fixed,
            rng: LayoutRng::new(&config, 0),
            width,
            height,
            grid: PaddedGrid::new(width, height),
            agent: (1, 1),
            dir: 0,
            carrying: None,
            step_count: 0,
            max_steps,
            queue: VecDeque::with_capacity(width * height),
            seen: vec![false; width * height],
            door: usize::MAX,
            config,
        }
    }

    /// The configuration this environment was built from.
    pub fn config(&self) -> &DoorKeyConfig {
        &self.config
    }

    /// Grid width, walls included.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Grid height, walls included.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The cell at `(x, y)`; outside the map, a wall.
    pub fn cell(&self, x: i64, y: i64) -> Cell {
        self.grid.get_or_wall(x, y)
    }

    /// The agent's column and row.
    pub fn agent_pos(&self) -> (usize, usize) {
        self.agent
    }

    /// The agent's heading (0 = +x, 1 = +y, 2 = −x, 3 = −y).
    pub fn agent_dir(&self) -> u8 {
        self.dir
    }

    /// What the agent carries.
    pub fn carrying(&self) -> Option<Cell> {
        self.carrying
    }

    /// Steps taken in this episode.
    pub fn step_count(&self) -> u32 {
        self.step_count
    }

    /// The step limit.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// The current world as an explicit layout.
    pub fn layout(&self) -> Layout {
        let mut cells = Vec::with_capacity(self.width * self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                cells.push(self.grid.get(x, y));
            }
        }
        Layout {
            width: self.width,
            height: self.height,
            cells,
            agent_pos: self.agent,
            agent_dir: self.dir,
            carrying: self.carrying,
        }
    }

    #[inline]
    fn index(&self, x: usize, y: usize) -> usize {
        self.grid.index(x, y)
    }

    fn set(&mut self, x: usize, y: usize, cell: Cell) {
        self.grid.set(x, y, cell);
    }

    fn load_fixed(&mut self) {
        let Some(layout) = self.fixed.take() else {
            return;
        };
        for y in 0..self.height {
            for x in 0..self.width {
                self.set(x, y, layout.cells[y * self.width + x]);
            }
        }
        self.agent = layout.agent_pos;
        self.dir = layout.agent_dir;
        self.carrying = layout.carrying;
        self.door = (0..self.width * self.height)
            .find(|&i| layout.cells[i].object == DOOR)
            .map_or(usize::MAX, |i| self.index(i % self.width, i / self.width));
        self.fixed = Some(layout);
    }

    /// MiniGrid's `_rand_int(low, high)`: uniform in `[low, high)`.
    fn rand_int(&mut self, low: usize, high: usize) -> usize {
        match &mut self.rng {
            LayoutRng::Srdqn(rng) => rng.random_range(low..high),
            // Below MAX_SIZE every bound fits i64 and the range NumPy's 32-bit method.
            LayoutRng::NumPy(rng) => rng.integers(low as i64, high as i64) as usize,
        }
    }

    /// MiniGrid's `place_obj` over the left room `x ∈ [0, split), y ∈ [0, H)`: uniform
    /// rejection sampling of an empty cell that is not the agent's.
    fn place_left(&mut self, split: usize, obj: Cell) -> (usize, usize) {
        loop {
            let x = self.rand_int(0, split);
            let y = self.rand_int(0, self.height);
            if self.grid.get(x, y).is_empty() && (x, y) != self.agent {
                self.set(x, y, obj);
                return (x, y);
            }
        }
    }

    fn generate(&mut self) {
        let (w, h) = (self.width, self.height);
        loop {
            for y in 0..h {
                for x in 0..w {
                    let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                    self.set(x, y, if border { Cell::WALL } else { Cell::EMPTY });
                }
            }
            self.set(w - 2, h - 2, Cell::GOAL);
            let split = self.rand_int(2, w - 2);
            for y in 0..h {
                self.set(split, y, Cell::WALL);
            }
            let n_keys = self.config.n_keys;
            if (split - 1) * (h - 2) < n_keys + 1 {
                continue; // this room cannot hold the agent and all keys
            }
            // place_agent: its reject test against the agent's own (unset) position never fires.
            self.agent = (usize::MAX, usize::MAX);
            self.agent = self.place_left(split, Cell::EMPTY);
            self.dir = self.rand_int(0, 4) as u8;
            let door_y = self.rand_int(1, w - 2);
            let color = if n_keys == 1 {
                YELLOW
            } else {
                self.rand_int(0, COLOR_NAMES.len()) as u8
            };
            self.set(split, door_y, Cell::door(color, LOCKED));
            self.door = self.index(split, door_y);
            let key = self.place_left(split, Cell::key(color));
            if n_keys == 1 {
                break;
            }
            // The other keys' colours: a uniform ordered draw of distinct colours other than the
            // door's (partial Fisher-Yates over the remaining five).
            let mut others = [0u8; 5];
            let mut n = 0;
            for c in 0..COLOR_NAMES.len() as u8 {
                if c != color {
                    others[n] = c;
                    n += 1;
                }
            }
            for k in 0..n_keys - 1 {
                let pick = self.rand_int(k, others.len());
                others.swap(k, pick);
                self.place_left(split, Cell::key(others[k]));
            }
            if self.solvable(key, (split - 1, door_y)) {
                break;
            }
        }
        self.carrying = None;
    }

    /// Whether, treating the other keys as obstacles, the agent can reach a cell beside `key`
    /// (to pick it up) and then the cell `front` of the door.
    fn solvable(&mut self, key: (usize, usize), front: (usize, usize)) -> bool {
        let width = self.width;
        let key_index = key.1 * width + key.0;
        self.flood(key_index, false);
        let adjacent = DIR_TO_VEC.iter().any(|&(dx, dy)| {
            let (x, y) = (key.0 as i64 + dx as i64, key.1 as i64 + dy as i64);
            x >= 0
                && y >= 0
                && (x as usize) < width
                && (y as usize) < self.height
                && self.seen[y as usize * width + x as usize]
        });
        if !adjacent {
            return false;
        }
        self.flood(key_index, true);
        self.seen[front.1 * width + front.0]
    }

    /// Marks in `seen` the cells reachable from the agent through enterable cells; the matching
    /// key at `key_index` counts as free when `key_free` (after it has been picked up).
    fn flood(&mut self, key_index: usize, key_free: bool) {
        self.seen.fill(false);
        self.queue.clear();
        let start = self.agent.1 * self.width + self.agent.0;
        self.seen[start] = true;
        self.queue.push_back(start);
        while let Some(at) = self.queue.pop_front() {
            let (x, y) = (at % self.width, at / self.width);
            for (dx, dy) in DIR_TO_VEC {
                let (nx, ny) = (x as i64 + dx as i64, y as i64 + dy as i64);
                if nx < 0 || ny < 0 || nx >= self.width as i64 || ny >= self.height as i64 {
                    continue;
                }
                let next = ny as usize * self.width + nx as usize;
                let cell = self.grid.get(nx as usize, ny as usize);
                let free = cell.can_overlap() || (key_free && next == key_index);
                if free && !self.seen[next] {
                    self.seen[next] = true;
                    self.queue.push_back(next);
                }
            }
        }
    }

    fn write_obs(&self, obs: &mut [u8]) {
        match self.config.observation {
            Observation::Partial => self.write_view(obs),
            Observation::Full => self.write_full(obs),
        }
    }

    /// MiniGrid's `gen_obs` image (the shared view writer).
    fn write_view(&self, obs: &mut [u8]) {
        self.grid
            .write_view(self.agent, self.dir, self.carrying, obs);
    }

    /// `FullyObsWrapper`: every cell, flat `(x·H + y)·3 + c`, the agent as `(agent, red, dir)`.
    fn write_full(&self, obs: &mut [u8]) {
        assert_eq!(
            obs.len(),
            self.width * self.height * 3,
            "observation buffer length"
        );
        for x in 0..self.width {
            for y in 0..self.height {
                let at = (x * self.height + y) * 3;
                let code = if (x, y) == self.agent {
                    [minigrid::AGENT, minigrid::RED, self.dir]
                } else {
                    self.grid.get(x, y).encode()
                };
                obs[at..at + 3].copy_from_slice(&code);
            }
        }
    }

    /// The cell in front of the agent: its grid index and content.
    fn front(&self) -> (usize, usize, Cell) {
        let (x, y) = PaddedGrid::front(self.agent, self.dir);
        (x, y, self.grid.get(x, y))
    }

    /// Applies one MiniGrid action (`MiniGridEnv.step`), whatever the configured action set.
    pub fn step_minigrid(&mut self, action: Action, obs: &mut [u8]) -> Step {
        self.step_count += 1;
        let mut reward = 0.0;
        let mut terminated = false;
        let (fx, fy, front) = self.front();
        match action {
            Action::Left => self.dir = (self.dir + 3) % 4,
            Action::Right => self.dir = (self.dir + 1) % 4,
            Action::Forward => {
                if front.can_overlap() {
                    self.agent = (fx, fy);
                }
                if front.object == GOAL {
                    terminated = true;
                    reward = success_reward(self.step_count, self.max_steps);
                }
                if front.object == minigrid::LAVA {
                    terminated = true;
                }
            }
            Action::Pickup => {
                if front.can_pickup() && self.carrying.is_none() {
                    self.carrying = Some(front);
                    self.set(fx, fy, Cell::EMPTY);
                }
            }
            Action::Drop => {
                if front.is_empty()
                    && let Some(carried) = self.carrying.take()
                {
                    self.set(fx, fy, carried);
                }
            }
            Action::Toggle => {
                if front.object == DOOR {
                    let opened = match front.state {
                        LOCKED => {
                            let fits = self
                                .carrying
                                .is_some_and(|c| c.object == KEY && c.color == front.color);
                            fits.then_some(OPEN)
                        }
                        OPEN => Some(CLOSED),
                        _ => Some(OPEN),
                    };
                    if let Some(state) = opened {
                        self.set(fx, fy, Cell::door(front.color, state));
                    }
                }
            }
            Action::Done => {}
        }
        let truncated = self.step_count >= self.max_steps;
        self.write_obs(obs);
        Step {
            reward,
            terminated,
            truncated,
        }
    }

    /// Draws the world as text, one row per line, two characters a cell
    /// ([`minigrid::glyph`]): `##` wall, `G ` goal, `K`/`D` key/door followed by the colour's
    /// letter (`D` locked, `d` closed, `_` open), the agent as an arrow; then what it carries.
    /// Colour letters: `r`ed, `g`reen, `b`lue, `p`urple, `y`ellow and gr`a`y — grey is `a`, so
    /// that it differs from green (MiniGrid's own text rendering gives both `G`).
    pub fn render(&self) -> String {
        let mut out = String::new();
        self.grid.render_rows(self.agent, self.dir, &mut out);
        match self.carrying {
            Some(c) => out.push_str(&format!("carrying: {}\n", c.describe())),
            None => out.push_str("carrying: nothing\n"),
        }
        out
    }
}

impl crate::PlainEnvironment for DoorKey {}

impl Environment for DoorKey {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        if let Some(seed) = seed {
            self.rng = LayoutRng::new(&self.config, seed);
        }
        if self.fixed.is_some() {
            self.load_fixed();
        } else {
            self.generate();
        }
        self.step_count = 0;
        self.write_obs(obs);
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        let action = self.config.actions.actions()[action];
        self.step_minigrid(action, obs)
    }
}

/// The propositions of [`DoorKey`], for reward machines (bit `i` = letter `'a' + i`).
pub const PROPOSITIONS: [Proposition; 3] = [
    Proposition {
        letter: 'g',
        meaning: "the agent stands on the goal",
    },
    Proposition {
        letter: 'k',
        meaning: "the agent carries the key that opens the door (its colour is the door's)",
    },
    Proposition {
        letter: 'o',
        meaning: "the door is open",
    },
];

/// `k`: the agent carries the key of the door's colour — with several keys only that one
/// counts, a key of another colour does not; `o`: the door is open (an unlocked door toggled
/// shut is not); `g`: the agent is on the goal (the step that enters it, which terminates the
/// episode). "The door" is the layout's door; an explicit layout with several doors uses the
/// first in row-major order, one with none has neither `k` nor `o`.
impl Labelled for DoorKey {
    fn propositions(&self) -> &'static [Proposition] {
        &PROPOSITIONS
    }

    fn labels(&self) -> u32 {
        let mut labels = 0;
        if self.grid.get(self.agent.0, self.agent.1).object == GOAL {
            labels |= label_bit('g');
        }
        if let Some(door) = self.grid.at(self.door) {
            if self
                .carrying
                .is_some_and(|c| c.object == KEY && c.color == door.color)
            {
                labels |= label_bit('k');
            }
            if door.state == OPEN {
                labels |= label_bit('o');
            }
        }
        labels
    }
}

impl fmt::Display for DoorKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render())
    }
}

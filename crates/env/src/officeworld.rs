//! OfficeWorld (Toro Icarte et al.; the variant of ISA's gym-subgoal-automata that the paper
//! follows).
//!
//! # Map
//! 12×9 cells, `x ∈ 0..12` to the right, `y ∈ 0..9` **upwards** (y = 0 is the bottom row), as
//! the reference code. Twelve 3×3 rooms; walls on every room border except these openings:
//! left↔right at y = 1 and y = 7 between x = 2|3, 5|6, 8|9; up↔down between y = 5|6 at
//! x = 1, 4, 7, 10; up↔down between y = 2|3 only at x = 1 and 10. Moving into a wall or off the
//! map leaves the agent in place. The paper's map: coffees (8,2) and (3,6), mail (7,4), office
//! (4,4), rooms A (1,1), B (10,1), C (10,7), D (1,7) (ISA's "paper" labels), decorations (4,1),
//! (7,1), (4,7), (7,7), (1,4), (10,4), agent start (2,1). [`OfficeMap::random`] places objects
//! with ISA's rules (see there).
//!
//! # Actions
//! `0 up (y+1)`, `1 right (x+1)`, `2 down (y−1)`, `3 left (x−1)`: the reward-machines order.
//!
//! # Dynamics and reward
//! Coffee and mail are picked up by entering their cell (also the start cell, at reset). Stepping
//! on a decoration terminates the episode with reward 0. Completing the task terminates it with
//! reward `1 − 0.9·step_count/max_steps`; otherwise the reward is 0. `truncated` once
//! `step_count ≥ max_steps` (default 250, ISA's episode length).
//!
//! Room flags are task progress: a room of the task's patrol sequence is flagged when entered
//! after all rooms before it in the sequence; a room outside the sequence is flagged when
//! entered. (ISA flags a room when the agent leaves it; the set of successful trajectories is
//! the same, since reaching the next room requires leaving the previous one. Flagging on entry
//! makes the observation reflect the progress as soon as it is made.)
//!
//! # Observation
//! [`OfficeObservation::PositionAndFlags`] (default): a one-hot of the agent's cell, index
//! `y·12 + x` (108 entries), followed by six 0/1 flags: has coffee, has mail, visited A, B, C,
//! D (114 bytes). [`OfficeObservation::Position`]: the 108-entry one-hot alone.

use std::fmt;

use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use crate::{EnvSpec, Environment, Labelled, Proposition, Step, label_bit, seeded_rng};

/// Map width.
pub const WIDTH: usize = 12;
/// Map height.
pub const HEIGHT: usize = 9;
/// Number of cells.
pub const CELLS: usize = WIDTH * HEIGHT;

/// A cell `(x, y)`, y upwards.
pub type Pos = (usize, usize);

/// Action names in id order.
pub const ACTION_NAMES: [&str; 4] = ["up", "right", "down", "left"];
/// Move vector of each action id.
pub const ACTION_VEC: [(i32, i32); 4] = [(0, 1), (1, 0), (0, -1), (-1, 0)];

/// Corridor cells (room openings and the cells next to them) that ISA keeps free of rooms and
/// decorations in random maps.
const CORRIDORS: [Pos; 24] = [
    (2, 1),
    (3, 1),
    (5, 1),
    (6, 1),
    (8, 1),
    (9, 1),
    (2, 7),
    (3, 7),
    (5, 7),
    (6, 7),
    (8, 7),
    (9, 7),
    (1, 2),
    (1, 3),
    (1, 5),
    (1, 6),
    (4, 5),
    (4, 6),
    (7, 5),
    (7, 6),
    (10, 2),
    (10, 3),
    (10, 5),
    (10, 6),
];

/// Whether a wall separates `(x, y)` from its neighbour in direction `action`, or the move leaves
/// the map.
pub fn blocked(pos: Pos, action: usize) -> bool {
    let (dx, dy) = ACTION_VEC[action];
    let (nx, ny) = (pos.0 as i32 + dx, pos.1 as i32 + dy);
    if nx < 0 || ny < 0 || nx >= WIDTH as i32 || ny >= HEIGHT as i32 {
        return true;
    }
    wall_between(pos, (nx as usize, ny as usize))
}

/// ISA's `_load_walls` between two orthogonal neighbours.
fn wall_between(a: Pos, b: Pos) -> bool {
    if a.1 == b.1 && a.0.abs_diff(b.0) == 1 {
        let x = a.0.min(b.0);
        x % 3 == 2 && a.1 != 1 && a.1 != 7
    } else if a.0 == b.0 && a.1.abs_diff(b.1) == 1 {
        let y = a.1.min(b.1);
        let opening = a.0 % 3 == 1 && !(y == 2 && (a.0 == 4 || a.0 == 7));
        y % 3 == 2 && !opening
    } else {
        false
    }
}

/// The six tasks of the paper (ISA's names).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OfficeTask {
    /// Get a coffee, then go to the office.
    #[default]
    DeliverCoffee,
    /// Get the mail, then go to the office.
    DeliverMail,
    /// Get a coffee and the mail (either order), then go to the office.
    DeliverCoffeeAndMail,
    /// Visit A, then B.
    PatrolAB,
    /// Visit A, B, C in this order.
    PatrolABC,
    /// Visit A, B, C, D in this order.
    PatrolABCD,
}

impl OfficeTask {
    /// All tasks.
    pub const ALL: [OfficeTask; 6] = [
        OfficeTask::DeliverCoffee,
        OfficeTask::DeliverMail,
        OfficeTask::DeliverCoffeeAndMail,
        OfficeTask::PatrolAB,
        OfficeTask::PatrolABC,
        OfficeTask::PatrolABCD,
    ];

    /// The task's name as in configs and ISA.
    pub const fn name(self) -> &'static str {
        match self {
            OfficeTask::DeliverCoffee => "DeliverCoffee",
            OfficeTask::DeliverMail => "DeliverMail",
            OfficeTask::DeliverCoffeeAndMail => "DeliverCoffeeAndMail",
            OfficeTask::PatrolAB => "PatrolAB",
            OfficeTask::PatrolABC => "PatrolABC",
            OfficeTask::PatrolABCD => "PatrolABCD",
        }
    }

    /// The task named `name` (case-insensitive), if any.
    pub fn from_name(name: &str) -> Option<OfficeTask> {
        OfficeTask::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(name))
    }

    /// How many rooms (A, B, ...) the task must visit in order.
    pub const fn patrol_len(self) -> usize {
        match self {
            OfficeTask::PatrolAB => 2,
            OfficeTask::PatrolABC => 3,
            OfficeTask::PatrolABCD => 4,
            _ => 0,
        }
    }
}

/// Where everything is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OfficeMap {
    /// The agent's start.
    pub agent: Pos,
    /// Coffee machines.
    pub coffees: Vec<Pos>,
    /// The mail.
    pub mail: Pos,
    /// The office.
    pub office: Pos,
    /// Rooms A, B, C, D.
    pub rooms: [Pos; 4],
    /// Decorations (plants).
    pub decorations: Vec<Pos>,
}

/// Why an OfficeWorld map was rejected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum OfficeMapError {
    /// A position outside the 12×9 map.
    #[error("{what} at ({x},{y}) is outside the 12x9 map")]
    Outside {
        /// What was placed.
        what: &'static str,
        /// Column.
        x: usize,
        /// Row.
        y: usize,
    },
    /// Two objects that may not share a cell do.
    #[error("{a} and {b} share cell ({x},{y})")]
    Shared {
        /// First object.
        a: &'static str,
        /// Second object.
        b: &'static str,
        /// Column.
        x: usize,
        /// Row.
        y: usize,
    },
    /// No coffee.
    #[error("the map has no coffee")]
    NoCoffee,
}

impl OfficeMap {
    /// The map of the paper (and of ISA's `"paper"` generation).
    pub fn paper() -> OfficeMap {
        OfficeMap {
            agent: (2, 1),
            coffees: vec![(8, 2), (3, 6)],
            mail: (7, 4),
            office: (4, 4),
            rooms: [(1, 1), (10, 1), (10, 7), (1, 7)],
            decorations: vec![(4, 1), (7, 1), (4, 7), (7, 7), (1, 4), (10, 4)],
        }
    }

    /// A random map with ISA's placement rules (`_load_random_map`), drawn in its order: the
    /// agent anywhere; the office on a free cell; rooms A–D off corridors, off the agent and
    /// other places, with no room or decoration among their 8 neighbours unless a wall
    /// separates them; 2 distinct coffees anywhere (they may share a cell with the mail or a
    /// room); the mail anywhere; 6 decorations off every other object and corridor, with no
    /// decoration or room among their 8 neighbours unless a wall separates them. (As in ISA,
    /// diagonal neighbours always count.) If a placement finds no cell, all is drawn again.
    pub fn random(seed: u64) -> OfficeMap {
        let mut rng = seeded_rng(seed);
        loop {
            if let Some(map) = OfficeMap::try_random(&mut rng) {
                return map;
            }
        }
    }

    fn try_random(rng: &mut Pcg64Mcg) -> Option<OfficeMap> {
        const TRIES: usize = 10_000;
        fn draw(rng: &mut Pcg64Mcg, ok: &dyn Fn(Pos) -> bool) -> Option<Pos> {
            (0..TRIES)
                .map(|_| (rng.random_range(0..WIDTH), rng.random_range(0..HEIGHT)))
                .find(|&p| ok(p))
        }
        let agent = draw(rng, &|_| true)?;
        // `locations` in ISA: office, rooms, decorations (one label per cell).
        let mut places: Vec<Pos> = Vec::new();
        let office = draw(rng, &|_| true)?;
        places.push(office);
        let mut rooms = [(0, 0); 4];
        let mut decorations: Vec<Pos> = Vec::new();
        for r in 0..4 {
            let taken = places.clone();
            let near: Vec<Pos> = rooms[..r].to_vec();
            let pos = draw(rng, &|p| {
                p != agent
                    && !taken.contains(&p)
                    && !CORRIDORS.contains(&p)
                    && adjacent_count(p, &near) == 0
            })?;
            rooms[r] = pos;
            places.push(pos);
        }
        let mut coffees: Vec<Pos> = Vec::new();
        for _ in 0..2 {
            let have = coffees.clone();
            coffees.push(draw(rng, &|p| !have.contains(&p))?);
        }
        let mail = draw(rng, &|_| true)?;
        for _ in 0..6 {
            let taken = places.clone();
            let mut near = rooms.to_vec();
            near.extend_from_slice(&decorations);
            let have_coffee = coffees.clone();
            let pos = draw(rng, &|p| {
                !taken.contains(&p)
                    && p != agent
                    && p != mail
                    && !have_coffee.contains(&p)
                    && !CORRIDORS.contains(&p)
                    && adjacent_count(p, &near) == 0
            })?;
            decorations.push(pos);
            places.push(pos);
        }
        Some(OfficeMap {
            agent,
            coffees,
            mail,
            office,
            rooms,
            decorations,
        })
    }

    /// Checks positions and the sharing rules: decorations share no cell, rooms and the office
    /// share none with each other, the agent does not start on a room or decoration.
    pub fn validate(&self) -> Result<(), OfficeMapError> {
        let mut named: Vec<(&'static str, Pos)> = vec![("agent", self.agent)];
        named.extend(self.coffees.iter().map(|&p| ("coffee", p)));
        named.push(("mail", self.mail));
        named.push(("office", self.office));
        for (r, &p) in self.rooms.iter().enumerate() {
            named.push((["room A", "room B", "room C", "room D"][r], p));
        }
        named.extend(self.decorations.iter().map(|&p| ("decoration", p)));
        for &(what, (x, y)) in &named {
            if x >= WIDTH || y >= HEIGHT {
                return Err(OfficeMapError::Outside { what, x, y });
            }
        }
        if self.coffees.is_empty() {
            return Err(OfficeMapError::NoCoffee);
        }
        let exclusive =
            |what: &str| what == "decoration" || what == "office" || what.starts_with("room");
        for (i, &(a, pa)) in named.iter().enumerate() {
            for &(b, pb) in &named[i + 1..] {
                let clash = pa == pb
                    && (a == "decoration"
                        || b == "decoration"
                        || (exclusive(a) && exclusive(b))
                        || (a == "agent" && exclusive(b) && b != "office"));
                if clash {
                    return Err(OfficeMapError::Shared {
                        a,
                        b,
                        x: pa.0,
                        y: pa.1,
                    });
                }
            }
        }
        Ok(())
    }

    /// Wall-respecting shortest-path length from every cell to `target` (`u16::MAX` where
    /// unreachable), by breadth-first search. Decorations are not obstacles.
    pub fn distances_to(target: Pos) -> [u16; CELLS] {
        Self::distances(target, &[])
    }

    /// As [`OfficeMap::distances_to`], but paths may not pass through this map's decorations
    /// (entering one ends the episode), except when the target is one.
    pub fn safe_distances_to(&self, target: Pos) -> [u16; CELLS] {
        Self::distances(target, &self.decorations)
    }

    fn distances(target: Pos, avoid: &[Pos]) -> [u16; CELLS] {
        let mut dist = [u16::MAX; CELLS];
        let mut queue = [0usize; CELLS];
        let (mut head, mut tail) = (0, 0);
        dist[index(target)] = 0;
        queue[tail] = index(target);
        tail += 1;
        while head < tail {
            let at = queue[head];
            head += 1;
            let pos = (at % WIDTH, at / WIDTH);
            for action in 0..4 {
                if blocked(pos, action) {
                    continue;
                }
                let from = moved(pos, action);
                let next = index(from);
                // BFS runs from the target outwards: `from` steps into `pos`, so only cells
                // that may be walked through are expanded.
                if dist[next] == u16::MAX && !avoid.contains(&from) {
                    dist[next] = dist[at] + 1;
                    queue[tail] = next;
                    tail += 1;
                }
            }
        }
        dist
    }
}

/// ISA's `_get_num_adjacent_locations`: how many of `others` lie among the 8 neighbours of `p`,
/// not counting an orthogonal neighbour behind a wall.
fn adjacent_count(p: Pos, others: &[Pos]) -> usize {
    others
        .iter()
        .filter(|&&o| {
            let (dx, dy) = (o.0.abs_diff(p.0), o.1.abs_diff(p.1));
            o != p && dx <= 1 && dy <= 1 && !wall_between(p, o)
        })
        .count()
}

/// The cell index `y·12 + x`.
pub const fn index(pos: Pos) -> usize {
    pos.1 * WIDTH + pos.0
}

/// Where `action` leads from `pos`, ignoring walls (the caller checks [`blocked`]).
fn moved(pos: Pos, action: usize) -> Pos {
    let (dx, dy) = ACTION_VEC[action];
    ((pos.0 as i32 + dx) as usize, (pos.1 as i32 + dy) as usize)
}

/// What the agent observes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OfficeObservation {
    /// One-hot cell (108) then has-coffee, has-mail, visited A, B, C, D (114 bytes).
    #[default]
    PositionAndFlags,
    /// One-hot cell alone (108 bytes).
    Position,
}

/// Which map to play on.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum MapSource {
    /// The paper's map.
    #[default]
    Paper,
    /// [`OfficeMap::random`] with this seed, fixed for the environment's life.
    Random(u64),
    /// An explicit map.
    Given(OfficeMap),
}

/// How to build an [`OfficeWorld`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OfficeWorldConfig {
    /// The task.
    pub task: OfficeTask,
    /// The map.
    pub map: MapSource,
    /// The observation.
    pub observation: OfficeObservation,
    /// Step limit.
    pub max_steps: u32,
}

impl Default for OfficeWorldConfig {
    fn default() -> Self {
        OfficeWorldConfig {
            task: OfficeTask::DeliverCoffee,
            map: MapSource::Paper,
            observation: OfficeObservation::PositionAndFlags,
            max_steps: 250,
        }
    }
}

/// Per-cell labels, as bits.
const COFFEE: u8 = 1;
const MAIL: u8 = 2;
const OFFICE: u8 = 4;
const DECORATION: u8 = 8;
const ROOM: u8 = 16; // rooms A..D are ROOM << r

/// The OfficeWorld environment (see the module documentation).
#[derive(Clone, Debug)]
pub struct OfficeWorld {
    config: OfficeWorldConfig,
    spec: EnvSpec,
    map: OfficeMap,
    labels: [u8; CELLS],
    pos: Pos,
    has_coffee: bool,
    has_mail: bool,
    visited: [bool; 4],
    step_count: u32,
}

impl OfficeWorld {
    /// Builds the environment; an explicit map is validated first.
    pub fn new(config: OfficeWorldConfig) -> Result<OfficeWorld, OfficeMapError> {
        let map = match &config.map {
            MapSource::Paper => OfficeMap::paper(),
            MapSource::Random(seed) => OfficeMap::random(*seed),
            MapSource::Given(map) => map.clone(),
        };
        map.validate()?;
        let mut labels = [0u8; CELLS];
        for &c in &map.coffees {
            labels[index(c)] |= COFFEE;
        }
        labels[index(map.mail)] |= MAIL;
        labels[index(map.office)] |= OFFICE;
        for (r, &p) in map.rooms.iter().enumerate() {
            labels[index(p)] |= ROOM << r;
        }
        for &d in &map.decorations {
            labels[index(d)] |= DECORATION;
        }
        let obs_len = match config.observation {
            OfficeObservation::PositionAndFlags => CELLS + 6,
            OfficeObservation::Position => CELLS,
        };
        let spec = EnvSpec {
            name: format!("OfficeWorld-{}", config.task.name()),
            obs_shape: vec![obs_len],
            obs_high: 1,
            obs_highs: Vec::new(),
            action_names: ACTION_NAMES.to_vec(),
        };
        Ok(OfficeWorld {
            pos: map.agent,
            config,
            spec,
            map,
            labels,
            has_coffee: false,
            has_mail: false,
            visited: [false; 4],
            step_count: 0,
        })
    }

    /// The map.
    pub fn map(&self) -> &OfficeMap {
        &self.map
    }

    /// The task.
    pub fn task(&self) -> OfficeTask {
        self.config.task
    }

    /// The agent's cell.
    pub fn agent_pos(&self) -> Pos {
        self.pos
    }

    /// Whether the agent has a coffee.
    pub fn has_coffee(&self) -> bool {
        self.has_coffee
    }

    /// Whether the agent has the mail.
    pub fn has_mail(&self) -> bool {
        self.has_mail
    }

    /// The room flags A, B, C, D (see the module documentation).
    pub fn visited(&self) -> [bool; 4] {
        self.visited
    }

    /// Steps taken in this episode.
    pub fn step_count(&self) -> u32 {
        self.step_count
    }

    /// Whether `pos` holds a decoration.
    pub fn is_decoration(&self, pos: Pos) -> bool {
        self.labels[index(pos)] & DECORATION != 0
    }

    /// Updates the task flags for entering the agent's cell.
    fn enter(&mut self) {
        let label = self.labels[index(self.pos)];
        self.has_coffee |= label & COFFEE != 0;
        self.has_mail |= label & MAIL != 0;
        let patrol = self.config.task.patrol_len();
        for r in 0..4 {
            if label & (ROOM << r) != 0 {
                let in_order = r >= patrol || self.visited[..r].iter().all(|&v| v);
                self.visited[r] |= in_order;
            }
        }
    }

    fn task_done(&self) -> bool {
        let at_office = self.pos == self.map.office;
        match self.config.task {
            OfficeTask::DeliverCoffee => at_office && self.has_coffee,
            OfficeTask::DeliverMail => at_office && self.has_mail,
            OfficeTask::DeliverCoffeeAndMail => at_office && self.has_coffee && self.has_mail,
            task => self.visited[..task.patrol_len()].iter().all(|&v| v),
        }
    }

    fn write_obs(&self, obs: &mut [u8]) {
        assert_eq!(obs.len(), self.spec.obs_len(), "observation buffer length");
        obs[..CELLS].fill(0);
        obs[index(self.pos)] = 1;
        if self.config.observation == OfficeObservation::PositionAndFlags {
            obs[CELLS] = self.has_coffee as u8;
            obs[CELLS + 1] = self.has_mail as u8;
            for r in 0..4 {
                obs[CELLS + 2 + r] = self.visited[r] as u8;
            }
        }
    }

    /// Draws the map as text, top row (y = 8) first: `|` and `-` walls, `@` the agent, `A`–`D`
    /// rooms, `f` coffee, `m` mail, `g` office, `n` decoration.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let horizontal = |out: &mut String, y_above: Option<usize>| {
            out.push('+');
            for x in 0..WIDTH {
                let wall = match y_above {
                    Some(y) => wall_between((x, y), (x, y - 1)),
                    None => true,
                };
                out.push_str(if wall { "-+" } else { " +" });
            }
            out.push('\n');
        };
        horizontal(&mut out, None);
        for y in (0..HEIGHT).rev() {
            out.push('|');
            for x in 0..WIDTH {
                let label = self.labels[index((x, y))];
                let c = if (x, y) == self.pos {
                    '@'
                } else if label & DECORATION != 0 {
                    'n'
                } else if let Some(r) = (0..4).find(|r| label & (ROOM << r) != 0) {
                    ['A', 'B', 'C', 'D'][r]
                } else if label & OFFICE != 0 {
                    'g'
                } else if label & COFFEE != 0 {
                    'f'
                } else if label & MAIL != 0 {
                    'm'
                } else {
                    '.'
                };
                out.push(c);
                let wall = x + 1 == WIDTH || wall_between((x, y), (x + 1, y));
                out.push(if wall { '|' } else { ' ' });
            }
            out.push('\n');
            if y > 0 {
                horizontal(&mut out, Some(y));
            }
        }
        horizontal(&mut out, None);
        out.push_str(&format!(
            "coffee: {}  mail: {}  visited A B C D: {:?}\n",
            self.has_coffee, self.has_mail, self.visited
        ));
        out
    }
}

impl crate::PlainEnvironment for OfficeWorld {}

impl Environment for OfficeWorld {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The map is fixed, so the seed changes nothing; it is accepted for the common API.
    fn reset(&mut self, _seed: Option<u64>, obs: &mut [u8]) {
        self.pos = self.map.agent;
        self.has_coffee = false;
        self.has_mail = false;
        self.visited = [false; 4];
        self.step_count = 0;
        self.enter();
        self.write_obs(obs);
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        assert!(action < 4, "OfficeWorld action {action} out of range");
        self.step_count += 1;
        if !blocked(self.pos, action) {
            self.pos = moved(self.pos, action);
            self.enter();
        }
        let (reward, terminated) = if self.is_decoration(self.pos) {
            (0.0, true)
        } else if self.task_done() {
            let fraction = self.step_count as f64 / self.config.max_steps as f64;
            (1.0 - 0.9 * fraction, true)
        } else {
            (0.0, false)
        };
        self.write_obs(obs);
        Step {
            reward,
            terminated,
            truncated: self.step_count >= self.config.max_steps,
        }
    }
}

/// The propositions of [`OfficeWorld`], for reward machines (bit `i` = letter `'a' + i`): the
/// reward-machines repository's letters, with this crate's room labels (ISA's paper map: B at
/// (10,1), D at (1,7)) and `e` for the mail (ISA draws it `m`).
pub const PROPOSITIONS: [Proposition; 8] = [
    Proposition {
        letter: 'a',
        meaning: "the agent is in room A",
    },
    Proposition {
        letter: 'b',
        meaning: "the agent is in room B",
    },
    Proposition {
        letter: 'c',
        meaning: "the agent is in room C",
    },
    Proposition {
        letter: 'd',
        meaning: "the agent is in room D",
    },
    Proposition {
        letter: 'e',
        meaning: "the agent is at the mail",
    },
    Proposition {
        letter: 'f',
        meaning: "the agent is at a coffee machine",
    },
    Proposition {
        letter: 'g',
        meaning: "the agent is at the office",
    },
    Proposition {
        letter: 'n',
        meaning: "the agent is on a decoration",
    },
];

/// The labels of the agent's cell, as the reference's `get_true_propositions` (several at
/// once where a random map puts a coffee, the mail or a room on one cell). They describe where
/// the agent stands, not task progress: the flags of the observation are the environment's own.
impl Labelled for OfficeWorld {
    fn propositions(&self) -> &'static [Proposition] {
        &PROPOSITIONS
    }

    fn labels(&self) -> u32 {
        cell_labels(self.labels[index(self.pos)])
    }

    /// The labels of the map's cells: one letter per cell (or none) on the paper's map, more
    /// where a random map puts several objects on one cell.
    fn label_sets(&self) -> Vec<u32> {
        let mut sets: Vec<u32> = self.labels.iter().map(|&c| cell_labels(c)).collect();
        sets.sort_unstable();
        sets.dedup();
        sets
    }
}

/// The propositions of a cell's contents (the bits of [`OfficeWorld`]'s label table).
fn cell_labels(cell: u8) -> u32 {
    let mut labels = 0;
    if cell & COFFEE != 0 {
        labels |= label_bit('f');
    }
    if cell & MAIL != 0 {
        labels |= label_bit('e');
    }
    if cell & OFFICE != 0 {
        labels |= label_bit('g');
    }
    if cell & DECORATION != 0 {
        labels |= label_bit('n');
    }
    for r in 0..4 {
        if cell & (ROOM << r) != 0 {
            labels |= label_bit('a') << r;
        }
    }
    labels
}

impl fmt::Display for OfficeWorld {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render())
    }
}

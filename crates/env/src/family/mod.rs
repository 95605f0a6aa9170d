//! MiniGrid's key/door/box/ball family, exact to MiniGrid 3.2.0 seed for seed and step for step:
//! `MiniGrid-Unlock-v0`, `-UnlockPickup-v0`, `-BlockedUnlockPickup-v0`, the six
//! `-KeyCorridorS{3,4,5,6}R{1,2,3}-v0` MiniGrid registers and `-ObstructedMaze-1Dl/1Dlh/1Dlhb-v0`.
//!
//! [`FamilyEnv::reset`] with `Some(seed)` is Gymnasium's `env.reset(seed=seed)`: a new
//! `Generator(PCG64(SeedSequence(seed)))` ([`crate::np_random`]) from which the id's
//! `_gen_grid` draws, in MiniGrid's order, the same numbers MiniGrid draws, so the layout (grid,
//! box contents, agent pose, mission, target) is MiniGrid's; `None` continues the stream, half-
//! used 32-bit word included, as `env.reset()` does. A new environment is seeded with 0
//! (Gymnasium would seed from the OS), so reset it with a seed to match MiniGrid.
//!
//! The dynamics are `MiniGridEnv.step` with the env's own success test after it: `step_count`
//! counts first; the cell in front is read before acting; one object carried at a time; drop
//! only onto an empty cell; toggle opens/closes doors (a locked one only with a key of its
//! colour, which stays carried) and turns a box into its contents, or nothing. Success —
//! reward `1 − 0.9·(step_count / max_steps)`, `terminated` — is toggling with the target door
//! open (Unlock) or picking up the target object itself, **by identity** (the others:
//! UnlockPickup's empty box toggled away is gone for good). `truncated` is `step_count ≥
//! max_steps`, so success on the last step sets both. The observation is MiniGrid's
//! `obs["image"]`, the 7×7×3 view with visibility as [`DoorKey`](crate::DoorKey)'s (the same
//! code, [`crate::minigrid`]), the carried object at view cell (3, 6).
//!
//! Inside: `world` (grid, object ids and box contents, base dynamics), `room_grid` (MiniGrid's
//! `RoomGrid` helpers and random draws) and `generate` (the per-id `_gen_grid`s).
//! Everything is allocated at construction; `reset` and `step` allocate nothing.
//!
//! ```
//! use srdqn_env::family::{FamilyEnv, MiniGridId, Mission};
//! use srdqn_env::Environment;
//!
//! let mut env = FamilyEnv::new(MiniGridId::from_name("MiniGrid-KeyCorridorS3R1-v0").unwrap());
//! let mut obs = vec![0u8; env.spec().obs_len()];
//! env.reset(Some(0), &mut obs);
//! // MiniGrid's seed 0: the agent in the middle of the 7×3 strip, facing down.
//! assert_eq!((env.agent_pos(), env.agent_dir()), ((3, 1), 1));
//! assert_eq!(env.mission().text(), "pick up the purple ball");
//! assert_eq!(env.target_pos(), Some((5, 1)));
//! ```

mod generate;
mod room_grid;
mod world;

use std::fmt;

use crate::minigrid::{
    Action, ActionSet, BOX, Cell, DOOR, OPEN, VIEW, VIEW_LEN, success_reward, view_highs,
};
use crate::np_random::Pcg64;
use crate::{EnvSpec, Environment, Labelled, Proposition, Step, label_bit};

use room_grid::{Draws, RoomGrid};
pub use world::ObjectId;
use world::World;

/// The 12 MiniGrid ids of the family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MiniGridId {
    /// `MiniGrid-Unlock-v0`: open the locked door (its key is in the agent's room).
    Unlock,
    /// `MiniGrid-UnlockPickup-v0`: pick up the box behind the locked door.
    UnlockPickup,
    /// `MiniGrid-BlockedUnlockPickup-v0`: as UnlockPickup, a ball in front of the door.
    BlockedUnlockPickup,
    /// `MiniGrid-KeyCorridorS3R1-v0`: rooms of side 3, one row.
    KeyCorridorS3R1,
    /// `MiniGrid-KeyCorridorS3R2-v0`.
    KeyCorridorS3R2,
    /// `MiniGrid-KeyCorridorS3R3-v0`.
    KeyCorridorS3R3,
    /// `MiniGrid-KeyCorridorS4R3-v0`.
    KeyCorridorS4R3,
    /// `MiniGrid-KeyCorridorS5R3-v0`.
    KeyCorridorS5R3,
    /// `MiniGrid-KeyCorridorS6R3-v0`.
    KeyCorridorS6R3,
    /// `MiniGrid-ObstructedMaze-1Dl-v0`: the blue ball behind a locked door, its key lying free.
    ObstructedMaze1Dl,
    /// `MiniGrid-ObstructedMaze-1Dlh-v0`: the key hidden in a box.
    ObstructedMaze1Dlh,
    /// `MiniGrid-ObstructedMaze-1Dlhb-v0`: the key in a box, the door blocked by a ball.
    ObstructedMaze1Dlhb,
}

impl MiniGridId {
    /// All 12, in the order of the fixtures.
    pub const ALL: [MiniGridId; 12] = [
        MiniGridId::Unlock,
        MiniGridId::UnlockPickup,
        MiniGridId::BlockedUnlockPickup,
        MiniGridId::KeyCorridorS3R1,
        MiniGridId::KeyCorridorS3R2,
        MiniGridId::KeyCorridorS3R3,
        MiniGridId::KeyCorridorS4R3,
        MiniGridId::KeyCorridorS5R3,
        MiniGridId::KeyCorridorS6R3,
        MiniGridId::ObstructedMaze1Dl,
        MiniGridId::ObstructedMaze1Dlh,
        MiniGridId::ObstructedMaze1Dlhb,
    ];

    /// MiniGrid's id, e.g. `MiniGrid-Unlock-v0`.
    pub const fn name(self) -> &'static str {
        match self {
            MiniGridId::Unlock => "MiniGrid-Unlock-v0",
            MiniGridId::UnlockPickup => "MiniGrid-UnlockPickup-v0",
            MiniGridId::BlockedUnlockPickup => "MiniGrid-BlockedUnlockPickup-v0",
            MiniGridId::KeyCorridorS3R1 => "MiniGrid-KeyCorridorS3R1-v0",
            MiniGridId::KeyCorridorS3R2 => "MiniGrid-KeyCorridorS3R2-v0",
            MiniGridId::KeyCorridorS3R3 => "MiniGrid-KeyCorridorS3R3-v0",
            MiniGridId::KeyCorridorS4R3 => "MiniGrid-KeyCorridorS4R3-v0",
            MiniGridId::KeyCorridorS5R3 => "MiniGrid-KeyCorridorS5R3-v0",
            MiniGridId::KeyCorridorS6R3 => "MiniGrid-KeyCorridorS6R3-v0",
            MiniGridId::ObstructedMaze1Dl => "MiniGrid-ObstructedMaze-1Dl-v0",
            MiniGridId::ObstructedMaze1Dlh => "MiniGrid-ObstructedMaze-1Dlh-v0",
            MiniGridId::ObstructedMaze1Dlhb => "MiniGrid-ObstructedMaze-1Dlhb-v0",
        }
    }

    /// The id MiniGrid calls `name` (exactly, e.g. `MiniGrid-KeyCorridorS4R3-v0`).
    pub fn from_name(name: &str) -> Result<MiniGridId, FamilyError> {
        MiniGridId::ALL
            .into_iter()
            .find(|id| id.name() == name)
            .ok_or_else(|| FamilyError::UnknownId(name.to_string()))
    }

    /// Side of each room, walls included (`room_size`).
    pub const fn room_size(self) -> usize {
        match self {
            MiniGridId::KeyCorridorS3R1
            | MiniGridId::KeyCorridorS3R2
            | MiniGridId::KeyCorridorS3R3 => 3,
            MiniGridId::KeyCorridorS4R3 => 4,
            MiniGridId::KeyCorridorS5R3 => 5,
            _ => 6,
        }
    }

    /// Columns of rooms (`num_cols`): 3 for KeyCorridor, 2 for the others.
    pub const fn cols(self) -> usize {
        if self.is_key_corridor() { 3 } else { 2 }
    }

    /// Rows of rooms (`num_rows`).
    pub const fn rows(self) -> usize {
        match self {
            MiniGridId::KeyCorridorS3R1 => 1,
            MiniGridId::KeyCorridorS3R2 => 2,
            MiniGridId::KeyCorridorS3R3
            | MiniGridId::KeyCorridorS4R3
            | MiniGridId::KeyCorridorS5R3
            | MiniGridId::KeyCorridorS6R3 => 3,
            _ => 1,
        }
    }

    /// Grid width, walls included: `(room_size − 1)·cols + 1`.
    pub const fn width(self) -> usize {
        (self.room_size() - 1) * self.cols() + 1
    }

    /// Grid height, walls included: `(room_size − 1)·rows + 1`.
    pub const fn height(self) -> usize {
        (self.room_size() - 1) * self.rows() + 1
    }

    /// MiniGrid's step limit: 8·s² (Unlock, UnlockPickup), 16·s² (BlockedUnlockPickup),
    /// 30·S² (KeyCorridor), 4·2·s² (ObstructedMaze), s the room size.
    pub const fn max_steps(self) -> u32 {
        let s = self.room_size() as u32;
        match self {
            MiniGridId::Unlock | MiniGridId::UnlockPickup => 8 * s * s,
            MiniGridId::BlockedUnlockPickup => 16 * s * s,
            MiniGridId::ObstructedMaze1Dl
            | MiniGridId::ObstructedMaze1Dlh
            | MiniGridId::ObstructedMaze1Dlhb => 4 * 2 * s * s,
            _ => 30 * s * s,
        }
    }

    const fn is_key_corridor(self) -> bool {
        matches!(
            self,
            MiniGridId::KeyCorridorS3R1
                | MiniGridId::KeyCorridorS3R2
                | MiniGridId::KeyCorridorS3R3
                | MiniGridId::KeyCorridorS4R3
                | MiniGridId::KeyCorridorS5R3
                | MiniGridId::KeyCorridorS6R3
        )
    }
}

impl fmt::Display for MiniGridId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a family environment could not be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FamilyError {
    /// Not one of the 12 ids.
    #[error(
        "{0:?} is not a MiniGrid id of the key/door/box/ball family (MiniGrid-Unlock-v0, \
         -UnlockPickup-v0, -BlockedUnlockPickup-v0, -KeyCorridorS3R1/S3R2/S3R3/S4R3/S5R3/S6R3-v0, \
         -ObstructedMaze-1Dl/1Dlh/1Dlhb-v0)"
    )]
    UnknownId(String),
}

/// A layout's mission: MiniGrid's `mission` string, as data a feature map can read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mission {
    /// "open the door" (Unlock).
    OpenTheDoor,
    /// "pick up the {colour} {object}": a box (UnlockPickup, BlockedUnlockPickup) or a ball
    /// (KeyCorridor, ObstructedMaze).
    PickUp {
        /// Object code: [`BOX`] or [`BALL`](crate::minigrid::BALL) (any other code reads as a ball).
        object: u8,
        /// Colour code (`COLOR_TO_IDX`).
        color: u8,
    },
}

/// "pick up the {c} box" and "… ball" for every colour code, so a mission is a `&'static str`.
const PICK_UP_BOX: [&str; 6] = [
    "pick up the red box",
    "pick up the green box",
    "pick up the blue box",
    "pick up the purple box",
    "pick up the yellow box",
    "pick up the grey box",
];
const PICK_UP_BALL: [&str; 6] = [
    "pick up the red ball",
    "pick up the green ball",
    "pick up the blue ball",
    "pick up the purple ball",
    "pick up the yellow ball",
    "pick up the grey ball",
];

impl Mission {
    /// MiniGrid's mission string.
    pub fn text(self) -> &'static str {
        match self {
            Mission::OpenTheDoor => "open the door",
            Mission::PickUp { object, color } => {
                let table = if object == BOX {
                    &PICK_UP_BOX
                } else {
                    &PICK_UP_BALL
                };
                table.get(color as usize).copied().unwrap_or("pick up ?")
            }
        }
    }

    /// The kind of object the mission is about: [`DOOR`], [`BOX`] or [`BALL`](crate::minigrid::BALL).
    pub fn object(self) -> u8 {
        match self {
            Mission::OpenTheDoor => DOOR,
            Mission::PickUp { object, .. } => object,
        }
    }

    /// The colour the mission names (none for "open the door").
    pub fn color(self) -> Option<u8> {
        match self {
            Mission::OpenTheDoor => None,
            Mission::PickUp { color, .. } => Some(color),
        }
    }
}

impl fmt::Display for Mission {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.text())
    }
}

/// What a [`FamilyEnv`] observes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FamilyObservation {
    /// MiniGrid's `image`: the 7×7×3 view (147 bytes), as `ImgObsWrapper`.
    #[default]
    Image,
    /// The view, then the mission as a 50th cell: `[verb, object, colour]` — verb
    /// [`MISSION_PICK_UP`] or [`MISSION_OPEN`], the object's MiniGrid code, its colour code
    /// (the target door's for "open the door"); shape `[50, 3]`, 150 bytes. What a feature map
    /// reads the mission from (MiniGrid gives it as text beside the image).
    ImageAndMission,
}

/// The mission cell's verb "pick up".
pub const MISSION_PICK_UP: u8 = 0;
/// The mission cell's verb "open".
pub const MISSION_OPEN: u8 = 1;

/// One of the family's environments (see the module documentation).
#[derive(Clone, Debug)]
pub struct FamilyEnv {
    id: MiniGridId,
    actions: ActionSet,
    observation: FamilyObservation,
    /// The mission as the observation's 50th cell ([`FamilyObservation::ImageAndMission`]).
    mission_cell: [u8; 3],
    /// The door that was locked at reset (every id has one), for the `o` label.
    locked_door: Option<(usize, usize)>,
    spec: EnvSpec,
    rng: Pcg64,
    rooms: RoomGrid,
    world: World,
    mission: Mission,
    /// The object whose pickup succeeds (or the door whose opening does).
    target: ObjectId,
    /// Where the target was at reset (the target door never moves).
    target_start: (usize, usize),
    step_count: u32,
    max_steps: u32,
}

impl FamilyEnv {
    /// The environment `id` with MiniGrid's seven actions.
    pub fn new(id: MiniGridId) -> FamilyEnv {
        FamilyEnv::with_actions(id, ActionSet::Minigrid)
    }

    /// The environment `id` with the given action set (the paper's five: left, right, forward,
    /// pickup, toggle; or MiniGrid's seven).
    pub fn with_actions(id: MiniGridId, actions: ActionSet) -> FamilyEnv {
        let rooms = RoomGrid::new(id.room_size(), id.cols(), id.rows());
        let world = World::new(rooms.width(), rooms.height());
        let spec = EnvSpec {
            name: id.name().to_string(),
            obs_shape: vec![VIEW, VIEW, 3],
            obs_high: crate::minigrid::AGENT,
            obs_highs: view_highs(),
            action_names: actions.actions().iter().map(|a| a.name()).collect(),
        };
        let mut env = FamilyEnv {
            id,
            actions,
            observation: FamilyObservation::Image,
            mission_cell: [0; 3],
            locked_door: None,
            spec,
            rng: Pcg64::from_seed(0),
            rooms,
            world,
            mission: Mission::OpenTheDoor,
            target: 0,
            target_start: (0, 0),
            step_count: 0,
            max_steps: id.max_steps(),
        };
        // A layout from the start, so the accessors describe a world before the first reset.
        env.generate();
        env.rng = Pcg64::from_seed(0);
        env
    }

    /// This environment observing `observation`.
    pub fn with_observation(mut self, observation: FamilyObservation) -> FamilyEnv {
        self.observation = observation;
        if observation == FamilyObservation::ImageAndMission {
            self.spec.obs_shape = vec![VIEW * VIEW + 1, 3];
            // Verb up to "open", object up to the agent's code, colour up to grey.
            self.spec.obs_highs.extend_from_slice(&[
                MISSION_OPEN,
                crate::minigrid::AGENT,
                crate::minigrid::GREY,
            ]);
        }
        self
    }

    /// This environment with a step limit of `max_steps` (at least 1) instead of MiniGrid's.
    pub fn with_max_steps(mut self, max_steps: u32) -> FamilyEnv {
        self.max_steps = max_steps.max(1);
        self
    }

    /// What it observes.
    pub fn observation(&self) -> FamilyObservation {
        self.observation
    }

    /// The environment MiniGrid calls `name`, with the given action set.
    pub fn from_name(name: &str, actions: ActionSet) -> Result<FamilyEnv, FamilyError> {
        Ok(FamilyEnv::with_actions(
            MiniGridId::from_name(name)?,
            actions,
        ))
    }

    fn generate(&mut self) {
        let task = generate::generate(
            self.id,
            &mut self.rooms,
            &mut self.world,
            &mut Draws(&mut self.rng),
        );
        self.mission = task.mission;
        self.target = task.target;
        self.target_start = task.target_pos;
        self.step_count = 0;
        self.locked_door = (0..self.height())
            .flat_map(|y| (0..self.width()).map(move |x| (x, y)))
            .find(|&(x, y)| {
                let c = self.cell(x as i64, y as i64);
                c.object == DOOR && c.state == crate::minigrid::LOCKED
            });
        self.mission_cell = match self.mission {
            Mission::OpenTheDoor => {
                let (x, y) = self.target_start;
                [MISSION_OPEN, DOOR, self.cell(x as i64, y as i64).color]
            }
            Mission::PickUp { object, color } => [MISSION_PICK_UP, object, color],
        };
    }

    /// Which id this is.
    pub fn id(&self) -> MiniGridId {
        self.id
    }

    /// The action set.
    pub fn action_set(&self) -> ActionSet {
        self.actions
    }

    /// Grid width, walls included.
    pub fn width(&self) -> usize {
        self.world.grid.width()
    }

    /// Grid height, walls included.
    pub fn height(&self) -> usize {
        self.world.grid.height()
    }

    /// The cell at `(x, y)` in MiniGrid's codes (the agent is not in the grid); outside the
    /// map, a wall.
    pub fn cell(&self, x: i64, y: i64) -> Cell {
        self.world.grid.get_or_wall(x, y)
    }

    /// The identity of the object at `(x, y)`: 0 for none (empty, wall, outside the map).
    pub fn object_id(&self, x: i64, y: i64) -> ObjectId {
        self.on_map(x, y)
            .map_or(0, |(x, y)| self.world.tag(x, y).id)
    }

    /// What the box at `(x, y)` holds (`None` for an empty box, or no box).
    pub fn contents(&self, x: i64, y: i64) -> Option<Cell> {
        self.on_map(x, y)
            .and_then(|(x, y)| self.world.tag(x, y).contents)
            .map(|(cell, _)| cell)
    }

    fn on_map(&self, x: i64, y: i64) -> Option<(usize, usize)> {
        (x >= 0 && y >= 0 && (x as usize) < self.width() && (y as usize) < self.height())
            .then_some((x as usize, y as usize))
    }

    /// The agent's column and row.
    pub fn agent_pos(&self) -> (usize, usize) {
        self.world.agent
    }

    /// The agent's heading (0 = +x, 1 = +y, 2 = −x, 3 = −y).
    pub fn agent_dir(&self) -> u8 {
        self.world.dir
    }

    /// What the agent carries.
    pub fn carrying(&self) -> Option<Cell> {
        self.world.carrying
    }

    /// The identity of the carried object (0: nothing).
    pub fn carrying_id(&self) -> ObjectId {
        self.world.carrying.map_or(0, |_| self.world.carried.id)
    }

    /// What the carried box holds, if the agent carries a box holding something.
    pub fn carrying_contents(&self) -> Option<Cell> {
        self.world
            .carrying
            .and(self.world.carried.contents)
            .map(|(cell, _)| cell)
    }

    /// The layout's mission.
    pub fn mission(&self) -> Mission {
        self.mission
    }

    /// The identity of the target: the object whose pickup succeeds, or Unlock's door.
    pub fn target_id(&self) -> ObjectId {
        self.target
    }

    /// Where the target lies now: `None` once it is carried or gone (an empty target box
    /// toggled away).
    pub fn target_pos(&self) -> Option<(usize, usize)> {
        if self.world.tag(self.target_start.0, self.target_start.1).id == self.target {
            return Some(self.target_start);
        }
        self.world.find(self.target)
    }

    /// Steps taken in this episode.
    pub fn step_count(&self) -> u32 {
        self.step_count
    }

    /// The step limit.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// Applies one MiniGrid action (`MiniGridEnv.step`, then the env's success test),
    /// whatever the configured action set.
    pub fn step_minigrid(&mut self, action: Action, obs: &mut [u8]) -> Step {
        self.step_count += 1;
        self.world.act(action);
        let success = match self.mission {
            Mission::OpenTheDoor => {
                let door = self
                    .world
                    .grid
                    .get(self.target_start.0, self.target_start.1);
                action == Action::Toggle && door.object == DOOR && door.state == OPEN
            }
            Mission::PickUp { .. } => action == Action::Pickup && self.carrying_id() == self.target,
        };
        let reward = if success {
            success_reward(self.step_count, self.max_steps)
        } else {
            0.0
        };
        self.write_obs(obs);
        Step {
            reward,
            terminated: success,
            truncated: self.step_count >= self.max_steps,
        }
    }

    fn write_obs(&self, obs: &mut [u8]) {
        let (view, mission) = obs.split_at_mut(VIEW_LEN);
        self.world
            .grid
            .write_view(self.world.agent, self.world.dir, self.world.carrying, view);
        if self.observation == FamilyObservation::ImageAndMission {
            mission.copy_from_slice(&self.mission_cell);
        }
    }

    /// Draws the world as text, one row per line, two characters a cell
    /// ([`crate::minigrid::glyph`]: `##` wall, `K`/`A`/`B` key/ball/box and `D`/`d`/`_`
    /// locked/closed/open door followed by the colour's letter, grey `a`), the agent as an
    /// arrow; then what it carries and the mission.
    pub fn render(&self) -> String {
        let mut out = String::new();
        self.world
            .grid
            .render_rows(self.world.agent, self.world.dir, &mut out);
        match self.world.carrying {
            Some(c) => out.push_str(&format!("carrying: {}\n", c.describe())),
            None => out.push_str("carrying: nothing\n"),
        }
        out.push_str(&format!("mission: {}\n", self.mission));
        out
    }
}

/// The propositions of [`FamilyEnv`]'s labels, for reward machines.
pub const PROPOSITIONS: [Proposition; 3] = [
    Proposition {
        letter: 'k',
        meaning: "the agent carries a key",
    },
    Proposition {
        letter: 'o',
        meaning: "the door that was locked at the start is open",
    },
    Proposition {
        letter: 't',
        meaning: "the agent carries the object the mission asks for (the step that picks it \
                  up, which terminates the episode)",
    },
];

/// `k`: a key is carried; `o`: the layout's locked door (every id has one) is open — in Unlock
/// the step that opens it terminates the episode; `t`: the mission's target is carried.
impl Labelled for FamilyEnv {
    fn propositions(&self) -> &'static [Proposition] {
        &PROPOSITIONS
    }

    fn labels(&self) -> u32 {
        let mut labels = 0;
        if self
            .carrying()
            .is_some_and(|c| c.object == crate::minigrid::KEY)
        {
            labels |= label_bit('k');
        }
        if let Some((x, y)) = self.locked_door
            && self.cell(x as i64, y as i64).state == OPEN
        {
            labels |= label_bit('o');
        }
        if self.carrying().is_some() && self.carrying_id() == self.target_id() {
            labels |= label_bit('t');
        }
        labels
    }
}

impl crate::PlainEnvironment for FamilyEnv {}

impl Environment for FamilyEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        if let Some(seed) = seed {
            self.rng = Pcg64::from_seed(u128::from(seed));
        }
        self.generate();
        self.write_obs(obs);
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        let action = self.actions.actions()[action];
        self.step_minigrid(action, obs)
    }
}

impl fmt::Display for FamilyEnv {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render())
    }
}

//! MiniGrid's `RoomGrid` (`minigrid/core/roomgrid.py`) and the random helpers of
//! `MiniGridEnv` it draws with, in MiniGrid's exact order of draws: rooms and door positions,
//! `place_obj`, `place_in_room`, `add_object`, `add_door`, `remove_wall`, `place_agent` and
//! `connect_all`.
//!
//! Rooms are kept in a fixed array (at most 3 × 3), so building a layout allocates nothing.
//! MiniGrid gives up on a placement after 1000 tries and on `connect_all` after 5000 rounds
//! (`RecursionError`); every room of these ids has free cells and every side can get a door, so
//! those bounds are never reached and the loops here simply go on until they succeed.

use crate::minigrid::{CLOSED, COLORS_BY_NAME, Cell, DIR_TO_VEC, LOCKED, PaddedGrid, WALL};
use crate::np_random::Pcg64;

use super::world::{NOWHERE, ObjectId, World};

/// MiniGrid's `_rand_*` helpers on `self.np_random`.
pub(crate) struct Draws<'a>(pub(crate) &'a mut Pcg64);

impl Draws<'_> {
    /// `_rand_int(low, high)`: `integers(low, high)`, `high` excluded (no draw for one value).
    pub(crate) fn int(&mut self, low: usize, high: usize) -> usize {
        self.0.integers(low as i64, high as i64) as usize
    }

    /// `_rand_color()`: `_rand_elem(COLOR_NAMES)` over the names sorted alphabetically.
    pub(crate) fn color(&mut self) -> u8 {
        COLORS_BY_NAME[self.int(0, COLORS_BY_NAME.len())]
    }

    /// `_rand_subset(COLOR_NAMES, 6)`: `_rand_elem` on the remaining names, six times (the
    /// sixth, from a single name, draws nothing).
    pub(crate) fn color_permutation(&mut self) -> [u8; 6] {
        let mut left = COLORS_BY_NAME;
        let mut n = left.len();
        let mut out = [0u8; 6];
        for o in &mut out {
            let k = self.int(0, n);
            *o = left[k];
            // `list.remove`: the later names move down one place.
            left.copy_within(k + 1..n, k);
            n -= 1;
        }
        out
    }
}

/// The most rooms of any id (KeyCorridor's 3 × 3).
const MAX_ROOMS: usize = 9;

/// One room of the grid.
#[derive(Clone, Copy, Debug, Default)]
struct Room {
    /// Top-left corner (on the walls).
    top: (usize, usize),
    /// Where a door to the neighbour on each side (right, down, left, up) would go; `None`
    /// without a neighbour.
    door_pos: [Option<(usize, usize)>; 4],
    /// `room.doors[k]` is truthy: a door (even a locked one) or a removed wall on side `k`.
    connected: [bool; 4],
    /// Behind a locked door (`add_door(locked=True)` marks only the room it was called on).
    locked: bool,
}

/// A grid of `cols × rows` square rooms of side `size` (walls included) that share their walls.
#[derive(Clone, Debug)]
pub(crate) struct RoomGrid {
    size: usize,
    cols: usize,
    rows: usize,
    rooms: [Room; MAX_ROOMS],
}

impl RoomGrid {
    /// The room layout of a `cols × rows` grid (at most 9 rooms, side at least 3).
    pub(crate) fn new(size: usize, cols: usize, rows: usize) -> RoomGrid {
        debug_assert!(size >= 3 && cols * rows <= MAX_ROOMS);
        RoomGrid {
            size,
            cols,
            rows,
            rooms: [Room::default(); MAX_ROOMS],
        }
    }

    /// `(room_size − 1)·cols + 1`.
    pub(crate) fn width(&self) -> usize {
        (self.size - 1) * self.cols + 1
    }

    /// `(room_size − 1)·rows + 1`.
    pub(crate) fn height(&self) -> usize {
        (self.size - 1) * self.rows + 1
    }

    fn room(&self, i: usize, j: usize) -> &Room {
        &self.rooms[j * self.cols + i]
    }

    fn room_mut(&mut self, i: usize, j: usize) -> &mut Room {
        &mut self.rooms[j * self.cols + i]
    }

    /// The neighbour of room `(i, j)` on side `k` (right, down, left, up).
    fn neighbor(&self, i: usize, j: usize, k: usize) -> Option<(usize, usize)> {
        match k {
            0 if i + 1 < self.cols => Some((i + 1, j)),
            1 if j + 1 < self.rows => Some((i, j + 1)),
            2 if i > 0 => Some((i - 1, j)),
            3 if j > 0 => Some((i, j - 1)),
            _ => None,
        }
    }

    /// `RoomGrid._gen_grid`: an empty grid, every room's walls, the door positions (room by
    /// room, rows outer; right wall then bottom wall, each one draw; left and top are the
    /// neighbours'), and the agent at the default pose, heading 0.
    pub(crate) fn generate(&mut self, world: &mut World, draws: &mut Draws) {
        world.clear();
        let s = self.size;
        for j in 0..self.rows {
            for i in 0..self.cols {
                let top = (i * (s - 1), j * (s - 1));
                *self.room_mut(i, j) = Room {
                    top,
                    ..Room::default()
                };
                // Grid.wall_rect(top, s, s).
                for d in 0..s {
                    world.put_wall(top.0 + d, top.1);
                    world.put_wall(top.0 + d, top.1 + s - 1);
                    world.put_wall(top.0, top.1 + d);
                    world.put_wall(top.0 + s - 1, top.1 + d);
                }
            }
        }
        for j in 0..self.rows {
            for i in 0..self.cols {
                let top = self.room(i, j).top;
                let (low_x, low_y) = (top.0 + 1, top.1 + 1);
                let (max_x, max_y) = (top.0 + s - 1, top.1 + s - 1);
                if i + 1 < self.cols {
                    let y = draws.int(low_y, max_y);
                    self.room_mut(i, j).door_pos[0] = Some((max_x, y));
                }
                if j + 1 < self.rows {
                    let x = draws.int(low_x, max_x);
                    self.room_mut(i, j).door_pos[1] = Some((x, max_y));
                }
                if i > 0 {
                    self.room_mut(i, j).door_pos[2] = self.room(i - 1, j).door_pos[0];
                }
                if j > 0 {
                    self.room_mut(i, j).door_pos[3] = self.room(i, j - 1).door_pos[1];
                }
            }
        }
        world.agent = (
            (self.cols / 2) * (s - 1) + s / 2,
            (self.rows / 2) * (s - 1) + s / 2,
        );
        world.dir = 0;
    }

    /// `MiniGridEnv.place_obj(obj, top, size, reject_fn)`: x then y uniformly over the
    /// rectangle (clipped to the grid), until the cell is empty, is not the agent's and, when
    /// `near_agent` rejects, is at Manhattan distance 2 or more from the agent's current
    /// position (`reject_next_to`). Returns the cell; puts nothing there.
    fn find_free(
        world: &World,
        draws: &mut Draws,
        top: (usize, usize),
        size: (usize, usize),
        near_agent: bool,
    ) -> (usize, usize) {
        let (width, height) = (world.grid.width(), world.grid.height());
        loop {
            let x = draws.int(top.0, (top.0 + size.0).min(width));
            let y = draws.int(top.1, (top.1 + size.1).min(height));
            if !world.grid.get(x, y).is_empty() || (x, y) == world.agent {
                continue;
            }
            if near_agent {
                let distance = (x as i64 - world.agent.0 as i64).abs()
                    + (y as i64 - world.agent.1 as i64).abs();
                if distance < 2 {
                    continue;
                }
            }
            return (x, y);
        }
    }

    /// `place_in_room(i, j, obj)`: `place_obj` over the room, walls included (they are
    /// rejected as occupied), with `reject_next_to`. Returns the object's id and position.
    pub(crate) fn place_in_room(
        &self,
        world: &mut World,
        draws: &mut Draws,
        (i, j): (usize, usize),
        cell: Cell,
        contents: Option<Cell>,
    ) -> (ObjectId, (usize, usize)) {
        let top = self.room(i, j).top;
        let (x, y) = Self::find_free(world, draws, top, (self.size, self.size), true);
        (world.put_new(x, y, cell, contents), (x, y))
    }

    /// `add_object(i, j, kind, color)`: the colour drawn when not given, then `place_in_room`.
    pub(crate) fn add_object(
        &self,
        world: &mut World,
        draws: &mut Draws,
        room: (usize, usize),
        kind: u8,
        color: Option<u8>,
    ) -> (ObjectId, Cell, (usize, usize)) {
        let color = color.unwrap_or_else(|| draws.color());
        let cell = Cell::new(kind, color, 0);
        let (id, pos) = self.place_in_room(world, draws, room, cell, None);
        (id, cell, pos)
    }

    /// `add_door(i, j, door_idx=k, color, locked)` with the side and lock given: the colour
    /// drawn when not given; a closed (or locked) door at the side's position, the side
    /// connected on both rooms, `locked` set on room `(i, j)` only.
    pub(crate) fn add_door(
        &mut self,
        world: &mut World,
        draws: &mut Draws,
        (i, j): (usize, usize),
        k: usize,
        color: Option<u8>,
        locked: bool,
    ) -> (ObjectId, Cell, (usize, usize)) {
        let color = color.unwrap_or_else(|| draws.color());
        let (x, y) = self.room(i, j).door_pos[k].expect("add_door on a side with a neighbour");
        let (ni, nj) = self
            .neighbor(i, j, k)
            .expect("a door position has a neighbour");
        let cell = Cell::door(color, if locked { LOCKED } else { CLOSED });
        let id = world.put_new(x, y, cell, None);
        let room = self.room_mut(i, j);
        room.locked = locked;
        room.connected[k] = true;
        self.room_mut(ni, nj).connected[(k + 2) % 4] = true;
        (id, cell, (x, y))
    }

    /// `remove_wall(i, j, k)`: empties the `size − 2` wall cells between the corners of side
    /// `k` and connects the two rooms. No draws.
    pub(crate) fn remove_wall(&mut self, world: &mut World, (i, j): (usize, usize), k: usize) {
        let (tx, ty) = self.room(i, j).top;
        let s = self.size;
        for d in 1..s - 1 {
            let (x, y) = match k {
                0 => (tx + s - 1, ty + d),
                1 => (tx + d, ty + s - 1),
                2 => (tx, ty + d),
                _ => (tx + d, ty),
            };
            world.remove(x, y);
        }
        let (ni, nj) = self
            .neighbor(i, j, k)
            .expect("remove_wall towards a neighbour");
        self.room_mut(i, j).connected[k] = true;
        self.room_mut(ni, nj).connected[(k + 2) % 4] = true;
    }

    /// `RoomGrid.place_agent(i, j)`: `MiniGridEnv.place_agent` over the room (the agent taken
    /// off the map, `place_obj` without a reject function, then heading `_rand_int(0, 4)`),
    /// again until the cell in front is empty or a wall.
    pub(crate) fn place_agent(&self, world: &mut World, draws: &mut Draws, (i, j): (usize, usize)) {
        let top = self.room(i, j).top;
        loop {
            world.agent = NOWHERE;
            world.agent = Self::find_free(world, draws, top, (self.size, self.size), false);
            world.dir = draws.int(0, 4) as u8;
            let (fx, fy) = PaddedGrid::front(world.agent, world.dir);
            let front = world.grid.get(fx, fy);
            if front.is_empty() || front.object == WALL {
                return;
            }
        }
    }

    /// `connect_all()`: until every room is reachable from the agent's room through connected
    /// sides, draw a room `(i, j)` and a side `k` and, unless the side has no neighbour, is
    /// already connected, or either room is locked, add an unlocked closed door there of a
    /// colour drawn from `COLOR_NAMES`.
    pub(crate) fn connect_all(&mut self, world: &mut World, draws: &mut Draws) {
        let start = (
            world.agent.0 / (self.size - 1),
            world.agent.1 / (self.size - 1),
        );
        while self.reachable_rooms(start) < self.cols * self.rows {
            let i = draws.int(0, self.cols);
            let j = draws.int(0, self.rows);
            let k = draws.int(0, 4);
            let room = self.room(i, j);
            if room.door_pos[k].is_none() || room.connected[k] {
                continue;
            }
            let (ni, nj) = self
                .neighbor(i, j, k)
                .expect("a door position has a neighbour");
            if room.locked || self.room(ni, nj).locked {
                continue;
            }
            let color = COLORS_BY_NAME[draws.int(0, COLORS_BY_NAME.len())];
            self.add_door(world, draws, (i, j), k, Some(color), false);
        }
    }

    /// How many rooms `connect_all`'s `find_reach` reaches from `start`.
    fn reachable_rooms(&self, start: (usize, usize)) -> usize {
        let mut reached = [false; MAX_ROOMS];
        let mut stack = [(0usize, 0usize); MAX_ROOMS];
        let mut len = 0;
        reached[start.1 * self.cols + start.0] = true;
        stack[len] = start;
        len += 1;
        let mut count = 1;
        while len > 0 {
            len -= 1;
            let (i, j) = stack[len];
            for k in 0..DIR_TO_VEC.len() {
                if !self.room(i, j).connected[k] {
                    continue;
                }
                if let Some((ni, nj)) = self.neighbor(i, j, k)
                    && !reached[nj * self.cols + ni]
                {
                    reached[nj * self.cols + ni] = true;
                    stack[len] = (ni, nj);
                    len += 1;
                    count += 1;
                }
            }
        }
        count
    }
}

//! The world core of the family: the grid (MiniGrid's codes, padded with walls for the view),
//! the identity and contents of every object, the agent, and MiniGrid's base dynamics
//! (`MiniGridEnv.step` with `world_object.py`'s `toggle`s) for keys, balls, boxes and doors.
//!
//! MiniGrid decides success by object **identity** (`self.carrying == self.obj` on objects
//! without `__eq__`), and a box holds an object the encoding does not show. So beside each
//! cell's codes the world keeps a [`Tag`]: the object's id and what it contains; the carried
//! object keeps its tag, and a toggled box becomes its contents with the contents' id.

use crate::minigrid::{Action, BOX, CLOSED, Cell, DOOR, KEY, LOCKED, OPEN, PaddedGrid};

/// An object's identity within one layout: 0 for no object (empty cells and walls), then 1, 2, …
/// in the order the generator creates objects.
pub type ObjectId = u16;

/// What a cell's codes do not say: which object it is and, for a box, what it holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Tag {
    /// The object's identity (0: none).
    pub(crate) id: ObjectId,
    /// A box's contents and their identity.
    pub(crate) contents: Option<(Cell, ObjectId)>,
}

/// A position that is no cell (MiniGrid's `agent_pos = (-1, -1)` while the agent is placed).
pub(crate) const NOWHERE: (usize, usize) = (usize::MAX, usize::MAX);

/// The grid, the objects' tags, the agent and what it carries.
#[derive(Clone, Debug)]
pub(crate) struct World {
    pub(crate) grid: PaddedGrid,
    /// One per padded cell, parallel to the grid's cells.
    tags: Vec<Tag>,
    pub(crate) agent: (usize, usize),
    pub(crate) dir: u8,
    pub(crate) carrying: Option<Cell>,
    /// The carried object's tag (a carried box keeps its contents).
    pub(crate) carried: Tag,
    next_id: ObjectId,
}

impl World {
    /// A `width × height` world of walls; the only allocations of the environment's life.
    pub(crate) fn new(width: usize, height: usize) -> World {
        let grid = PaddedGrid::new(width, height);
        let tags = vec![Tag::default(); grid.padded_len()];
        World {
            grid,
            tags,
            agent: NOWHERE,
            dir: 0,
            carrying: None,
            carried: Tag::default(),
            next_id: 1,
        }
    }

    /// MiniGrid's fresh `Grid(width, height)`: every map cell empty, nothing carried, no ids.
    pub(crate) fn clear(&mut self) {
        for y in 0..self.grid.height() {
            for x in 0..self.grid.width() {
                self.grid.set(x, y, Cell::EMPTY);
                let i = self.grid.index(x, y);
                self.tags[i] = Tag::default();
            }
        }
        self.agent = NOWHERE;
        self.dir = 0;
        self.carrying = None;
        self.carried = Tag::default();
        self.next_id = 1;
    }

    fn new_id(&mut self) -> ObjectId {
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    /// A wall at `(x, y)` (walls have no identity: nothing tests them).
    pub(crate) fn put_wall(&mut self, x: usize, y: usize) {
        self.set(x, y, Cell::WALL, Tag::default());
    }

    /// Empties `(x, y)` (`grid.set(x, y, None)`).
    pub(crate) fn remove(&mut self, x: usize, y: usize) {
        self.set(x, y, Cell::EMPTY, Tag::default());
    }

    /// A new object at `(x, y)`, holding `contents` (a box's), replacing whatever was there.
    /// Returns its id.
    pub(crate) fn put_new(
        &mut self,
        x: usize,
        y: usize,
        cell: Cell,
        contents: Option<Cell>,
    ) -> ObjectId {
        let id = self.new_id();
        let contents = contents.map(|c| (c, self.new_id()));
        self.set(x, y, cell, Tag { id, contents });
        id
    }

    fn set(&mut self, x: usize, y: usize, cell: Cell, tag: Tag) {
        self.grid.set(x, y, cell);
        let i = self.grid.index(x, y);
        self.tags[i] = tag;
    }

    /// The tag at map position `(x, y)`.
    pub(crate) fn tag(&self, x: usize, y: usize) -> Tag {
        self.tags[self.grid.index(x, y)]
    }

    /// Where the object `id` lies on the map, if it does (not carried, not inside a box).
    pub(crate) fn find(&self, id: ObjectId) -> Option<(usize, usize)> {
        if id == 0 {
            return None;
        }
        (0..self.grid.height())
            .flat_map(|y| (0..self.grid.width()).map(move |x| (x, y)))
            .find(|&(x, y)| self.tag(x, y).id == id)
    }

    /// MiniGrid's base `step` for one action, without the step count, reward or observation:
    /// the cell in front is read before acting.
    pub(crate) fn act(&mut self, action: Action) {
        let (fx, fy) = PaddedGrid::front(self.agent, self.dir);
        let front = self.grid.get(fx, fy);
        match action {
            Action::Left => self.dir = (self.dir + 3) % 4,
            Action::Right => self.dir = (self.dir + 1) % 4,
            Action::Forward => {
                // There is no goal or lava in the family: entering is all forward does.
                if front.can_overlap() {
                    self.agent = (fx, fy);
                }
            }
            Action::Pickup => {
                if front.can_pickup() && self.carrying.is_none() {
                    self.carrying = Some(front);
                    self.carried = self.tag(fx, fy);
                    self.remove(fx, fy);
                }
            }
            Action::Drop => {
                // Only onto an empty cell: an open door is an object.
                if front.is_empty()
                    && let Some(carried) = self.carrying.take()
                {
                    let tag = std::mem::take(&mut self.carried);
                    self.set(fx, fy, carried, tag);
                }
            }
            Action::Toggle => self.toggle(fx, fy, front),
            Action::Done => {}
        }
    }

    /// `WorldObj.toggle` of the object in front.
    fn toggle(&mut self, x: usize, y: usize, front: Cell) {
        match front.object {
            DOOR => {
                let state = match front.state {
                    // Opens (and unlocks) only with a key of its colour, which stays carried.
                    LOCKED => {
                        let fits = self
                            .carrying
                            .is_some_and(|c| c.object == KEY && c.color == front.color);
                        if !fits {
                            return;
                        }
                        OPEN
                    }
                    OPEN => CLOSED,
                    _ => OPEN,
                };
                let tag = self.tag(x, y);
                self.set(x, y, Cell::door(front.color, state), tag);
            }
            BOX => {
                // The box becomes its contents (the very object), or nothing.
                match self.tag(x, y).contents {
                    Some((cell, id)) => self.set(x, y, cell, Tag { id, contents: None }),
                    None => self.remove(x, y),
                }
            }
            _ => {}
        }
    }
}

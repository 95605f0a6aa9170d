//! Object memory: an environment whose observation is another's MiniGrid-coded cells followed
//! by one cell per object kind, holding the last object of that kind the agent has seen in
//! this episode, so that a memoryless policy knows, say, the colour of a door it turned away
//! from.

use crate::minigrid::{BALL, BOX, DOOR, GOAL, GREY, KEY, LAVA};
use crate::{EnvSpec, Environment, Step};

/// The kinds remembered, in the order of the memory cells.
pub const KINDS: [u8; 6] = [DOOR, KEY, BALL, BOX, GOAL, LAVA];
// The memory's cell of a kind is its code minus DOOR's (see `remember`).
const _: () = assert!(
    KEY == DOOR + 1 && BALL == DOOR + 2 && BOX == DOOR + 3 && GOAL == DOOR + 4 && LAVA == DOOR + 5
);

/// Entries of a MiniGrid cell: object, colour, state.
const CELL: usize = 3;

/// Why an object memory was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ObjectMemoryError {
    /// The inner observation is not a sequence of `(object, colour, state)` cells.
    #[error(
        "object memory needs an observation of (object, colour, state) cells; {name} observes {shape:?}"
    )]
    NotCells {
        /// The inner environment's name.
        name: String,
        /// Its observation shape.
        shape: Vec<usize>,
    },
    /// The view to read is empty or longer than the observation.
    #[error("object memory reads the first {view} cells of {name}, which has {cells}")]
    View {
        /// The inner environment's name.
        name: String,
        /// Cells asked for.
        view: usize,
        /// Cells the observation has.
        cells: usize,
    },
}

/// The cells of `E`'s observation, then [`KINDS`]`.len()` memory cells: cell `i` is the
/// `(object, colour, state)` of the last object of kind `KINDS[i]` seen among the first
/// `view_cells` cells (the current view; with a [`crate::FrameStack`] inside, its newest
/// frame), or `(0, 0, 0)` ("unseen") before the episode has shown one. When several of a kind
/// are in view, the first in the view's order is kept. Shape `[cells + KINDS.len(), 3]`; the
/// first `obs_len` bytes of the inner observation come first and unchanged, so a feature map
/// that reads the current view reads it as before. Stepping scans the view once and
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct ObjectMemory<E> {
    inner: E,
    spec: EnvSpec,
    inner_len: usize,
    view_cells: usize,
    /// The memory cells, in [`KINDS`] order.
    memory: [u8; KINDS.len() * CELL],
}

impl<E: Environment> ObjectMemory<E> {
    /// Remembers the objects seen in the first `view_cells` cells of `inner`'s observations.
    pub fn new(inner: E, view_cells: usize) -> Result<Self, ObjectMemoryError> {
        let s = inner.spec();
        if s.obs_shape.last() != Some(&CELL) {
            return Err(ObjectMemoryError::NotCells {
                name: s.name.clone(),
                shape: s.obs_shape.clone(),
            });
        }
        let cells = s.obs_len() / CELL;
        if view_cells == 0 || view_cells > cells {
            return Err(ObjectMemoryError::View {
                name: s.name.clone(),
                view: view_cells,
                cells,
            });
        }
        let mut obs_highs = s.highs();
        // Object up to lava, colour up to grey, state up to a locked door's 2 (the other kinds
        // have none, but one high for every memory cell keeps the cells alike).
        obs_highs.extend_from_slice(&[LAVA, GREY, 2].repeat(KINDS.len()));
        let spec = EnvSpec {
            name: format!("{}-memory", s.name),
            obs_shape: vec![cells + KINDS.len(), CELL],
            obs_high: s.obs_high.max(LAVA),
            obs_highs,
            action_names: s.action_names.clone(),
        };
        Ok(ObjectMemory {
            inner_len: s.obs_len(),
            inner,
            spec,
            view_cells,
            memory: [0; KINDS.len() * CELL],
        })
    }

    /// The environment inside.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    /// The memory cells, in [`KINDS`] order.
    pub fn memory(&self) -> &[u8] {
        &self.memory
    }

    /// Takes in the view at the front of `obs` and writes the memory after the inner cells.
    fn remember(&mut self, obs: &mut [u8]) {
        let mut seen = [false; KINDS.len()];
        for cell in obs[..self.view_cells * CELL].chunks_exact(CELL) {
            // KINDS is the run of codes DOOR..=LAVA: a kind's cell is its code minus DOOR's.
            let i = cell[0].wrapping_sub(DOOR) as usize;
            if i < KINDS.len() && !seen[i] {
                seen[i] = true;
                self.memory[i * CELL..][..CELL].copy_from_slice(cell);
            }
        }
        obs[self.inner_len..].copy_from_slice(&self.memory);
    }
}

impl<E: Environment> crate::PlainEnvironment for ObjectMemory<E> {}

impl<E: Environment> Environment for ObjectMemory<E> {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        self.inner.reset(seed, &mut obs[..self.inner_len]);
        self.memory = [0; KINDS.len() * CELL];
        self.remember(obs);
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        let step = self.inner.step(action, &mut obs[..self.inner_len]);
        self.remember(obs);
        step
    }
}

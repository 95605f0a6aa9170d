//! The gridworld environments of SR-DQN, with Gymnasium's API and MiniGrid's exact behaviour.
//!
//! This crate provides the two domains of the paper, and MiniGrid's key/door/box/ball family:
//!
//! * [`DoorKey`]: MiniGrid's `DoorKeyEnv` reproduced cell for cell — grid generation, the seven
//!   actions, `max_steps = 10·size²`, the reward `1 − 0.9·step_count/max_steps`, and the 7×7
//!   egocentric view with MiniGrid's visibility propagation and `(object, colour, state)`
//!   encoding — extended to several keys of distinct colours (the paper's "2 keys" and "4 keys").
//! * [`OfficeWorld`]: the 12×9 office map of Toro Icarte et al. with the tasks of the paper
//!   (which follows ISA's gym-subgoal-automata), on the paper's map or on random maps.
//! * [`FamilyEnv`] ([`family`]): twelve MiniGrid 3.2.0 ids exact **seed for seed** (the layout
//!   of `reset(Some(seed))` is MiniGrid's `reset(seed=seed)`, drawn from NumPy's generator
//!   reproduced in [`np_random`]) and step for step, chosen by [`MiniGridId`]:
//!
//!   | ids | task |
//!   |---|---|
//!   | `MiniGrid-Unlock-v0` | open the locked door (key in the agent's room) |
//!   | `MiniGrid-UnlockPickup-v0`, `-BlockedUnlockPickup-v0` | pick up the box behind the locked door (blocked: a ball in front of it) |
//!   | `MiniGrid-KeyCorridorS3R1-v0`, `-S3R2-v0`, `-S3R3-v0`, `-S4R3-v0`, `-S5R3-v0`, `-S6R3-v0` | find the key in a side room, pick up the ball behind the locked door |
//!   | `MiniGrid-ObstructedMaze-1Dl-v0`, `-1Dlh-v0`, `-1Dlhb-v0` | pick up the blue ball behind the locked door (h: key in a box, b: door blocked by a ball) |
//!
//!   Keys, balls, boxes (toggled into their contents), drops, doors locked/closed/open, success
//!   by object identity, the mission as a [`Mission`]; MiniGrid's seven actions or the paper's
//!   five ([`ActionSet`]).
//!
//! It is **not** a learning library: it knows nothing of networks, replay, reasoning or rules.
//! Feature maps for the symbolic advisor read an environment's public state; they live elsewhere.
//!
//! # Brief overview
//!
//! Every environment implements [`Environment`]: [`Environment::reset`] with an optional seed
//! (Gymnasium: a seed reseeds, `None` continues the random stream) and [`Environment::step`]
//! returning a [`Step`] (`reward`, `terminated`, `truncated`). Observations are `u8` and are
//! written into a buffer the caller owns, of length [`EnvSpec::obs_len`]; neither call allocates,
//! so the per-step path is allocation-free. Every environment can also be built from an explicit
//! layout ([`doorkey::Layout`], [`officeworld::OfficeMap`]) for tests, replays and hand-made maps.
//!
//! Both environments also implement [`Labelled`]: the propositions that hold after each step,
//! as a `u32` bit set (bit `i` = letter `'a' + i`), for reward machines (`srdqn-rm`).
//!
//! [`FrameStack`] wraps either to observe its last `k` observations at once, newest first;
//! [`ObjectMemory`] wraps a DoorKey view (or a stack of them) to add the last object of each
//! kind seen in the episode.
//!
//! Randomness comes from a generator seeded from the `u64` seed, so an episode is a pure
//! function of its seed and actions. The family draws from NumPy's own stream, so its layouts
//! are MiniGrid's seed for seed; DoorKey and OfficeWorld draw from a PCG generator, which gives
//! MiniGrid's *distribution* over DoorKey layouts, not its layout for a given seed.
//!
//! # Example
//!
//! ```
//! use srdqn_env::{DoorKey, DoorKeyConfig, Environment};
//!
//! let mut env = DoorKey::new(DoorKeyConfig { size: 8, ..DoorKeyConfig::default() }).unwrap();
//! let mut obs = vec![0u8; env.spec().obs_len()];
//! env.reset(Some(42), &mut obs);
//! // The agent's own cell, view cell (3, 6), shows what it carries: nothing, encoded "empty".
//! assert_eq!(&obs[(3 * 7 + 6) * 3..][..3], &[1, 0, 0]);
//! let step = env.step(2, &mut obs); // forward
//! assert!(!step.truncated);
//! ```

#![forbid(unsafe_code)]

pub mod doorkey;
pub mod family;
pub mod frame_stack;
pub mod minigrid;
pub mod np_random;
pub mod object_memory;
pub mod officeworld;

pub use doorkey::{DoorKey, DoorKeyConfig, Layouts, Observation};
pub use family::{FamilyEnv, MiniGridId, Mission};
pub use frame_stack::{FrameStack, FrameStackError};
pub use minigrid::ActionSet;
pub use object_memory::{ObjectMemory, ObjectMemoryError};
pub use officeworld::{OfficeObservation, OfficeTask, OfficeWorld, OfficeWorldConfig};

/// The result of one [`Environment::step`], as Gymnasium's `(reward, terminated, truncated)`.
/// The observation is written into the caller's buffer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Reward for this transition.
    pub reward: f64,
    /// The episode ended in a terminal state of the task (goal reached, decoration hit).
    pub terminated: bool,
    /// The episode was cut by the step limit. Can hold together with `terminated`, as in MiniGrid.
    pub truncated: bool,
}

impl Step {
    /// `terminated || truncated`: the episode is over and the environment must be reset.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// What an environment's observations and actions look like (Gymnasium's spaces).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EnvSpec {
    /// A short name, e.g. `DoorKey-8x8-2keys`.
    pub name: String,
    /// Shape of one observation; the flat buffer is row-major over this shape.
    pub obs_shape: Vec<usize>,
    /// Largest value any observation entry can take (the `high` of a `Box` space; dtype `u8`).
    pub obs_high: u8,
    /// The largest value of each entry, in flat order (for a one-hot encoding of the
    /// observation); empty when every entry may reach `obs_high`. See [`EnvSpec::highs`].
    pub obs_highs: Vec<u8>,
    /// One name per action id, in id order.
    pub action_names: Vec<&'static str>,
}

impl EnvSpec {
    /// Number of `u8` entries of one observation.
    pub fn obs_len(&self) -> usize {
        self.obs_shape.iter().product()
    }

    /// The largest value of every entry (`obs_len` of them).
    pub fn highs(&self) -> Vec<u8> {
        if self.obs_highs.is_empty() {
            vec![self.obs_high; self.obs_len()]
        } else {
            self.obs_highs.clone()
        }
    }

    /// Number of discrete actions.
    pub fn num_actions(&self) -> usize {
        self.action_names.len()
    }
}

/// The Gymnasium-shaped interface every environment implements.
pub trait Environment {
    /// Observation and action spaces.
    fn spec(&self) -> &EnvSpec;

    /// Starts a new episode and writes its first observation into `obs`.
    ///
    /// `Some(seed)` reseeds the environment's generator first; `None` continues its stream, so
    /// successive resets give new layouts. `obs.len()` must be [`EnvSpec::obs_len`].
    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]);

    /// Applies `action` (an id below [`EnvSpec::num_actions`]) and writes the next observation.
    ///
    /// # Panics
    /// If `action` is out of range or `obs` has the wrong length: both are programming errors
    /// of the caller, not bad input.
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step;
}

/// An environment that gives a learner nothing beyond [`Environment`]'s step: no reward of
/// its own, no state slots, no extra experiences. Every environment and observation wrapper
/// here is one (the learner's own wrappers, such as a reward machine, are not); `srdqn-dqn`
/// gives each its `TrainingEnv` from this, so a new environment states it in its own module.
pub trait PlainEnvironment: Environment {}

/// One proposition an environment reports to reward machines: its letter and what it means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Proposition {
    /// The letter, in `a..z`.
    pub letter: char,
    /// What makes it true.
    pub meaning: &'static str,
}

/// The bit of a proposition letter in a label set: **bit `i` is the letter `'a' + i`**
/// (`a` = 1, `b` = 2, …, `z` = 1 << 25); 0 for anything but `a..z`. The same convention as
/// `srdqn-rm`'s `Labels`, which this crate does not depend on.
pub const fn label_bit(letter: char) -> u32 {
    if letter.is_ascii_lowercase() {
        1 << (letter as u32 - 'a' as u32)
    } else {
        0
    }
}

/// An environment that reports which propositions hold, for reward machines.
///
/// [`Labelled::labels`] describes the state after the last [`Environment::reset`] or
/// [`Environment::step`] (the reference's `get_true_propositions`, evaluated after each step)
/// as a bit set with [`label_bit`]'s convention. It allocates nothing and changes nothing; a
/// learner calls it after every step and hands the bits to the machine. It is valid after a
/// reset too: an environment that picks up objects at reset (OfficeWorld when the start cell
/// holds a coffee) is kept in step with its machine by stepping the machine once on the reset
/// labels (the reference feeds the machine only after steps).
pub trait Labelled {
    /// The propositions this environment can make true, in alphabetical order.
    fn propositions(&self) -> &'static [Proposition];

    /// The propositions that hold now, as a bit set (bit `i` = letter `'a' + i`).
    fn labels(&self) -> u32;

    /// Every bit set that [`Labelled::labels`] can return in this environment (a superset is
    /// allowed), in any order. Reward-machine shaping values a machine over the transitions
    /// that these label sets take, so a guard no state can satisfy (coffee and office at once
    /// on a map where they never share a cell) is no shortcut. The default is every subset of
    /// [`Labelled::propositions`].
    fn label_sets(&self) -> Vec<u32> {
        let letters: Vec<u32> = self
            .propositions()
            .iter()
            .map(|p| label_bit(p.letter))
            .collect();
        (0..1u32 << letters.len())
            .map(|subset| {
                letters
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| subset & (1 << i) != 0)
                    .fold(0, |bits, (_, b)| bits | b)
            })
            .collect()
    }
}

/// Builds the environment's generator from a seed. One place, so that every environment draws
/// from the same documented algorithm (PCG-64 MCG, stable across platforms and versions).
pub(crate) fn seeded_rng(seed: u64) -> rand_pcg::Pcg64Mcg {
    use rand::SeedableRng;
    rand_pcg::Pcg64Mcg::seed_from_u64(seed)
}

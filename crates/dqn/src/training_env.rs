//! What an environment wrapper adds for the learner beyond Gymnasium's step: reward the
//! environment did not pay (recorded apart, so results compare on the environment's reward
//! alone), one-hot state slots at the end of the observation (stored as one byte per
//! experience by the replay buffer) and extra experiences per step (CRM). Plain environments
//! add nothing: [`TrainingEnv`]'s defaults, for every [`PlainEnvironment`].

use srdqn_env::{Environment, PlainEnvironment, Step};

/// One extra experience of the last step, on the same observation pair as the real one but
/// with other one-hot states ([`srdqn_nn::NO_STATE`]: all zeros).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extra {
    /// The state slot of the observation.
    pub state: u8,
    /// The state slot of the next observation.
    pub next_state: u8,
    /// The learning reward.
    pub reward: f64,
    /// Whether the experience ends its episode by termination (cuts the bootstrap).
    pub terminated: bool,
}

/// An environment as the learner sees it. Every method has the plain default: nothing added.
pub trait TrainingEnv: Environment {
    /// The last `state_slots()` bytes of each observation one-hot encode a state (0: none);
    /// the replay buffer then stores them as one byte per experience.
    fn state_slots(&self) -> usize {
        0
    }

    /// The last step's reward split into (the environment's own, the part a wrapper added);
    /// their sum is `step.reward`.
    fn split_reward(&self, step: &Step) -> (f64, f64) {
        (step.reward, 0.0)
    }

    /// Experiences stored per env step, the real one included (CRM: one per machine state).
    fn experiences_per_step(&self) -> usize {
        1
    }

    /// Extra experience `i` of the last step (`i < experiences_per_step() - 1`), else `None`.
    fn extra(&self, _i: usize) -> Option<Extra> {
        None
    }
}

/// Every plain environment (the environments and observation wrappers of `srdqn-env`, which
/// go inside a reward machine, never around one): nothing added.
impl<E: PlainEnvironment> TrainingEnv for E {}

//! RM-DQN's environment: [`RewardMachineEnv`] runs a reward machine (`srdqn-rm`) on an
//! environment's labels and is itself an [`Environment`], so the DQN loop trains on it
//! unchanged (Toro Icarte et al. 2018, the paper's RM-DQN baseline).
//!
//! * **Observation**: the environment's, followed by the one-hot of the machine state over
//!   the machine's non-terminal states (all zeros once the machine has ended), as the
//!   reference. The shape is flat (`[env_len + live states]`), so `CnnPolicy` does not apply.
//! * **Reward**: the environment's plus the machine transition's, plus with shaping
//!   γ·Φ(u′) − Φ(u) with the learner's γ (Φ = −V by value iteration with `rs_gamma` over the
//!   transitions the environment's label sets can take, `Labelled::label_sets`; u′ counts as
//!   terminal when the machine ends or the environment's episode *terminates*, not when it is
//!   truncated, since the learner bootstraps there). [`TrainingEnv::split_reward`] reports the two parts, so
//!   `episodes.csv` keeps the environment's return and the machine's apart.
//! * **End**: `terminated` when the environment terminates or the machine reaches a terminal
//!   state or falls off (no transition matched); `truncated` as the environment's.
//! * **Reset**: the machine starts in its initial state and is stepped once on the labels
//!   right after the reset (OfficeWorld picks up an object under the start cell). That step's
//!   reward is not paid (a reset pays nothing), and if it would end the machine it is ignored
//!   (the state stays initial): an episode cannot end at its reset.
//! * **CRM** (on request): after each step, one extra experience per other non-terminal state
//!   u, the machine stepped from u on the same labels ([`RewardMachine::step`]): the replay
//!   buffer stores them on the same observation frames ([`TrainingEnv::extra`]).
//!
//! Stepping allocates nothing.

use srdqn_env::{EnvSpec, Environment, Labelled, Step};
use srdqn_nn::NO_STATE;
use srdqn_rm::{Labels, Potentials, RewardMachine, StateId, Transition};

use crate::training_env::{Extra, TrainingEnv};

/// How RM-DQN uses the machine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RmOptions {
    /// Counterfactual experiences (CRM).
    pub crm: bool,
    /// Potential-based shaping (`None`: off).
    pub shaping: Option<Shaping>,
}

/// The two discounts of potential-based shaping, as the reference uses them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shaping {
    /// The discount of the value iteration that gives Φ (`rs_gamma`, the reference's 0.9).
    pub rs_gamma: f64,
    /// The learner's discount, which multiplies Φ(u′) in F = γ·Φ(u′) − Φ(u).
    pub gamma: f64,
}

/// Errors building a [`RewardMachineEnv`].
#[derive(Debug, thiserror::Error)]
pub enum RmEnvError {
    /// The machine has too many non-terminal states for the replay buffer's state byte.
    #[error("reward machine `{name}`: {live} non-terminal states, at most 254")]
    TooManyStates {
        /// The machine's name.
        name: String,
        /// Its non-terminal states.
        live: usize,
    },
    /// A guard reads a proposition the environment never reports.
    #[error(
        "reward machine `{name}` reads `{letter}`, which {env} never reports (it reports {known})"
    )]
    UnknownProposition {
        /// The machine's name.
        name: String,
        /// The letter.
        letter: char,
        /// The environment.
        env: String,
        /// The letters it reports.
        known: String,
    },
    /// Value iteration for the shaping failed.
    #[error("reward machine `{name}`: shaping: {message}")]
    Shaping {
        /// The machine's name.
        name: String,
        /// What failed.
        message: String,
    },
}

/// An environment with a reward machine (see the module documentation).
#[derive(Clone, Debug)]
pub struct RewardMachineEnv<E> {
    env: E,
    machine: RewardMachine,
    potentials: Option<Potentials>,
    /// The learner's γ of the shaping term.
    shaping_gamma: f64,
    crm: bool,
    spec: EnvSpec,
    env_len: usize,
    /// The machine state (`None`: it fell off).
    state: Option<StateId>,
    /// The last step: the state it left, its labels, the environment's reward and whether
    /// its episode terminated, and the added reward.
    from: StateId,
    labels: Labels,
    env_reward: f64,
    env_terminated: bool,
    added: f64,
}

impl<E: Environment + Labelled> RewardMachineEnv<E> {
    /// Wraps `env` with `machine`.
    pub fn new(env: E, machine: RewardMachine, options: RmOptions) -> Result<Self, RmEnvError> {
        let name = machine.name().to_string();
        let live = machine.num_live_states();
        if live >= NO_STATE as usize {
            return Err(RmEnvError::TooManyStates { name, live });
        }
        let known = env
            .propositions()
            .iter()
            .fold(0u32, |bits, p| bits | srdqn_env::label_bit(p.letter));
        if let Some(letter) = machine
            .propositions()
            .letters()
            .find(|&c| known & srdqn_env::label_bit(c) == 0)
        {
            return Err(RmEnvError::UnknownProposition {
                name,
                letter,
                env: env.spec().name.clone(),
                known: env.propositions().iter().map(|p| p.letter).collect(),
            });
        }
        let potentials = match options.shaping {
            Some(shaping) => {
                let label_sets: Vec<Labels> = env
                    .label_sets()
                    .into_iter()
                    .map(Labels::from_bits)
                    .collect();
                Some(
                    machine
                        .potentials_on(shaping.rs_gamma, &label_sets)
                        .map_err(|e| RmEnvError::Shaping {
                            name: name.clone(),
                            message: e.to_string(),
                        })?,
                )
            }
            None => None,
        };
        let inner = env.spec();
        let env_len = inner.obs_len();
        let spec = EnvSpec {
            name: format!("{}+RM", inner.name),
            obs_shape: vec![env_len + live],
            obs_high: inner.obs_high.max(1),
            obs_highs: {
                let mut highs = inner.highs();
                highs.resize(env_len + live, 1);
                highs
            },
            action_names: inner.action_names.clone(),
        };
        let initial = machine.initial();
        Ok(RewardMachineEnv {
            env,
            machine,
            potentials,
            shaping_gamma: options.shaping.map_or(1.0, |s| s.gamma),
            crm: options.crm,
            spec,
            env_len,
            state: Some(initial),
            from: initial,
            labels: Labels::EMPTY,
            env_reward: 0.0,
            env_terminated: false,
            added: 0.0,
        })
    }
}

impl<E> RewardMachineEnv<E> {
    /// The wrapped environment.
    pub fn inner(&self) -> &E {
        &self.env
    }

    /// The machine.
    pub fn machine(&self) -> &RewardMachine {
        &self.machine
    }

    /// The machine state now (`None` once it fell off).
    pub fn state(&self) -> Option<StateId> {
        self.state
    }

    /// The one-hot slot of a state: its id if non-terminal, else [`NO_STATE`].
    fn slot(&self, u: Option<StateId>) -> u8 {
        match u {
            Some(u) if !self.machine.is_terminal(u) => u.0 as u8,
            _ => NO_STATE,
        }
    }

    fn write_state(&self, obs: &mut [u8]) {
        let tail = &mut obs[self.env_len..];
        tail.fill(0);
        if let Some(b) = tail.get_mut(self.slot(self.state) as usize) {
            *b = 1;
        }
    }

    /// The potentials of the shaping, if on.
    pub fn potentials(&self) -> Option<&Potentials> {
        self.potentials.as_ref()
    }

    /// The added reward of a machine transition from `from`: its reward plus the shaping. The
    /// terminal potential (0) stands for u′ when the environment terminated; after a
    /// truncation u′ is the machine's next state, as the learner bootstraps from it.
    fn machine_reward(&self, from: StateId, t: Transition) -> f64 {
        match &self.potentials {
            Some(p) => {
                let to = if self.env_terminated {
                    None
                } else {
                    t.next(from)
                };
                t.reward() + p.shaping(from, to, self.shaping_gamma)
            }
            None => t.reward(),
        }
    }
}

impl<E: Environment + Labelled> Environment for RewardMachineEnv<E> {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        self.env.reset(seed, &mut obs[..self.env_len]);
        let initial = self.machine.initial();
        let labels = Labels::from_bits(self.env.labels());
        let t = self.machine.step(initial, labels);
        self.state = Some(if t.is_done() {
            initial
        } else {
            t.next(initial).unwrap_or(initial)
        });
        self.write_state(obs);
    }

    #[inline]
    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        let s = self.env.step(action, &mut obs[..self.env_len]);
        // Stepping after the machine ended is the caller's error: treat it as absorbing.
        let from = self.state.unwrap_or(self.from);
        self.labels = Labels::from_bits(self.env.labels());
        (self.from, self.env_reward) = (from, s.reward);
        self.env_terminated = s.terminated;
        let t = self.machine.step(from, self.labels);
        self.added = self.machine_reward(from, t);
        self.state = t.next(from);
        self.write_state(obs);
        Step {
            reward: s.reward + self.added,
            terminated: s.terminated || t.is_done(),
            truncated: s.truncated,
        }
    }
}

impl<E: Environment + Labelled> TrainingEnv for RewardMachineEnv<E> {
    fn state_slots(&self) -> usize {
        self.machine.num_live_states()
    }

    fn split_reward(&self, _step: &Step) -> (f64, f64) {
        (self.env_reward, self.added)
    }

    fn experiences_per_step(&self) -> usize {
        if self.crm {
            self.machine.num_live_states()
        } else {
            1
        }
    }

    /// The `i`-th non-terminal state other than the one the last step left, stepped on the
    /// last step's labels.
    fn extra(&self, i: usize) -> Option<Extra> {
        if !self.crm {
            return None;
        }
        let j = if i < self.from.index() { i } else { i + 1 };
        if j >= self.machine.num_live_states() {
            return None;
        }
        let u = StateId(j as u32);
        let t = self.machine.step(u, self.labels);
        Some(Extra {
            state: j as u8,
            next_state: self.slot(t.next(u)),
            reward: self.env_reward + self.machine_reward(u, t),
            terminated: self.env_terminated || t.is_done(),
        })
    }
}

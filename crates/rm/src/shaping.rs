//! Potential-based reward shaping on the machine (the reference's `add_reward_shaping` with
//! `reward_machine_utils.value_iteration`).

use crate::error::ShapingError;
use crate::labels::Labels;
use crate::machine::{RewardMachine, StateId, Transition};

/// Value iteration stops when no value moved by more than this in a sweep (the reference uses
/// 1e-7; a tighter bound changes the numbers only below that).
const TOLERANCE: f64 = 1e-10;
/// Sweeps before giving up (only a positive-reward cycle with γ = 1, or γ within about 1e-6 of
/// 1, gets there).
const MAX_SWEEPS: usize = 10_000_000;

/// The potentials Φ(u) = −V(u) of a machine for one discount `rs_gamma`.
#[derive(Clone, Debug, PartialEq)]
pub struct Potentials {
    gamma: f64,
    phi: Vec<f64>,
}

impl Potentials {
    /// The discount the values were computed with (`rs_gamma`).
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Φ(u), indexed by state id; 0 for terminal states.
    pub fn as_slice(&self) -> &[f64] {
        &self.phi
    }

    /// Φ(u).
    ///
    /// # Panics
    /// If `u` is not a state of the machine.
    pub fn phi(&self, u: StateId) -> f64 {
        self.phi[u.index()]
    }

    /// The shaping term F = γ·Φ(u′) − Φ(u) added to the reward of a step from `from` to `to`,
    /// with `gamma` **the learner's discount** (the reference's `add_reward_shaping` multiplies by
    /// the agent's γ; `rs_gamma` only enters Φ). `to = None` stands for a terminal step: the
    /// machine fell off, or the environment's episode *terminated*; the terminal potential is 0.
    /// A truncated episode is not terminal (the learner still bootstraps from u′), so its last
    /// step passes `Some(u′)`: only then is the sum of F over an episode γ-telescoping, the
    /// condition under which shaping leaves the optimal policies unchanged (Ng et al. 1999).
    ///
    /// # Panics
    /// If a state is not one of the machine.
    pub fn shaping(&self, from: StateId, to: Option<StateId>, gamma: f64) -> f64 {
        let next = to.map_or(0.0, |u| self.phi(u));
        gamma * next - self.phi(from)
    }
}

impl RewardMachine {
    /// Φ(u) = −V(u), the reference's `value_iteration`: V(terminal) = 0 and, for a
    /// non-terminal u, V(u) = max over **the file's transitions** of u of r + γ·V(u′), swept
    /// over the states in id order (Gauss–Seidel) until a sweep moves no value by more than
    /// 1e-10.
    ///
    /// Every transition counts, whether or not an environment can ever take it: a guard such as
    /// `f&g` (coffee on the office cell) is a shortcut here even on a map where the two never
    /// share a cell. [`RewardMachine::potentials_on`] values only the transitions that an
    /// environment's label sets take; on machines whose every guard is satisfiable (the
    /// reference's) the two agree.
    ///
    /// Falling off is not an option, so V(u) can be negative when every transition of u costs.
    /// A non-terminal state without transitions gets V = 0; the reference crashes on it. For the
    /// reference's t1 with γ = 0.9: Φ = (−0.9, −1, 0).
    pub fn potentials(&self, gamma: f64) -> Result<Potentials, ShapingError> {
        self.value_iteration(gamma, |u, visit| {
            let (start, end) = (self.first[u] as usize, self.first[u + 1] as usize);
            for e in &self.edges[start..end] {
                visit(e.reward, Some(e.to));
            }
        })
    }

    /// Φ(u) = −V(u) by value iteration over the transitions that `label_sets` take: for a
    /// non-terminal u, V(u) = max over the label sets L whose step from u matches a transition
    /// of r + γ·V(u′) (falling off is no option, as in [`RewardMachine::potentials`]). With the
    /// label sets an environment can produce (`srdqn_env::Labelled::label_sets`) this is the
    /// machine's value in that environment's abstraction: the "both at once" transitions of
    /// the shipped OfficeWorld machines count on a random map that puts a coffee on the office
    /// cell, and not on the paper's map, where the values equal the reference's for its own
    /// machines t1–t4.
    pub fn potentials_on(
        &self,
        gamma: f64,
        label_sets: &[Labels],
    ) -> Result<Potentials, ShapingError> {
        self.value_iteration(gamma, |u, visit| {
            for &labels in label_sets {
                match self.step(StateId(u as u32), labels) {
                    Transition::FellOff => {}
                    t => visit(t.reward(), t.next(StateId(u as u32))),
                }
            }
        })
    }

    /// Value iteration where `options(u, visit)` calls `visit(reward, next)` for each option of
    /// the non-terminal state `u` (`next = None`: terminal, value 0).
    fn value_iteration(
        &self,
        gamma: f64,
        options: impl Fn(usize, &mut dyn FnMut(f64, Option<StateId>)),
    ) -> Result<Potentials, ShapingError> {
        if !(0.0..=1.0).contains(&gamma) {
            return Err(ShapingError::Gamma(gamma));
        }
        let mut value = vec![0.0f64; self.num_states()];
        for _ in 0..MAX_SWEEPS {
            let mut change = 0.0f64;
            for u in 0..self.live as usize {
                let mut best: Option<f64> = None;
                options(u, &mut |reward, next| {
                    let v = reward + gamma * next.map_or(0.0, |n| value[n.index()]);
                    best = Some(best.map_or(v, |b: f64| b.max(v)));
                });
                let best = best.unwrap_or(0.0);
                change = change.max((best - value[u]).abs());
                value[u] = best;
            }
            if change <= TOLERANCE {
                return Ok(Potentials {
                    gamma,
                    phi: value.into_iter().map(|v| 0.0 - v).collect(),
                });
            }
        }
        Err(ShapingError::NotConverged(MAX_SWEEPS))
    }
}

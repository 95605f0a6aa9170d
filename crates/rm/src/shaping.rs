//! Potential-based reward shaping on the machine (the reference's `add_reward_shaping` with
//! `reward_machine_utils.value_iteration`).

use crate::error::ShapingError;
use crate::machine::{RewardMachine, StateId};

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
    /// The discount the values were computed with.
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

    /// The shaping term γ·Φ(u′) − Φ(u) added to the reward of a step from `from` to `to`, with
    /// `to = None` when the machine fell off **or the environment's episode ended** (the
    /// reference then uses the terminal state's potential, 0, "to keep RS optimality
    /// guarantees").
    ///
    /// # Panics
    /// If a state is not one of the machine.
    pub fn shaping(&self, from: StateId, to: Option<StateId>) -> f64 {
        let next = to.map_or(0.0, |u| self.phi(u));
        self.gamma * next - self.phi(from)
    }
}

impl RewardMachine {
    /// Φ(u) = −V(u), V by value iteration on the machine alone: V(terminal) = 0 and, for a
    /// non-terminal u, V(u) = max over u's transitions of r + γ·V(u′), swept over the states
    /// in id order (Gauss–Seidel) until a sweep moves no value by more than 1e-10.
    ///
    /// As in the reference, only the file's transitions enter the max: falling off is not an
    /// option, so V(u) can be negative when every transition of u costs. A non-terminal state
    /// without transitions (every step from it falls off, reward 0) gets V = 0; the reference
    /// crashes on it. For the reference's t1 with γ = 0.9: Φ = (−0.9, −1, 0).
    pub fn potentials(&self, gamma: f64) -> Result<Potentials, ShapingError> {
        if !(0.0..=1.0).contains(&gamma) {
            return Err(ShapingError::Gamma(gamma));
        }
        let mut value = vec![0.0f64; self.num_states()];
        for _ in 0..MAX_SWEEPS {
            let mut change = 0.0f64;
            for u in 0..self.live as usize {
                let (start, end) = (self.first[u] as usize, self.first[u + 1] as usize);
                let best = self.edges[start..end]
                    .iter()
                    .map(|e| e.reward + gamma * value[e.to.index()])
                    .reduce(f64::max)
                    .unwrap_or(0.0);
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

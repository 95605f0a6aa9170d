//! The hooks through which symbolic guidance (SR-DQN's advisor) enters action selection,
//! without touching the learner.

/// Advice on action selection, consulted once per env step.
///
/// The training loop calls [`Guidance::advise`] with the current observation before choosing
/// an action; then, if it explores, [`Guidance::exploration_weights`] (a distribution instead
/// of the uniform one), and if it exploits, [`Guidance::rescale_q`] (a transform of the
/// Q-values before the argmax). [`NoGuidance`] is plain DQN.
pub trait Guidance {
    /// Whether the hooks do anything; plain DQN returns false and the loop skips them.
    fn active(&self) -> bool {
        true
    }

    /// A new episode starts with `obs` (for advice that keeps episode memory).
    fn on_reset(&mut self, _obs: &[u8]) {}

    /// The agent is about to act in `obs`.
    fn advise(&mut self, _obs: &[u8]) {}

    /// Writes a weight per action (not necessarily normalised) and returns true, or returns
    /// false for the uniform distribution.
    fn exploration_weights(&mut self, _weights: &mut [f64]) -> bool {
        false
    }

    /// Transforms the Q-values in place before the greedy argmax; `epsilon` is the current
    /// exploration rate.
    fn rescale_q(&mut self, _epsilon: f64, _q: &mut [f32]) {}

    /// The action finally taken in the state last advised, and whether it was explored.
    fn on_action(&mut self, _action: usize, _explored: bool) {}

    /// The statistics gathered since the last call (the loop calls it at each episode end).
    fn take_stats(&mut self) -> GuidanceStats {
        GuidanceStats::default()
    }
}

/// What guidance did during one episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GuidanceStats {
    /// Steps at which the advice was non-empty.
    pub advised_steps: u64,
    /// Steps at which the action taken was among those advised.
    pub followed_steps: u64,
    /// Time spent advising (features, reasoning), in nanoseconds (implementations may estimate
    /// it from a sample of the steps).
    pub nanos: u64,
}

/// No guidance: plain DQN.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoGuidance;

impl Guidance for NoGuidance {
    fn active(&self) -> bool {
        false
    }
}

/// Guidance that may be absent: `None` is plain DQN. Lets one code path train a run with or
/// without an advisor while keeping static dispatch on the per-step path.
impl<G: Guidance> Guidance for Option<G> {
    fn active(&self) -> bool {
        self.as_ref().is_some_and(G::active)
    }
    fn on_reset(&mut self, obs: &[u8]) {
        if let Some(g) = self {
            g.on_reset(obs);
        }
    }
    fn advise(&mut self, obs: &[u8]) {
        if let Some(g) = self {
            g.advise(obs);
        }
    }
    fn exploration_weights(&mut self, weights: &mut [f64]) -> bool {
        self.as_mut()
            .is_some_and(|g| g.exploration_weights(weights))
    }
    fn rescale_q(&mut self, epsilon: f64, q: &mut [f32]) {
        if let Some(g) = self {
            g.rescale_q(epsilon, q);
        }
    }
    fn on_action(&mut self, action: usize, explored: bool) {
        if let Some(g) = self {
            g.on_action(action, explored);
        }
    }
    fn take_stats(&mut self) -> GuidanceStats {
        self.as_mut().map(G::take_stats).unwrap_or_default()
    }
}

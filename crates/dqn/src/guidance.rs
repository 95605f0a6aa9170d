//! The hooks through which symbolic guidance (SR-DQN's advisor) enters action selection,
//! without touching the learner.

/// Advice on action selection, consulted once per env step. [`NoGuidance`] is plain DQN.
///
/// # Call order
///
/// [`Guidance::active`] is asked once, when [`train`](crate::train) starts; if it is false no
/// other method is called. (Greedy evaluations do not consult guidance.)
/// Otherwise, per episode:
///
/// 1. [`Guidance::on_reset`] with the episode's first observation, right after the
///    environment's reset;
/// 2. per env step, in this order:
///    1. [`Guidance::advise`] once, with the observation the agent is about to act in,
///       before the action is chosen;
///    2. at most one of: [`Guidance::exploration_weights`] if the step explores (a
///       distribution instead of the uniform one; during warm-up only with
///       [`RunSpec::guide_warmup`](crate::RunSpec::guide_warmup)), or [`Guidance::rescale_q`]
///       if it exploits (a transform of the Q-values before the argmax);
///    3. [`Guidance::on_action`] once, with the action taken;
/// 3. [`Guidance::take_stats`] once, when the episode ends (after its last `on_action`).
///
/// So `exploration_weights`, `rescale_q` and `on_action` always refer to the observation
/// passed to the `advise` just before them. A run that stops mid-episode (a step budget)
/// ends without the last `take_stats`.
pub trait Guidance {
    /// Whether the hooks do anything; plain DQN returns false and the loop skips them.
    fn active(&self) -> bool {
        true
    }

    /// A new episode starts with `obs` (for advice that keeps episode memory).
    fn on_reset(&mut self, _obs: &[u8]) {}

    /// The agent is about to act in `obs`.
    fn advise(&mut self, _obs: &[u8]) {}

    /// The actions advised in the state last passed to [`Guidance::advise`], as bits (bit `a`
    /// for action `a`; 0: no advice). The advice margin loss stores them with the transition.
    fn advised_mask(&self) -> u64 {
        0
    }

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
    fn advised_mask(&self) -> u64 {
        self.as_ref().map_or(0, G::advised_mask)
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

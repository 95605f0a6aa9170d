//! The hyperparameters of DQN, with Stable-Baselines3's names and defaults (SB3 2.9.2), so a
//! user carries an SB3 configuration across unchanged.

use serde::{Deserialize, Serialize};

/// When and how the exploration rate ε moves from its initial to its final value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExplorationSchedule {
    /// SB3's `LinearSchedule`: after every env step, ε is linear in the fraction of the budget
    /// done, reaching `exploration_final_eps` at `exploration_fraction` of it, then constant.
    #[default]
    Sb3,
    /// The paper's Algorithm 1: ε changes only at the end of each episode, linearly from ε_i
    /// (`exploration_initial_eps`) to ε_f (`exploration_final_eps`), reaching it at fraction ε_r
    /// (`exploration_fraction`) of training — of the episodes when the budget is in episodes,
    /// of the env steps when it is in steps.
    Paper,
}

/// Which Q-network (SB3's policy names).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Policy {
    /// ReLU MLP of `net_arch` on the flat observation.
    #[default]
    MlpPolicy,
    /// The MiniGrid CNN (conv 2×2 16, max-pool, conv 32, conv 64) on the 7×7×3 view, then
    /// `net_arch` linear layers.
    CnnPolicy,
}

/// How the observation enters the Q-network.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObsEncoding {
    /// The raw values (MiniGrid's object, colour and state codes), times `obs_scale`, as SB3
    /// feeds a flat Box observation.
    #[default]
    Raw,
    /// One-hot per entry: each entry's value selects one of its `high + 1` inputs (for
    /// MiniGrid, 11 object types, 6 colours and 3 states per cell), so that "a key", "red" or
    /// "locked" is an input of its own rather than a level of a number. MLP only.
    OneHot,
    /// One-hot per cell: the values along the observation's last axis together (for MiniGrid,
    /// a cell's object, colour and state: one of 198 inputs), so that "a yellow key" or "a
    /// locked yellow door" is an input of its own. Needs an observation of at least two axes.
    /// MLP only.
    OneHotCells,
}

/// DQN hyperparameters. Field names and defaults are SB3's `DQN` (2.9.2); additions are marked.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DqnConfig {
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Replay buffer capacity in transitions.
    pub buffer_size: usize,
    /// Env steps of uniformly random actions before learning starts. (SB3 < 2.3 used 50,000.)
    pub learning_starts: u64,
    /// Minibatch size of each gradient step.
    pub batch_size: usize,
    /// Polyak coefficient of the target update (1 = hard copy).
    pub tau: f64,
    /// Discount factor.
    pub gamma: f64,
    /// Train every `train_freq` env steps.
    pub train_freq: u64,
    /// Gradient steps per training round; −1 means as many as env steps in the round.
    pub gradient_steps: i64,
    /// Update the target network every this many env steps.
    pub target_update_interval: u64,
    /// Fraction of training over which ε decays.
    pub exploration_fraction: f64,
    /// Initial ε.
    pub exploration_initial_eps: f64,
    /// Final ε.
    pub exploration_final_eps: f64,
    /// Gradient-norm clipping threshold.
    pub max_grad_norm: f64,
    /// Addition: how ε moves (SB3's per-step schedule or the paper's per-episode one).
    pub exploration_schedule: ExplorationSchedule,
    /// Addition: Double DQN targets (the online network picks the next action).
    pub double_q: bool,
    /// The Q-network (SB3's `policy`).
    pub policy: Policy,
    /// Hidden layer widths (SB3's `policy_kwargs.net_arch`).
    pub net_arch: Vec<usize>,
    /// Addition: dueling head.
    pub dueling: bool,
    /// Addition: observation scale (SB3 leaves flat `MlpPolicy` inputs unscaled: 1.0).
    pub obs_scale: f32,
    /// Addition: how the observation enters the network: `"raw"` (the default, SB3's and the
    /// paper's), `"one_hot"` (a weight row per value of each entry) or `"one_hot_cells"` (a
    /// weight row per value of each cell's channels together); a one-hot run takes longer per
    /// env step than a raw one (docs/agents.md measures it). (Written to a config only when
    /// not raw.)
    #[serde(skip_serializing_if = "is_raw")]
    pub obs_encoding: ObsEncoding,
    /// Addition: DQfD's large-margin loss (Hester et al., 2018) teaching the network the
    /// advised actions, so that it keeps them without the advisor: every sampled transition
    /// whose state had advice adds `advice_margin_weight ·
    /// (max_a [Q(s,a) + advice_margin·(a not advised)] − max_{a advised} Q(s,a))` to the TD
    /// loss. 0 is off (the paper's SR-DQN, and the default); DQfD uses 0.8 on returns of
    /// its own scale. Needs an advisor, and at most 8 actions. (Written to a config only
    /// when set, so configs of runs without it read as they always did.)
    #[serde(skip_serializing_if = "is_zero")]
    pub advice_margin: f64,
    /// Addition: the weight of the advice margin loss beside the TD loss (DQfD's λ₂ = 1).
    #[serde(skip_serializing_if = "is_one")]
    pub advice_margin_weight: f64,
    /// Addition: advantage learning (Bellemare et al., 2016, "Increasing the action gap"):
    /// the TD target `r + γ·max Q'(s′)` less `α·(max_b Q'(s, b) − Q'(s, a))`, Q' the target
    /// network, which widens the gaps between the values of an action and the best one so
    /// that a greedy policy ranks them despite the network's errors (the paper: α = 0.9).
    /// 0 is plain Q-learning (the default).
    #[serde(skip_serializing_if = "is_zero")]
    pub advantage_learning: f64,
    /// Addition: n-step returns (as Rainbow's): the target sums the rewards of up to `n_step`
    /// stored steps of the episode, γ-discounted, and bootstraps with γ^m from the state
    /// reached after the m steps taken. 1 is plain one-step DQN (the default). With CRM's
    /// counterfactual experiences between the steps, every return is one step.
    #[serde(skip_serializing_if = "is_one_step")]
    pub n_step: usize,
}

fn is_raw(e: &ObsEncoding) -> bool {
    *e == ObsEncoding::Raw
}

fn is_one_step(n: &usize) -> bool {
    *n == 1
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

impl Default for DqnConfig {
    fn default() -> Self {
        DqnConfig {
            learning_rate: 1e-4,
            buffer_size: 1_000_000,
            learning_starts: 100,
            batch_size: 32,
            tau: 1.0,
            gamma: 0.99,
            train_freq: 4,
            gradient_steps: 1,
            target_update_interval: 10_000,
            exploration_fraction: 0.1,
            exploration_initial_eps: 1.0,
            exploration_final_eps: 0.05,
            max_grad_norm: 10.0,
            exploration_schedule: ExplorationSchedule::Sb3,
            double_q: false,
            policy: Policy::MlpPolicy,
            net_arch: vec![64, 64],
            dueling: false,
            obs_scale: 1.0,
            obs_encoding: ObsEncoding::Raw,
            advice_margin: 0.0,
            advice_margin_weight: 1.0,
            advantage_learning: 0.0,
            n_step: 1,
        }
    }
}

impl DqnConfig {
    /// Checks ranges; the error names the key.
    pub fn validate(&self) -> Result<(), crate::TrainError> {
        let bad = |key: &'static str, why: &str| {
            Err(crate::TrainError::Config {
                key,
                message: why.to_string(),
            })
        };
        if !(self.learning_rate > 0.0 && self.learning_rate.is_finite()) {
            return bad("learning_rate", "must be a positive number");
        }
        if self.buffer_size == 0 {
            return bad("buffer_size", "must be at least 1");
        }
        if self.batch_size == 0 {
            return bad("batch_size", "must be at least 1");
        }
        if !(0.0..=1.0).contains(&self.tau) || self.tau == 0.0 {
            return bad("tau", "must be in (0, 1]");
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return bad("gamma", "must be in [0, 1]");
        }
        if self.train_freq == 0 {
            return bad("train_freq", "must be at least 1");
        }
        if self.gradient_steps == 0 || self.gradient_steps < -1 {
            return bad("gradient_steps", "must be positive, or -1");
        }
        if self.target_update_interval == 0 {
            return bad("target_update_interval", "must be at least 1");
        }
        if !(0.0..=1.0).contains(&self.exploration_fraction) {
            return bad("exploration_fraction", "must be in [0, 1]");
        }
        for (key, v) in [
            ("exploration_initial_eps", self.exploration_initial_eps),
            ("exploration_final_eps", self.exploration_final_eps),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(key, "must be in [0, 1]");
            }
        }
        if self.max_grad_norm.is_nan() || self.max_grad_norm <= 0.0 {
            return bad("max_grad_norm", "must be positive");
        }
        if self.net_arch.contains(&0) {
            return bad("net_arch", "layer widths must be positive");
        }
        if !(self.obs_scale > 0.0 && self.obs_scale.is_finite()) {
            return bad("obs_scale", "must be a positive number");
        }
        if self.obs_encoding != ObsEncoding::Raw {
            if self.policy == Policy::CnnPolicy {
                return bad(
                    "obs_encoding",
                    "a one-hot encoding is for the MlpPolicy only",
                );
            }
            if self.net_arch.is_empty() {
                return bad(
                    "obs_encoding",
                    "a one-hot encoding needs at least one net_arch layer",
                );
            }
            if self.obs_scale != 1.0 {
                return bad(
                    "obs_scale",
                    "does not apply to a one-hot observation; leave it at 1",
                );
            }
        }
        if !(self.advice_margin >= 0.0 && self.advice_margin.is_finite()) {
            return bad("advice_margin", "must be a number ≥ 0 (0: off)");
        }
        if !(self.advice_margin_weight >= 0.0 && self.advice_margin_weight.is_finite()) {
            return bad("advice_margin_weight", "must be a number ≥ 0");
        }
        if self.n_step == 0 || self.n_step > 100 {
            return bad("n_step", "must be in 1..=100 (1: one-step DQN)");
        }
        if !(0.0..1.0).contains(&self.advantage_learning) {
            return bad("advantage_learning", "must be in [0, 1) (0: off)");
        }
        Ok(())
    }
}

/// How long to train.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Budget {
    /// Env steps (SB3's `total_timesteps`).
    Timesteps(u64),
    /// Episodes (the paper's E).
    Episodes(u64),
}

/// ε after `steps` env steps and `episodes` finished episodes of a run with `budget`.
///
/// For [`ExplorationSchedule::Sb3`] this is evaluated after every step; for
/// [`ExplorationSchedule::Paper`] the caller evaluates it only at episode ends.
pub fn epsilon(config: &DqnConfig, budget: Budget, steps: u64, episodes: u64) -> f64 {
    let done = match (config.exploration_schedule, budget) {
        (_, Budget::Timesteps(total)) => steps as f64 / total.max(1) as f64,
        (_, Budget::Episodes(total)) => episodes as f64 / total.max(1) as f64,
    };
    let (start, end) = (config.exploration_initial_eps, config.exploration_final_eps);
    if config.exploration_fraction <= 0.0 || done >= config.exploration_fraction {
        return end;
    }
    start + (end - start) * done / config.exploration_fraction
}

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

/// DQN hyperparameters (`[agent]`). Field names and defaults are SB3's `DQN` (2.9.2), except
/// `exploration_schedule` (the paper's per-episode ε) and the options beyond both, grouped in
/// [`Extensions`] (`[agent.extensions]`), each off by default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AgentFile")]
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
    /// The paper's: how ε moves (SB3's per-step schedule or the paper's per-episode one).
    pub exploration_schedule: ExplorationSchedule,
    /// The Q-network (SB3's `policy`).
    pub policy: Policy,
    /// Hidden layer widths (SB3's `policy_kwargs.net_arch`).
    pub net_arch: Vec<usize>,
    /// Options beyond SB3 and the paper (`[agent.extensions]`); written to a config only
    /// where one is set, so the configuration of a run without them shows none.
    #[serde(skip_serializing_if = "Extensions::is_default")]
    pub extensions: Extensions,
}

/// `[agent.extensions]`: what srdqn adds to DQN beyond SB3's and the paper's, each off by
/// default (so the paper's runs and SB3's are unchanged), written to a config only when set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Extensions {
    /// Double DQN targets (the online network picks the next action).
    #[serde(skip_serializing_if = "is_false")]
    pub double_q: bool,
    /// A dueling head.
    #[serde(skip_serializing_if = "is_false")]
    pub dueling: bool,
    /// Observation scale (SB3 leaves flat `MlpPolicy` inputs unscaled: 1.0).
    #[serde(skip_serializing_if = "is_one_f32")]
    pub obs_scale: f32,
    /// How the observation enters the network: `"raw"` (the default, SB3's and the
    /// paper's), `"one_hot"` (a weight row per value of each entry) or `"one_hot_cells"` (a
    /// weight row per value of each cell's channels together); a one-hot run takes longer per
    /// env step than a raw one (docs/agents.md measures it).
    #[serde(skip_serializing_if = "is_raw")]
    pub obs_encoding: ObsEncoding,
    /// DQfD's large-margin loss (Hester et al., 2018) teaching the network the advised
    /// actions, so that it keeps them without the advisor: every sampled transition whose
    /// state had advice adds `advice_margin_weight · (max_a [Q(s,a) + advice_margin·(a not
    /// advised)] − max_{a advised} Q(s,a))` to the TD loss. 0 is off (the paper's SR-DQN, and
    /// the default); DQfD uses 0.8 on returns of its own scale. Needs an advisor, and at most
    /// 8 actions.
    #[serde(skip_serializing_if = "is_zero")]
    pub advice_margin: f64,
    /// The weight of the advice margin loss beside the TD loss (DQfD's λ₂ = 1).
    #[serde(skip_serializing_if = "is_one")]
    pub advice_margin_weight: f64,
    /// Advantage learning (Bellemare et al., 2016, "Increasing the action gap"): the TD
    /// target `r + γ·max Q'(s′)` less `α·(max_b Q'(s, b) − Q'(s, a))`, Q' the target network,
    /// which widens the gaps between the values of an action and the best one so that a
    /// greedy policy ranks them despite the network's errors (the paper: α = 0.9). 0 is plain
    /// Q-learning (the default).
    #[serde(skip_serializing_if = "is_zero")]
    pub advantage_learning: f64,
    /// n-step returns (as Rainbow's): the target sums the rewards of up to `n_step` stored
    /// steps of the episode, γ-discounted, and bootstraps with γ^m from the state reached
    /// after the m steps taken. 1 is plain one-step DQN (the default). With CRM's
    /// counterfactual experiences between the steps, every return is one step.
    #[serde(skip_serializing_if = "is_one_step")]
    pub n_step: usize,
    /// Observe the last this many observations at once, newest first (1: the current one
    /// alone); any environment (the feature map reads the newest, at the front). Applied by
    /// the run, around the environment.
    #[serde(skip_serializing_if = "is_one_step")]
    pub frame_stack: usize,
    /// Also observe the last door, key, ball, box, goal and lava seen in the episode, one
    /// cell each after the view(s): environments with MiniGrid-coded partial views. Applied
    /// by the run, around the environment.
    #[serde(skip_serializing_if = "is_false")]
    pub object_memory: bool,
}

impl Default for Extensions {
    fn default() -> Self {
        Extensions {
            double_q: false,
            dueling: false,
            obs_scale: 1.0,
            obs_encoding: ObsEncoding::Raw,
            advice_margin: 0.0,
            advice_margin_weight: 1.0,
            advantage_learning: 0.0,
            n_step: 1,
            frame_stack: 1,
            object_memory: false,
        }
    }
}

impl Extensions {
    /// None set.
    pub fn is_default(&self) -> bool {
        *self == Extensions::default()
    }
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_one_f32(v: &f32) -> bool {
    *v == 1.0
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
            policy: Policy::MlpPolicy,
            net_arch: vec![64, 64],
            extensions: Extensions::default(),
        }
    }
}

/// `[agent]` as a file may write it: [`DqnConfig`]'s keys, and the extensions also directly
/// under `[agent]`, where configurations written before `[agent.extensions]` existed have them
/// (every recorded `config.toml` has `double_q`, `dueling` and `obs_scale` there), so those
/// keep reading as they did. A key given in both places is an error naming both.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct AgentFile {
    learning_rate: f64,
    buffer_size: usize,
    learning_starts: u64,
    batch_size: usize,
    tau: f64,
    gamma: f64,
    train_freq: u64,
    gradient_steps: i64,
    target_update_interval: u64,
    exploration_fraction: f64,
    exploration_initial_eps: f64,
    exploration_final_eps: f64,
    max_grad_norm: f64,
    exploration_schedule: ExplorationSchedule,
    policy: Policy,
    net_arch: Vec<usize>,
    extensions: Option<Extensions>,
    double_q: Option<bool>,
    dueling: Option<bool>,
    obs_scale: Option<f32>,
    obs_encoding: Option<ObsEncoding>,
    advice_margin: Option<f64>,
    advice_margin_weight: Option<f64>,
    advantage_learning: Option<f64>,
    n_step: Option<usize>,
}
impl Default for AgentFile {
    fn default() -> Self {
        let d = DqnConfig::default();
        AgentFile {
            learning_rate: d.learning_rate,
            buffer_size: d.buffer_size,
            learning_starts: d.learning_starts,
            batch_size: d.batch_size,
            tau: d.tau,
            gamma: d.gamma,
            train_freq: d.train_freq,
            gradient_steps: d.gradient_steps,
            target_update_interval: d.target_update_interval,
            exploration_fraction: d.exploration_fraction,
            exploration_initial_eps: d.exploration_initial_eps,
            exploration_final_eps: d.exploration_final_eps,
            max_grad_norm: d.max_grad_norm,
            exploration_schedule: d.exploration_schedule,
            policy: d.policy,
            net_arch: d.net_arch,
            extensions: None,
            double_q: None,
            dueling: None,
            obs_scale: None,
            obs_encoding: None,
            advice_margin: None,
            advice_margin_weight: None,
            advantage_learning: None,
            n_step: None,
        }
    }
}

impl TryFrom<AgentFile> for DqnConfig {
    type Error = String;

    fn try_from(f: AgentFile) -> Result<DqnConfig, String> {
        let mut extensions = f.extensions.unwrap_or_default();
        let defaults = Extensions::default();
        // Moves a key written directly under `[agent]` into the extensions, unless they set it.
        fn merge<T: PartialEq>(
            key: &str,
            legacy: Option<T>,
            into: &mut T,
            default: T,
        ) -> Result<(), String> {
            let Some(value) = legacy else { return Ok(()) };
            if *into != default && *into != value {
                return Err(format!(
                    "`{key}` is given both under [agent] and under [agent.extensions]; \
                     keep the one under [agent.extensions]"
                ));
            }
            *into = value;
            Ok(())
        }
        merge(
            "double_q",
            f.double_q,
            &mut extensions.double_q,
            defaults.double_q,
        )?;
        merge(
            "dueling",
            f.dueling,
            &mut extensions.dueling,
            defaults.dueling,
        )?;
        merge(
            "obs_scale",
            f.obs_scale,
            &mut extensions.obs_scale,
            defaults.obs_scale,
        )?;
        merge(
            "obs_encoding",
            f.obs_encoding,
            &mut extensions.obs_encoding,
            defaults.obs_encoding,
        )?;
        merge(
            "advice_margin",
            f.advice_margin,
            &mut extensions.advice_margin,
            defaults.advice_margin,
        )?;
        merge(
            "advice_margin_weight",
            f.advice_margin_weight,
            &mut extensions.advice_margin_weight,
            defaults.advice_margin_weight,
        )?;
        merge(
            "advantage_learning",
            f.advantage_learning,
            &mut extensions.advantage_learning,
            defaults.advantage_learning,
        )?;
        merge("n_step", f.n_step, &mut extensions.n_step, defaults.n_step)?;
        Ok(DqnConfig {
            learning_rate: f.learning_rate,
            buffer_size: f.buffer_size,
            learning_starts: f.learning_starts,
            batch_size: f.batch_size,
            tau: f.tau,
            gamma: f.gamma,
            train_freq: f.train_freq,
            gradient_steps: f.gradient_steps,
            target_update_interval: f.target_update_interval,
            exploration_fraction: f.exploration_fraction,
            exploration_initial_eps: f.exploration_initial_eps,
            exploration_final_eps: f.exploration_final_eps,
            max_grad_norm: f.max_grad_norm,
            exploration_schedule: f.exploration_schedule,
            policy: f.policy,
            net_arch: f.net_arch,
            extensions,
        })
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
        if !(self.extensions.obs_scale > 0.0 && self.extensions.obs_scale.is_finite()) {
            return bad("extensions.obs_scale", "must be a positive number");
        }
        if self.extensions.obs_encoding != ObsEncoding::Raw {
            if self.policy == Policy::CnnPolicy {
                return bad(
                    "extensions.obs_encoding",
                    "a one-hot encoding is for the MlpPolicy only",
                );
            }
            if self.net_arch.is_empty() {
                return bad(
                    "extensions.obs_encoding",
                    "a one-hot encoding needs at least one net_arch layer",
                );
            }
            if self.extensions.obs_scale != 1.0 {
                return bad(
                    "extensions.obs_scale",
                    "does not apply to a one-hot observation; leave it at 1",
                );
            }
        }
        if !(self.extensions.advice_margin >= 0.0 && self.extensions.advice_margin.is_finite()) {
            return bad("extensions.advice_margin", "must be a number ≥ 0 (0: off)");
        }
        if !(self.extensions.advice_margin_weight >= 0.0
            && self.extensions.advice_margin_weight.is_finite())
        {
            return bad("extensions.advice_margin_weight", "must be a number ≥ 0");
        }
        if self.extensions.n_step == 0 || self.extensions.n_step > 100 {
            return bad("extensions.n_step", "must be in 1..=100 (1: one-step DQN)");
        }
        if !(0.0..1.0).contains(&self.extensions.advantage_learning) {
            return bad(
                "extensions.advantage_learning",
                "must be in [0, 1) (0: off)",
            );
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

//! The run configuration file (TOML): environment, agent, budget, evaluation, advisor, seed.
//!
//! ```toml
//! seed = 0
//! out = "runs/doorkey5-dqn"        # optional; default runs/<config name>-seed<seed>
//! checkpoint_freq = 100000         # optional: checkpoint every N env steps (0: by time only)
//! checkpoint_secs = 60             # optional: and every N seconds of training (default 60)
//! keep_final = "model"             # model (default): drop the checkpoint when complete | full:
//!                                  # keep the last one (a run trained further continues from it)
//! snapshot_freq = 0                # optional: the network every N env steps (snapshots/)
//! tensorboard = false              # optional: TensorBoard scalars (tensorboard/)
//!
//! [env]                            # `name`, then the keys of that domain's section
//! name = "doorkey"                 # doorkey | officeworld | minigrid (MiniGrid's family)
//! size = 5                         # doorkey: grid side (5 to 64)
//! keys = 1                         # doorkey: number of keys (1 to 6)
//! actions = "paper"                # doorkey: minigrid (7) | paper (5)
//! observation = "partial"          # doorkey: partial (7x7 view) | full
//! layouts = "minigrid"             # doorkey: minigrid (one key: MiniGrid's layout for the
//!                                  #   seed) | srdqn (our generator; runs recorded before)
//! # task = "DeliverCoffee"         # officeworld task
//! # map = "paper"                  # officeworld: paper | random:SEED
//! # observation = "flags"          # officeworld: flags (position + task flags) | position
//! # max_steps = 250                # all; default MiniGrid's 10·size², OfficeWorld 250
//! # id = "MiniGrid-Unlock-v0"      # minigrid: one of MiniGrid's 12 key/door/box/ball ids
//! # observation = "mission"        # minigrid: mission (view + the mission's cell) | image
//! # actions = "minigrid"           # minigrid: minigrid (7, the default) | paper (5)
//!
//! [budget]
//! total_timesteps = 100000         # or: episodes = 5000
//! # schedule_timesteps = 50000     # ε and the buffer cap as for this budget (written by
//!                                  # `srdqn train --resume --total-timesteps`: a run trained
//!                                  # further keeps its first budget's schedule)
//!
//! [eval]
//! eval_freq = 10000                # greedy evaluation every N env steps
//! n_eval_episodes = 20
//! # epsilon = 0.05                 # ε-greedy evaluation; default 0, greedy
//!
//! [agent]                          # DQN hyperparameters, Stable-Baselines3 names
//! learning_starts = 1000
//! gamma = 0.95
//! exploration_schedule = "paper"   # the paper's per-episode ε (default: sb3, per step)
//!
//! [agent.extensions]               # optional: beyond SB3 and the paper, each off by default
//! # n_step = 3                     # n-step returns
//! # advice_margin = 0.1            # DQfD's margin loss on the advised actions
//! # advantage_learning = 0.9       # widens the action gaps
//! # obs_encoding = "one_hot_cells" # raw | one_hot | one_hot_cells
//! # double_q, dueling, obs_scale, advice_margin_weight
//! # frame_stack = 2                # observe the last 2 views
//! # object_memory = true           # and the last object of each kind seen (MiniGrid views)
//!
//! [advisor]                        # optional: SR-DQN; without it, plain DQN
//! mode = "both"                    # both | exploration | exploitation | observe | none
//! rho = 0.8                        # weight of the suggested actions, in [0, 1)
//! policy = ["../rules/doorkey/policy.lp"]      # one file or a list; default: the paper's
//! action_map = "../rules/doorkey/action_map.lp" # default: the shipped action map
//! rules = "shipped"                # the built-in rules when no file is named: shipped |
//!                                  # paper (OfficeWorld: rules/officeworld/paper/, the
//!                                  # paper's rules verbatim; DoorKey: the same either way)
//! guide_warmup = true              # advise the random actions before learning_starts
//! memo = true                      # memoise answers by the state's facts (exact)
//! rescale = "paper"                # SR-Exploitation: paper (Q·(1+ε·w)) | shifted (from min Q)
//!
//! [reward_machine]                 # optional: RM-DQN (not with a guided [advisor])
//! file = "../machines/doorkey/key_door_goal.txt" # default: the shipped one for env/task
//! crm = false                      # counterfactual experiences, one per machine state
//! shaping = false                  # potential-based shaping, Φ = −V on the machine
//! rs_gamma = 0.9                   # the shaping's discount (the reference's default)
//! ```
//!
//! The machine's intermediate rewards are parameters of its file: copy a shipped machine and
//! edit its `ConstantRewardFunction(…)` (`machines/README.md`). RM-DQN needs `MlpPolicy` (the
//! observation is the environment's followed by the one-hot machine state, flat).
//!
//! Rule paths in the file are relative to the config file's folder (to the current folder for
//! the built-in config); rule paths given with `--set` are relative to the current folder, as
//! any path typed on a command line. The run folder's `config.toml` records them as absolute
//! paths.
//!
//! Unknown keys and ill-typed values are errors naming the key and its line. Names (the
//! environment, actions, observation, task, advisor mode) are serde enums, so a wrong one is
//! reported with its line, column and the accepted names. `[env]` is read as the typed
//! section of the domain it names ([`crate::domain::Domain::Section`], declared in the
//! domain's own file), key by key from the file's text, rather than as a serde tagged enum: a
//! tagged enum buffers its content, and toml then loses the line and the key of an ill-typed
//! value (measured: `size = "big"` was reported at `[env]` with no key).
//!
//! Configurations written before `[agent.extensions]` existed have its keys under `[agent]`
//! (and `frame_stack`, `object_memory` under `[env]`); they read the same, and `config.toml`
//! records them under `[agent.extensions]`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use srdqn_advisor::{Mode, Rescale};
use srdqn_dqn::{Budget, DqnConfig, RunSpec};

use crate::{ConfigIssue, RunError};

/// The largest DoorKey side accepted: the view, the grid and the replay buffer stay small,
/// and a MiniGrid episode (10·size² steps) stays under 41k steps.
pub const MAX_DOORKEY_SIZE: usize = srdqn_env::doorkey::MAX_SIZE;

/// A whole run.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// The run's seed.
    #[serde(default)]
    pub seed: u64,
    /// Output folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub out: Option<PathBuf>,
    /// Write a checkpoint at the first episode end after every this many env steps
    /// (0: by time alone).
    #[serde(default)]
    pub checkpoint_freq: u64,
    /// Also write one at the first episode end after every this many seconds of training
    /// (0: never), so an interrupted run loses at most about this much.
    #[serde(default = "default_checkpoint_secs")]
    pub checkpoint_secs: f64,
    /// What a completed run keeps.
    #[serde(default)]
    pub keep_final: KeepFinal,
    /// Write the network to `snapshots/model_<N>_steps.bin` after every this many env steps
    /// (0: never; SB3's `CheckpointCallback`). `best_model.bin` is always kept.
    #[serde(default, skip_serializing_if = "is_zero_u64")]
    pub snapshot_freq: u64,
    /// Also write TensorBoard scalars (SB3's `tensorboard_log`) to
    /// `tensorboard/events.out.tfevents.srdqn` in the run folder.
    #[serde(default, skip_serializing_if = "is_false")]
    pub tensorboard: bool,
    /// The environment.
    pub env: EnvSection,
    /// How long to train.
    #[serde(default)]
    pub budget: BudgetSection,
    /// Greedy evaluations.
    #[serde(default)]
    pub eval: EvalSection,
    /// DQN hyperparameters.
    #[serde(default)]
    pub agent: DqnConfig,
    /// The symbolic advisor (SR-DQN); absent: plain DQN.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub advisor: Option<AdvisorSection>,
    /// A reward machine (RM-DQN); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward_machine: Option<RewardMachineSection>,
}

/// `[reward_machine]`: RM-DQN.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardMachineSection {
    /// The machine file (reference text format); default: the shipped machine for the
    /// environment and task (`machines/`, embedded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Counterfactual experiences (CRM): one per non-terminal machine state per step.
    pub crm: bool,
    /// Potential-based shaping γ·Φ(u′) − Φ(u), Φ = −V by value iteration on the machine.
    pub shaping: bool,
    /// The discount of that value iteration and shaping term.
    pub rs_gamma: f64,
}

impl Default for RewardMachineSection {
    fn default() -> Self {
        RewardMachineSection {
            file: None,
            crm: false,
            shaping: false,
            rs_gamma: 0.9,
        }
    }
}

fn is_zero_u64(v: &u64) -> bool {
    *v == 0
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn default_checkpoint_secs() -> f64 {
    60.0
}

/// What a completed run keeps in its folder.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KeepFinal {
    /// The model and the metrics (what `eval`, `explain` and `plot` read): the checkpoint
    /// (the replay buffer, ~150 MB per million DoorKey transitions) is removed.
    #[default]
    Model,
    /// Also a checkpoint: the last one taken at an episode boundary, which a run trained
    /// further (`srdqn train --resume --total-timesteps N`) continues from exactly; when the run
    /// took none, its final state, marked as taken mid-episode (a run trained further then
    /// starts from the beginning).
    Full,
}

/// `[advisor]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdvisorSection {
    /// `both`, `exploration`, `exploitation`, `observe` (consult and log only) or `none`.
    pub mode: Mode,
    /// ρ, the weight of suggested actions.
    pub rho: f64,
    /// Partial-policy rule files, one or a list (default: the paper's policy for the domain
    /// and task).
    #[serde(
        deserialize_with = "one_or_many_paths",
        skip_serializing_if = "Option::is_none"
    )]
    pub policy: Option<Vec<PathBuf>>,
    /// Action-map rule file (default: the domain's shipped one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub action_map: Option<PathBuf>,
    /// Which built-in rules stand in for a policy or action map not named by a file.
    #[serde(skip_serializing_if = "RuleSet::is_shipped")]
    pub rules: RuleSet,
    /// Advise the uniform warm-up actions before `learning_starts`.
    pub guide_warmup: bool,
    /// Memoise answers by the state's facts (exact; off only to measure).
    pub memo: bool,
    /// SR-Exploitation's rescaling: `paper` (Eq. 3, the default) or `shifted` (relative to
    /// min Q, so advice lifts the advised actions also where Q is negative).
    #[serde(skip_serializing_if = "Rescale::is_paper")]
    pub rescale: Rescale,
}

impl Default for AdvisorSection {
    fn default() -> Self {
        AdvisorSection {
            mode: Mode::Both,
            rho: 0.8,
            policy: None,
            action_map: None,
            rules: RuleSet::Shipped,
            guide_warmup: true,
            memo: true,
            rescale: Rescale::Paper,
        }
    }
}

/// `[advisor] rules`: the built-in rule files used where `policy` or `action_map` names none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RuleSet {
    /// `rules/`: DoorKey's policy and action map; OfficeWorld's policies with the decoration
    /// test in the action map (`not decoration(D)`) and VisitAB from `not visited(a)`.
    #[default]
    Shipped,
    /// The paper's rules as §5.1 prints them: OfficeWorld's from `rules/officeworld/paper/`
    /// (`not hittingDecoration` in the policy, VisitAB from `visited(none)`); DoorKey's are
    /// the shipped ones, which already are the paper's.
    Paper,
}

impl RuleSet {
    /// The default (left out of a recorded `config.toml`, so configurations written before
    /// the key existed read back the same).
    pub fn is_shipped(&self) -> bool {
        *self == RuleSet::Shipped
    }
}

/// `[env] name`.
pub use crate::domain::EnvName;

/// `[env]`: the domain's `name` and its other keys as written; the domain reads them as its
/// typed section ([`crate::domain::Domain::Section`]), so that a new environment's keys are
/// declared in its own file. Written back (`config.toml`) in the order of that section.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvSection {
    /// Which environment.
    pub name: EnvName,
    /// The other keys, read by the domain.
    pub keys: toml::Table,
}

impl Serialize for EnvSection {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let keys = crate::domain::canonical_keys(self);
        let mut map = s.serialize_map(Some(1 + keys.len()))?;
        map.serialize_entry("name", &self.name)?;
        for (k, v) in &keys {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for EnvSection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<EnvSection, D::Error> {
        struct Table;
        impl<'de> serde::de::Visitor<'de> for Table {
            type Value = EnvSection;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("the [env] table")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<EnvSection, A::Error> {
                let mut name = None;
                let mut keys = toml::Table::new();
                while let Some(key) = map.next_key::<String>()? {
                    if key == "name" {
                        // Read in place, so that a wrong name keeps its position.
                        name = Some(map.next_value::<EnvName>()?);
                    } else {
                        keys.insert(key, map.next_value::<toml::Value>()?);
                    }
                }
                let name = name.ok_or_else(|| serde::de::Error::missing_field("name"))?;
                Ok(EnvSection { name, keys })
            }
        }
        d.deserialize_map(Table)
    }
}

/// `[budget]`: exactly one of the two.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetSection {
    /// Env steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_timesteps: Option<u64>,
    /// Episodes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub episodes: Option<u64>,
    /// The env steps that ε's schedule and the replay buffer's cap are computed from, when not
    /// `total_timesteps` (a run trained further keeps its first budget's schedule:
    /// `srdqn train --resume --total-timesteps N` writes it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule_timesteps: Option<u64>,
    /// The same for a budget in episodes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule_episodes: Option<u64>,
}

impl Default for BudgetSection {
    fn default() -> Self {
        BudgetSection {
            total_timesteps: Some(100_000),
            episodes: None,
            schedule_timesteps: None,
            schedule_episodes: None,
        }
    }
}

/// `[eval]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalSection {
    /// Evaluate every this many env steps (0: only at the end).
    pub eval_freq: u64,
    /// Episodes per evaluation (0: none).
    pub n_eval_episodes: u64,
    /// ε of the evaluations (0: greedy; then not written, so configs read as they always did).
    #[serde(skip_serializing_if = "is_greedy")]
    pub epsilon: f64,
}

fn is_greedy(epsilon: &f64) -> bool {
    *epsilon == 0.0
}

impl Default for EvalSection {
    fn default() -> Self {
        EvalSection {
            eval_freq: 10_000,
            n_eval_episodes: 20,
            epsilon: 0.0,
        }
    }
}

impl RunConfig {
    /// Reads `path`, applies `key=value` overrides (dotted keys, TOML values; bare words are
    /// strings), and checks the result. Rule paths in the file resolve against its folder.
    pub fn load(path: &Path, sets: &[String]) -> Result<RunConfig, RunError> {
        let text = crate::read_text(path)?;
        let name = path.display().to_string();
        let mut config = Self::parse(&text, &name, sets)?;
        let base = path.parent().unwrap_or(Path::new("."));
        config.resolve_paths(base)?;
        Ok(config)
    }

    /// Reads a run folder's recorded `config.toml` (as [`RunConfig::load`]): a key its domain
    /// added after the run was recorded ([`crate::domain::AddedKey`]) and that the file lacks
    /// takes the value that reproduces the run, not today's default.
    pub fn load_recorded(path: &Path) -> Result<RunConfig, RunError> {
        let text = crate::read_text(path)?;
        let name = path.display().to_string();
        let mut table: toml::Table =
            toml::from_str(&text).map_err(|e| ConfigIssue::from_toml(&e, &name, Some(&text)))?;
        let domain = table
            .get("env")
            .and_then(|env| env.get("name"))
            .and_then(|n| n.as_str())
            .and_then(|n| EnvName::deserialize(toml::Value::String(n.into())).ok());
        let text = match (domain, table.get_mut("env").and_then(|e| e.as_table_mut())) {
            (Some(domain), Some(env))
                if crate::domain::added_keys(domain)
                    .iter()
                    .any(|a| !env.contains_key(a.key)) =>
            {
                for added in crate::domain::added_keys(domain) {
                    env.entry(added.key)
                        .or_insert_with(|| toml::Value::String(added.before.into()));
                }
                toml::to_string(&table)
                    .map_err(|e| RunError::config(format!("{name}: cannot print: {e}")))?
            }
            _ => text,
        };
        let mut config = Self::parse(&text, &name, &[])?;
        let base = path.parent().unwrap_or(Path::new("."));
        config.resolve_paths(base)?;
        Ok(config)
    }

    /// Makes the advisor's rule paths absolute, relative to `base`; they must exist.
    pub fn resolve_paths(&mut self, base: &Path) -> Result<(), RunError> {
        let resolve = |p: &mut PathBuf, key: &str| -> Result<(), RunError> {
            let joined = if p.is_absolute() {
                p.clone()
            } else {
                base.join(&*p)
            };
            *p = std::fs::canonicalize(&joined).map_err(|e| {
                ConfigIssue::at_key(key, format!("cannot read {} ({e})", joined.display()))
            })?;
            Ok(())
        };
        if let Some(rm) = &mut self.reward_machine
            && let Some(p) = &mut rm.file
        {
            resolve(p, "reward_machine.file")?;
        }
        let Some(advisor) = &mut self.advisor else {
            return Ok(());
        };
        for p in advisor.policy.iter_mut().flatten() {
            resolve(p, "advisor.policy")?;
        }
        if let Some(p) = &mut advisor.action_map {
            resolve(p, "advisor.action_map")?;
        }
        Ok(())
    }

    /// As [`RunConfig::load`], from text; `name` names the source in errors.
    pub fn parse(text: &str, name: &str, sets: &[String]) -> Result<RunConfig, RunError> {
        // Deserialise the file alone first, so errors carry its line and column.
        let mut config: RunConfig =
            toml::from_str(text).map_err(|e| ConfigIssue::from_toml(&e, name, Some(text)))?;
        // `[env]` is kept as a table for its domain; read it as the domain's section from the
        // text too, for the same reason.
        crate::domain::check_text(config.env.name, text, name)?;
        if sets.is_empty() {
            config.upgrade().map_err(|e| e.in_source(name))?;
        } else {
            let mut table: toml::Table =
                toml::from_str(text).map_err(|e| ConfigIssue::from_toml(&e, name, Some(text)))?;
            for set in sets {
                apply_set(&mut table, set)?;
            }
            config = Self::from_table(table, &format!("{name} with its overrides"))?;
        }
        config.validate().map_err(|e| e.in_source(name))?;
        Ok(config)
    }

    /// Deserialises an already merged table (no validation); `name` names it in errors.
    pub fn from_table(table: toml::Table, name: &str) -> Result<RunConfig, RunError> {
        let mut config =
            RunConfig::deserialize(table).map_err(|e| ConfigIssue::from_toml(&e, name, None))?;
        config.upgrade().map_err(|e| e.in_source(name))?;
        Ok(config)
    }

    /// Moves `[env] frame_stack` and `object_memory`, where configurations written before
    /// `[agent.extensions]` existed have them, to `[agent.extensions]`; both places at once is
    /// an error naming both.
    fn upgrade(&mut self) -> Result<(), ConfigIssue> {
        let both = |key: &str| {
            ConfigIssue::at_key(
                format!("agent.extensions.{key}"),
                format!(
                    "`{key}` is given both under [env] and under [agent.extensions]; keep the \
                     one under [agent.extensions]"
                ),
            )
        };
        let extensions = &mut self.agent.extensions;
        if let Some(v) = self.env.keys.remove("frame_stack") {
            let k = v
                .as_integer()
                .and_then(|k| usize::try_from(k).ok())
                .ok_or_else(|| {
                    ConfigIssue::at_key("env.frame_stack", format!("{v} is not a number of frames"))
                })?;
            if extensions.frame_stack != 1 && extensions.frame_stack != k {
                return Err(both("frame_stack"));
            }
            extensions.frame_stack = k;
        }
        if let Some(v) = self.env.keys.remove("object_memory") {
            let on = v.as_bool().ok_or_else(|| {
                ConfigIssue::at_key("env.object_memory", format!("{v} is not true or false"))
            })?;
            if extensions.object_memory && !on {
                return Err(both("object_memory"));
            }
            extensions.object_memory = on;
        }
        Ok(())
    }

    /// Checks what serde cannot: the environment's keys, the budget, the agent, ρ.
    pub fn validate(&self) -> Result<(), ConfigIssue> {
        crate::domain::check(&self.env)?;
        let frames = self.agent.extensions.frame_stack;
        if !(1..=srdqn_env::frame_stack::MAX_FRAMES).contains(&frames) {
            return Err(ConfigIssue::at_key(
                "agent.extensions.frame_stack",
                format!(
                    "{frames} is not in 1..={}",
                    srdqn_env::frame_stack::MAX_FRAMES
                ),
            ));
        }
        self.schedule()?;
        self.agent.validate().map_err(|e| match e {
            srdqn_dqn::TrainError::Config { key, message } => {
                ConfigIssue::at_key(format!("agent.{key}"), message)
            }
            other => ConfigIssue::at_key("agent", other.to_string()),
        })?;
        if self.checkpoint_secs.is_nan() || self.checkpoint_secs < 0.0 {
            return Err(ConfigIssue::at_key(
                "checkpoint_secs",
                format!("{} is not a number of seconds ≥ 0", self.checkpoint_secs),
            ));
        }
        if !(0.0..=1.0).contains(&self.eval.epsilon) {
            return Err(ConfigIssue::at_key(
                "eval.epsilon",
                format!("{} is not a probability in [0, 1]", self.eval.epsilon),
            ));
        }
        if self.agent.extensions.advice_margin > 0.0 && !self.guided() {
            return Err(ConfigIssue::at_key(
                "agent.extensions.advice_margin",
                "the margin loss teaches the advised actions; it needs an [advisor] with a mode \
                 other than none",
            ));
        }
        if let Some(a) = &self.advisor
            && !(0.0..1.0).contains(&a.rho)
        {
            return Err(ConfigIssue::at_key(
                "advisor.rho",
                format!("{} is not in [0, 1)", a.rho),
            ));
        }
        if let Some(rm) = &self.reward_machine {
            if self.env.name == crate::domain::EnvName::External {
                return Err(ConfigIssue::at_key(
                    "reward_machine",
                    "the user's own environment reports no propositions for a reward machine",
                ));
            }
            if frames != 1 {
                return Err(ConfigIssue::at_key(
                    "agent.extensions.frame_stack",
                    "a reward machine's run observes one frame; leave it at 1",
                ));
            }
            if self.agent.extensions.object_memory {
                return Err(ConfigIssue::at_key(
                    "agent.extensions.object_memory",
                    "a reward machine's run observes the view alone; leave it off",
                ));
            }
            if !(0.0..=1.0).contains(&rm.rs_gamma) {
                return Err(ConfigIssue::at_key(
                    "reward_machine.rs_gamma",
                    format!("{} is not in [0, 1]", rm.rs_gamma),
                ));
            }
            if rm.crm
                && let Some(why) = crate::domain::progress_in_observation(&self.env)?
            {
                // CRM replays each step once per machine state; an observation that holds the
                // task's progress would pair it with machine states that contradict it.
                // Rewriting the observation per machine state cannot be done in general: it
                // may carry progress that the task's machine does not track.
                return Err(ConfigIssue::at_key(
                    "reward_machine.crm",
                    format!(
                        "true with {why}: CRM's counterfactual experiences would pair that \
                         progress with machine states that contradict it; use another [env] \
                         observation or crm = false"
                    ),
                ));
            }
            if self.guided() {
                return Err(ConfigIssue::at_key(
                    "reward_machine",
                    "RM-DQN and SR-DQN are separate methods; drop [advisor] (or set its mode to \
                     none)",
                ));
            }
            if self.agent.policy == srdqn_dqn::Policy::CnnPolicy {
                return Err(ConfigIssue::at_key(
                    "reward_machine",
                    "the observation is the environment's followed by the one-hot machine \
                     state, flat: use [agent] policy = \"MlpPolicy\"",
                ));
            }
        }
        Ok(())
    }

    /// The budget.
    pub fn budget(&self) -> Result<Budget, ConfigIssue> {
        let bad = |message: &str| Err(ConfigIssue::at_key("budget", message));
        match (self.budget.total_timesteps, self.budget.episodes) {
            (Some(t), None) if t > 0 => Ok(Budget::Timesteps(t)),
            (None, Some(e)) if e > 0 => Ok(Budget::Episodes(e)),
            (Some(_), Some(_)) => bad("give `total_timesteps` or `episodes`, not both"),
            (None, None) => bad("give `total_timesteps` or `episodes`"),
            _ => bad("the budget must be positive"),
        }
    }

    /// The budget ε's schedule and the replay buffer's cap are computed from: the budget, or
    /// `schedule_timesteps` / `schedule_episodes` (of the same kind).
    pub fn schedule(&self) -> Result<Budget, ConfigIssue> {
        let budget = self.budget()?;
        match (
            budget,
            self.budget.schedule_timesteps,
            self.budget.schedule_episodes,
        ) {
            (_, Some(0), _) | (_, _, Some(0)) => {
                Err(ConfigIssue::at_key("budget", "a schedule must be positive"))
            }
            (Budget::Timesteps(_), Some(t), None) => Ok(Budget::Timesteps(t)),
            (Budget::Episodes(_), None, Some(e)) => Ok(Budget::Episodes(e)),
            (budget, None, None) => Ok(budget),
            (Budget::Timesteps(_), _, Some(_)) => Err(ConfigIssue::at_key(
                "budget.schedule_episodes",
                "the budget is in env steps (total_timesteps); give schedule_timesteps",
            )),
            (Budget::Episodes(_), Some(_), _) => Err(ConfigIssue::at_key(
                "budget.schedule_timesteps",
                "the budget is in episodes; give schedule_episodes",
            )),
        }
    }

    /// The run specification for the trainer.
    pub fn run_spec(&self) -> Result<RunSpec, RunError> {
        Ok(RunSpec {
            seed: self.seed,
            budget: self.budget()?,
            schedule: Some(self.schedule()?),
            eval_freq: self.eval.eval_freq,
            n_eval_episodes: self.eval.n_eval_episodes,
            eval_epsilon: self.eval.epsilon,
            checkpoint_freq: self.checkpoint_freq,
            snapshot_freq: self.snapshot_freq,
            checkpoint_secs: self.checkpoint_secs,
            guide_warmup: self.advisor.as_ref().is_none_or(|a| a.guide_warmup),
        })
    }

    /// Whether the run is guided: an `[advisor]` whose mode is not `none`.
    pub fn guided(&self) -> bool {
        self.advisor.as_ref().is_some_and(|a| a.mode != Mode::None)
    }

    /// The method's name for messages: `RM-DQN` (with `[reward_machine]`), `SR-DQN` or `DQN`.
    pub fn method(&self) -> &'static str {
        if self.reward_machine.is_some() {
            "RM-DQN"
        } else if self.guided() {
            "SR-DQN"
        } else {
            "DQN"
        }
    }

    /// The configuration as `config.toml` records it.
    pub fn to_toml(&self) -> Result<String, RunError> {
        toml::to_string(self).map_err(|e| RunError::config(format!("cannot print the config: {e}")))
    }
}

/// `policy = "a.lp"` or `policy = ["a.lp", "b.lp"]`.
fn one_or_many_paths<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<Vec<PathBuf>>, D::Error> {
    struct Paths;
    impl<'de> serde::de::Visitor<'de> for Paths {
        type Value = Vec<PathBuf>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a rule file path or a list of them")
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
            Ok(vec![PathBuf::from(v)])
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some(p) = seq.next_element::<PathBuf>()? {
                out.push(p);
            }
            Ok(out)
        }
    }
    d.deserialize_any(Paths).map(Some)
}

/// The keys whose values are rule file paths.
pub const PATH_KEYS: [&str; 3] = [
    "advisor.policy",
    "advisor.action_map",
    "reward_machine.file",
];

/// Reads the value of a `key=value` override: TOML if it parses, else the bare string.
pub fn parse_value(raw: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {}", raw.trim())) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.trim().into())),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    }
}

/// Sets `a.b.c = value` in `table`; the value is read as TOML, or taken as a string. Rule
/// paths ([`PATH_KEYS`]) are made absolute from the current folder: typed on a command line,
/// they are relative to where the user stands, not to the config file.
pub fn apply_set(table: &mut toml::Table, set: &str) -> Result<(), RunError> {
    let source = format!("override `{set}`");
    let (key, raw) = set
        .split_once('=')
        .ok_or_else(|| ConfigIssue::new("expected key=value").in_source(&source))?;
    let cwd = std::env::current_dir().map_err(|source| RunError::Io {
        path: ".".into(),
        action: "cannot read the current folder",
        source,
    })?;
    set_key(table, key.trim(), parse_value(raw), &cwd)
        .map_err(|e| ConfigIssue::at_key(key.trim(), e).in_source(source).into())
}

/// Sets the dotted `key` to `value` in `table`; rule paths ([`PATH_KEYS`]) that are relative
/// are joined to `base`.
pub fn set_key(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
    base: &Path,
) -> Result<(), String> {
    let value = if PATH_KEYS.contains(&key) {
        let absolute = |v: toml::Value| match v {
            toml::Value::String(p) => {
                toml::Value::String(base.join(p).to_string_lossy().into_owned())
            }
            other => other,
        };
        match value {
            toml::Value::Array(items) => {
                toml::Value::Array(items.into_iter().map(absolute).collect())
            }
            other => absolute(other),
        }
    } else {
        value
    };
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts
        .pop()
        .filter(|k| !k.is_empty())
        .ok_or_else(|| "empty key".to_string())?;
    let mut node = table;
    for part in parts {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{part}` is not a table"))?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;

    const GOOD: &str = "seed = 3\n[env]\nname = \"doorkey\"\nsize = 5\n[agent]\ngamma = 0.95\n";

    fn err(text: &str) -> String {
        issue(text).to_string()
    }

    /// The configuration error of `text`, read as `t.toml`.
    fn issue(text: &str) -> ConfigIssue {
        match RunConfig::parse(text, "t.toml", &[]) {
            Err(RunError::Config(issue)) => issue,
            other => panic!("{text}: {other:?}"),
        }
    }

    #[test]
    fn parses_and_overrides() {
        let c = RunConfig::parse(GOOD, "t.toml", &[]).unwrap();
        assert_eq!((c.seed, c.agent.gamma), (3, 0.95));
        assert_eq!(c.agent.batch_size, 32, "SB3 default");
        let sets = ["agent.gamma=0.9".to_string(), "env.keys=2".to_string()];
        let c = RunConfig::parse(GOOD, "t.toml", &sets).unwrap();
        let env = crate::domain::doorkey::DoorKeyDomain::read_config(&c.env).unwrap();
        assert_eq!((c.agent.gamma, env.n_keys, env.size), (0.9, 2, 5));
    }

    /// Checks that `text`'s error is at `line` of t.toml, about `key`, and says `word`.
    fn assert_issue(text: &str, line: usize, key: &str, word: &str) {
        let issue = issue(text);
        assert_eq!(issue.source.as_deref(), Some("t.toml"), "{text}: {issue}");
        assert_eq!(issue.line, Some(line), "{text}: {issue}");
        assert_eq!(issue.key.as_deref(), Some(key), "{text}: {issue}");
        assert!(issue.message.contains(word), "{text}: {issue}");
        let printed = issue.to_string();
        assert!(printed.starts_with(&format!("t.toml:{line}:")), "{printed}");
    }

    #[test]
    fn unknown_and_ill_typed_keys_name_key_and_line() {
        let gama = "seed = 3\n[env]\nname = \"doorkey\"\n[agent]\ngama = 0.95\n";
        assert_issue(gama, 5, "agent.gama", "gama");
        assert_issue(
            "[env]\nname = \"doorkey\"\nsize = \"big\"\n",
            3,
            "env.size",
            "string",
        );
        // A key of another domain, or misspelt, is reported where it is written, with the
        // keys the domain accepts.
        assert_issue(
            "[env]\nname = \"doorkey\"\nsize = 5\ntask = \"PatrolAB\"\n",
            4,
            "env.task",
            "keys",
        );
        assert_issue(
            "[env]\nsize = 5\nname = \"officeworld\"\n",
            2,
            "env.size",
            "map",
        );
        // An override has no line; its source is the override.
        let e = RunConfig::parse(GOOD, "t.toml", &["agent.gama=1".into()]).unwrap_err();
        assert!(e.to_string().contains("gama"), "{e}");
        let Err(RunError::Config(bad_set)) = RunConfig::parse(GOOD, "t.toml", &["agent".into()])
        else {
            panic!("an override without `=` is refused");
        };
        assert_eq!(bad_set.source.as_deref(), Some("override `agent`"));
    }

    #[test]
    fn names_are_checked_where_they_are_written() {
        let cases = [
            ("[env]\nname = \"grid\"\n", 2, "env.name", "doorkey"),
            (
                "[env]\nname = \"doorkey\"\nactions = \"all\"\n",
                3,
                "env.actions",
                "minigrid",
            ),
            (
                "[env]\nname = \"officeworld\"\ntask = \"Coffee\"\n",
                3,
                "env.task",
                "PatrolAB",
            ),
            (
                "[env]\nname = \"officeworld\"\nmap = \"rand\"\n",
                3,
                "env.map",
                "random:SEED",
            ),
            (
                "[env]\nname = \"doorkey\"\n[advisor]\nmode = \"all\"\n",
                4,
                "advisor.mode",
                "exploitation",
            ),
            (
                "keep_final = \"some\"\n[env]\nname = \"doorkey\"\n",
                1,
                "keep_final",
                "full",
            ),
            (
                "[env]\nname = \"officeworld\"\n[advisor]\nmode = \"both\"\nrules = \"papers\"\n",
                5,
                "advisor.rules",
                "paper",
            ),
        ];
        for (text, line, key, expected) in cases {
            assert_issue(text, line, key, expected);
        }
    }

    #[test]
    fn semantic_errors_name_the_key() {
        let cases = [
            (
                "[env]\nname = \"doorkey\"\nsize = 5\nkeys = 3\n",
                "env.keys",
            ),
            (
                "[env]\nname = \"doorkey\"\ntask = \"DeliverCoffee\"\n",
                "env.task",
            ),
            ("[env]\nname = \"officeworld\"\nsize = 5\n", "env.size"),
            (
                "[env]\nname = \"doorkey\"\nobservation = \"flags\"\n",
                "env.observation",
            ),
            ("[env]\nname = \"doorkey\"\nsize = 100000\n", "env.size"),
            (
                "[env]\nname = \"doorkey\"\nmax_steps = 0\n",
                "env.max_steps",
            ),
            (
                "[env]\nname = \"doorkey\"\n[agent]\ngamma = 2.0\n",
                "agent.gamma",
            ),
            (
                "[env]\nname = \"doorkey\"\n[advisor]\nrho = 1.0\n",
                "advisor.rho",
            ),
            (
                "[env]\nname = \"doorkey\"\n[budget]\nepisodes = 5\ntotal_timesteps = 5\n",
                "budget",
            ),
            (
                "[env]\nname = \"doorkey\"\n[agent.extensions]\nn_step = 0\n",
                "agent.extensions.n_step",
            ),
        ];
        for (text, key) in cases {
            let issue = issue(text);
            assert_eq!(issue.key.as_deref(), Some(key), "{text}: {issue}");
            assert_eq!(issue.source.as_deref(), Some("t.toml"), "{text}: {issue}");
        }
    }

    #[test]
    fn reward_machine_section_errors_name_key_and_line() {
        let base = "[env]\nname = \"doorkey\"\n[reward_machine]\n";
        assert_issue(
            &format!("{base}crm = true\nshapng = true\n"),
            5,
            "reward_machine.shapng",
            "shaping",
        );
        assert_issue(
            &format!("{base}crm = \"yes\"\n"),
            4,
            "reward_machine.crm",
            "bool",
        );
        let e = issue(&format!("{base}rs_gamma = 1.5\n"));
        assert_eq!(e.key.as_deref(), Some("reward_machine.rs_gamma"), "{e}");
        let e = err(&format!("{base}[agent]\npolicy = \"CnnPolicy\"\n"));
        assert!(e.contains("MlpPolicy"), "{e}");
        let e = err(&format!("{base}[advisor]\nmode = \"both\"\n"));
        assert!(e.contains("[advisor]"), "{e}");
        let c = RunConfig::parse(&format!("{base}crm = true\n"), "t.toml", &[]).unwrap();
        assert_eq!(c.method(), "RM-DQN");
        let rm = c.reward_machine.as_ref().unwrap();
        assert_eq!((rm.crm, rm.shaping, rm.rs_gamma), (true, false, 0.9));
        let again = RunConfig::parse(&c.to_toml().unwrap(), "config.toml", &[]).unwrap();
        assert_eq!(c.to_toml().unwrap(), again.to_toml().unwrap());
        let mut missing = c.clone();
        missing.reward_machine.as_mut().unwrap().file = Some("no/such.txt".into());
        let Err(RunError::Config(e)) = missing.resolve_paths(Path::new(".")) else {
            panic!("a missing machine file is refused");
        };
        assert_eq!(e.key.as_deref(), Some("reward_machine.file"), "{e}");
        assert!(
            e.to_string().contains("[reward_machine] file") && e.message.contains("no/such.txt"),
            "{e}"
        );
    }

    #[test]
    fn crm_with_the_flags_observation_is_refused_naming_both_keys() {
        let office = "[env]\nname = \"officeworld\"\n";
        for observation in ["", "observation = \"flags\"\n"] {
            let e = err(&format!(
                "{office}{observation}[reward_machine]\ncrm = true\n"
            ));
            assert!(
                e.contains("[reward_machine] crm") && e.contains("[env] observation"),
                "{e}"
            );
        }
        // The reference's observation, or no CRM, is fine.
        let position =
            format!("{office}observation = \"position\"\n[reward_machine]\ncrm = true\n");
        assert!(RunConfig::parse(&position, "t.toml", &[]).is_ok());
        let no_crm = format!("{office}[reward_machine]\ncrm = false\n");
        assert!(RunConfig::parse(&no_crm, "t.toml", &[]).is_ok());
        // A --set that turns CRM on over the flags is refused too.
        let e = RunConfig::parse(&no_crm, "t.toml", &["reward_machine.crm=true".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("[env] observation"), "{e}");
    }

    #[test]
    fn the_recorded_config_reads_back_the_same() {
        let text = "seed = 2\nkeep_final = \"full\"\n[env]\nname = \"officeworld\"\ntask = \
                    \"PatrolAB\"\nmap = \"random:7\"\n[advisor]\nmode = \"exploration\"\n";
        let c = RunConfig::parse(text, "t.toml", &[]).unwrap();
        let again = RunConfig::parse(&c.to_toml().unwrap(), "config.toml", &[]).unwrap();
        assert_eq!(c.to_toml().unwrap(), again.to_toml().unwrap());
        let env = crate::domain::officeworld::OfficeDomain::read_config(&again.env).unwrap();
        assert_eq!(env.task, srdqn_env::officeworld::OfficeTask::PatrolAB);
        assert_eq!(env.map, srdqn_env::officeworld::MapSource::Random(7));
        assert!(
            !c.to_toml().unwrap().contains("rescale"),
            "the default stays unrecorded"
        );
        let shifted =
            RunConfig::parse(text, "t.toml", &["advisor.rescale=shifted".into()]).unwrap();
        assert!(shifted.to_toml().unwrap().contains("rescale = \"shifted\""));
        assert_eq!(shifted.advisor.unwrap().rescale, Rescale::Shifted);
        assert_eq!(again.advisor.unwrap().mode, Mode::Exploration);
        assert_eq!(again.keep_final, KeepFinal::Full);
    }

    #[test]
    fn doorkey_layouts_default_to_minigrids_but_recorded_runs_keep_theirs() {
        use crate::domain::doorkey::DoorKeyDomain;
        use srdqn_env::Layouts;
        let user = RunConfig::parse(GOOD, "t.toml", &[]).unwrap();
        let layouts = |c: &RunConfig| DoorKeyDomain::read_config(&c.env).unwrap().layouts;
        assert_eq!(layouts(&user), Layouts::MiniGrid);
        // Recorded explicitly, so that the run reads back the same whatever the default.
        let recorded = user.to_toml().unwrap();
        assert!(recorded.contains("layouts = \"minigrid\""), "{recorded}");
        let dir = std::env::temp_dir().join(format!("srdqn-layouts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("config.toml");
        std::fs::write(&path, &recorded).unwrap();
        assert_eq!(
            layouts(&RunConfig::load_recorded(&path).unwrap()),
            Layouts::MiniGrid
        );
        // A run recorded before the key existed drew its layouts from srdqn's generator.
        std::fs::write(&path, GOOD).unwrap();
        let old = RunConfig::load_recorded(&path).unwrap();
        assert_eq!(layouts(&old), Layouts::Srdqn);
        assert_eq!(
            layouts(&RunConfig::load(&path, &[]).unwrap()),
            Layouts::MiniGrid
        );
        let again = old.to_toml().unwrap();
        assert!(again.contains("layouts = \"srdqn\""), "{again}");
        // Other domains have no such key.
        let office = "[env]\nname = \"officeworld\"\n";
        std::fs::write(&path, office).unwrap();
        let o = RunConfig::load_recorded(&path).unwrap();
        assert!(!o.to_toml().unwrap().contains("layouts"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn minigrid_family_configs_name_their_task() {
        let base = "[env]\nname = \"minigrid\"\n";
        let e = issue(base);
        assert_eq!(e.key.as_deref(), Some("env.id"), "{e}");
        assert!(e.message.contains("MiniGrid-KeyCorridorS3R1-v0"), "{e}");
        let e = issue(&format!("{base}id = \"MiniGrid-Nope-v0\"\n"));
        assert_eq!(e.key.as_deref(), Some("env.id"), "{e}");
        assert!(e.message.contains("MiniGrid-Nope-v0"), "{e}");
        let c = RunConfig::parse(
            &format!("{base}id = \"MiniGrid-KeyCorridorS3R1-v0\"\n[reward_machine]\ncrm = false\n"),
            "t.toml",
            &[],
        )
        .unwrap();
        assert_eq!(c.method(), "RM-DQN");
        let env = crate::domain::minigrid::MiniGridDomain::read_config(&c.env).unwrap();
        assert_eq!(env.id, srdqn_env::MiniGridId::KeyCorridorS3R1);
        assert_eq!(env.actions, srdqn_env::ActionSet::Minigrid);
    }

    #[test]
    fn extensions_written_before_agent_extensions_read_the_same() {
        let old = "[env]\nname = \"doorkey\"\nframe_stack = 2\nobject_memory = true\n\
                   [agent]\nn_step = 3\ndouble_q = false\nobs_scale = 1.0\n";
        let new = "[env]\nname = \"doorkey\"\n[agent.extensions]\nn_step = 3\n\
                   frame_stack = 2\nobject_memory = true\n";
        let (a, b) = (
            RunConfig::parse(old, "old.toml", &[]).unwrap(),
            RunConfig::parse(new, "new.toml", &[]).unwrap(),
        );
        assert_eq!(a.to_toml().unwrap(), b.to_toml().unwrap());
        let ext = &a.agent.extensions;
        assert_eq!(
            (ext.n_step, ext.frame_stack, ext.object_memory),
            (3, 2, true)
        );
        // Recorded under [agent.extensions], and only what is set.
        let text = a.to_toml().unwrap();
        assert!(text.contains("[agent.extensions]\nn_step = 3\n"), "{text}");
        assert!(
            !text.contains("double_q") && !text.contains("obs_scale"),
            "{text}"
        );
        // --set with the old keys, as experiment files written before wrote them.
        let sets = [
            "agent.n_step=3".to_string(),
            "env.frame_stack=2".to_string(),
        ];
        let c = RunConfig::parse("[env]\nname = \"doorkey\"\n", "t.toml", &sets).unwrap();
        assert_eq!(
            (c.agent.extensions.n_step, c.agent.extensions.frame_stack),
            (3, 2)
        );
        // Both places with different values: an error naming both.
        for (text, key) in [
            (format!("{new}[agent]\nn_step = 2\n"), "n_step"),
            (
                "[env]\nname = \"doorkey\"\nframe_stack = 3\n[agent.extensions]\nframe_stack = 2\n"
                    .to_string(),
                "frame_stack",
            ),
        ] {
            let e = err(&text);
            assert!(
                e.contains(key) && e.contains("[agent.extensions]"),
                "{text}: {e}"
            );
        }
    }
}

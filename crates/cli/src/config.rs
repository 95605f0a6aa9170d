//! The run configuration file (TOML): environment, agent, budget, evaluation, seed, output.
//!
//! ```toml
//! seed = 0
//! out = "runs/doorkey5-dqn"        # optional; default runs/<config name>-seed<seed>
//! checkpoint_freq = 100000         # optional; checkpoints also at the end
//!
//! [env]
//! name = "doorkey"                 # doorkey | officeworld
//! size = 5                         # doorkey: grid side
//! keys = 1                         # doorkey: number of keys
//! actions = "paper"                # doorkey: minigrid (7) | paper (5)
//! observation = "partial"          # doorkey: partial (7x7 view) | full
//! # task = "DeliverCoffee"         # officeworld task
//! # map = "paper"                  # officeworld: paper | random:SEED
//! # observation = "flags"          # officeworld: flags (position + task flags) | position
//! # max_steps = 250                # both; default MiniGrid's 10·size², OfficeWorld 250
//!
//! [budget]
//! total_timesteps = 100000         # or: episodes = 5000
//!
//! [eval]
//! eval_freq = 10000                # greedy evaluation every N env steps
//! n_eval_episodes = 20
//!
//! [agent]                          # DQN hyperparameters, Stable-Baselines3 names
//! learning_starts = 1000
//! gamma = 0.95
//!
//! [advisor]                        # optional: SR-DQN; without it, plain DQN
//! mode = "both"                    # both | exploration | exploitation | observe | none
//! rho = 0.8                        # weight of the suggested actions, in [0, 1)
//! policy = ["../rules/doorkey/policy.lp"]      # one file or a list; default: the paper's
//! action_map = "../rules/doorkey/action_map.lp" # default: the shipped action map
//! guide_warmup = true              # advise the random actions before learning_starts
//! memo = true                      # memoise answers by the state's facts (exact)
//! ```
//!
//! Rule paths in the file are relative to the config file's folder (to the current folder for
//! the built-in config); rule paths given with `--set` are relative to the current folder, as
//! any path typed on a command line. The run folder's `config.toml` records them as absolute
//! paths.
//!
//! Unknown keys and ill-typed values are errors naming the key and its line.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use serde::{Deserialize, Serialize};
use srdqn_dqn::{Budget, DqnConfig, RunSpec};
use srdqn_env::officeworld::{MapSource, OfficeObservation, OfficeTask};
use srdqn_env::{ActionSet, DoorKeyConfig, Observation, OfficeWorldConfig};

/// A whole run.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// The run's seed.
    #[serde(default)]
    pub seed: u64,
    /// Output folder.
    #[serde(default)]
    pub out: Option<PathBuf>,
    /// Write a checkpoint at the first episode end after every this many env steps
    /// (0: only at the end of the run).
    #[serde(default)]
    pub checkpoint_freq: u64,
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
    #[serde(default)]
    pub advisor: Option<AdvisorSection>,
}

/// `[advisor]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdvisorSection {
    /// `both`, `exploration`, `exploitation`, `observe` (consult and log only) or `none`.
    pub mode: String,
    /// ρ, the weight of suggested actions.
    pub rho: f64,
    /// Partial-policy rule files, one or a list (default: the paper's policy for the domain
    /// and task).
    #[serde(deserialize_with = "one_or_many_paths")]
    pub policy: Option<Vec<PathBuf>>,
    /// Action-map rule file (default: the domain's shipped one).
    pub action_map: Option<PathBuf>,
    /// Advise the uniform warm-up actions before `learning_starts`.
    pub guide_warmup: bool,
    /// Memoise answers by the state's facts (exact; off only to measure).
    pub memo: bool,
}

impl Default for AdvisorSection {
    fn default() -> Self {
        AdvisorSection {
            mode: "both".into(),
            rho: 0.8,
            policy: None,
            action_map: None,
            guide_warmup: true,
            memo: true,
        }
    }
}

/// `[env]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvSection {
    /// `doorkey` or `officeworld`.
    pub name: String,
    /// DoorKey grid side.
    pub size: Option<usize>,
    /// DoorKey keys.
    pub keys: Option<usize>,
    /// DoorKey action set.
    pub actions: Option<String>,
    /// Observation kind.
    pub observation: Option<String>,
    /// OfficeWorld task.
    pub task: Option<String>,
    /// OfficeWorld map.
    pub map: Option<String>,
    /// Step limit.
    pub max_steps: Option<u32>,
}

/// `[budget]`: exactly one of the two.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetSection {
    /// Env steps.
    pub total_timesteps: Option<u64>,
    /// Episodes.
    pub episodes: Option<u64>,
}

impl Default for BudgetSection {
    fn default() -> Self {
        BudgetSection {
            total_timesteps: Some(100_000),
            episodes: None,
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
}

impl Default for EvalSection {
    fn default() -> Self {
        EvalSection {
            eval_freq: 10_000,
            n_eval_episodes: 20,
        }
    }
}

/// The built environment's configuration.
pub enum EnvChoice {
    /// DoorKey.
    DoorKey(DoorKeyConfig),
    /// OfficeWorld.
    Office(OfficeWorldConfig),
}

impl RunConfig {
    /// Reads `path`, applies `key=value` overrides (dotted keys, TOML values; bare words are
    /// strings), and checks the result.
    pub fn load(path: &Path, sets: &[String]) -> anyhow::Result<RunConfig> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let name = path.display().to_string();
        let mut config = Self::parse(&text, &name, sets)?;
        let base = path.parent().unwrap_or(Path::new("."));
        config.resolve_paths(base)?;
        Ok(config)
    }

    /// Makes the advisor's rule paths absolute, relative to `base`; they must exist.
    pub fn resolve_paths(&mut self, base: &Path) -> anyhow::Result<()> {
        let Some(advisor) = &mut self.advisor else {
            return Ok(());
        };
        let resolve = |p: &mut PathBuf, key: &str| -> anyhow::Result<()> {
            let joined = if p.is_absolute() {
                p.clone()
            } else {
                base.join(&*p)
            };
            *p = std::fs::canonicalize(&joined)
                .map_err(|e| anyhow!("[advisor] {key}: cannot read {} ({e})", joined.display()))?;
            Ok(())
        };
        for p in advisor.policy.iter_mut().flatten() {
            resolve(p, "policy")?;
        }
        if let Some(p) = &mut advisor.action_map {
            resolve(p, "action_map")?;
        }
        Ok(())
    }

    /// As [`RunConfig::load`], from text; `name` names the source in errors.
    pub fn parse(text: &str, name: &str, sets: &[String]) -> anyhow::Result<RunConfig> {
        // Deserialise the file alone first, so errors carry its line and column.
        let mut config: RunConfig =
            toml::from_str(text).map_err(|e| anyhow!("{name}: {}", e.to_string().trim_end()))?;
        if !sets.is_empty() {
            let mut table: toml::Table =
                toml::from_str(text).map_err(|e| anyhow!("{name}: {e}"))?;
            for set in sets {
                apply_set(&mut table, set)?;
            }
            config = RunConfig::deserialize(table)
                .map_err(|e| anyhow!("{name} with --set: {}", e.to_string().trim_end()))?;
        }
        config.validate().with_context(|| name.to_string())?;
        Ok(config)
    }

    fn validate(&self) -> anyhow::Result<()> {
        self.env_choice()?;
        self.budget()?;
        self.agent.validate().map_err(|e| anyhow!("[agent] {e}"))?;
        if let Some(a) = &self.advisor {
            if srdqn_advisor::Mode::from_name(&a.mode).is_none() {
                bail!(
                    "[advisor] mode: `{}` is not `both`, `exploration`, `exploitation`, `observe` or `none`",
                    a.mode
                );
            }
            if !(0.0..1.0).contains(&a.rho) {
                bail!("[advisor] rho: {} is not in [0, 1)", a.rho);
            }
        }
        Ok(())
    }

    /// The budget.
    pub fn budget(&self) -> anyhow::Result<Budget> {
        match (self.budget.total_timesteps, self.budget.episodes) {
            (Some(t), None) if t > 0 => Ok(Budget::Timesteps(t)),
            (None, Some(e)) if e > 0 => Ok(Budget::Episodes(e)),
            (Some(_), Some(_)) => bail!("[budget]: give `total_timesteps` or `episodes`, not both"),
            (None, None) => bail!("[budget]: give `total_timesteps` or `episodes`"),
            _ => bail!("[budget]: the budget must be positive"),
        }
    }

    /// The run specification for the trainer.
    pub fn run_spec(&self) -> anyhow::Result<RunSpec> {
        Ok(RunSpec {
            seed: self.seed,
            budget: self.budget()?,
            eval_freq: self.eval.eval_freq,
            n_eval_episodes: self.eval.n_eval_episodes,
            checkpoint_freq: self.checkpoint_freq,
            guide_warmup: self.advisor.as_ref().is_none_or(|a| a.guide_warmup),
        })
    }

    /// The environment to build, checked.
    pub fn env_choice(&self) -> anyhow::Result<EnvChoice> {
        let e = &self.env;
        let only = |key: &str, set: bool, kind: &str| -> anyhow::Result<()> {
            if set {
                bail!("[env] `{key}` does not apply to `{kind}`");
            }
            Ok(())
        };
        match e.name.as_str() {
            "doorkey" => {
                only("task", e.task.is_some(), "doorkey")?;
                only("map", e.map.is_some(), "doorkey")?;
                let actions = match e.actions.as_deref() {
                    None | Some("paper") => ActionSet::Paper,
                    Some("minigrid") => ActionSet::Minigrid,
                    Some(other) => bail!("[env] actions: `{other}` is not `paper` or `minigrid`"),
                };
                let observation = match e.observation.as_deref() {
                    None | Some("partial") => Observation::Partial,
                    Some("full") => Observation::Full,
                    Some(other) => {
                        bail!("[env] observation: `{other}` is not `partial` or `full`")
                    }
                };
                let config = DoorKeyConfig {
                    size: e.size.unwrap_or(8),
                    n_keys: e.keys.unwrap_or(1),
                    actions,
                    observation,
                    max_steps: e.max_steps,
                };
                // Build once to check size and keys.
                srdqn_env::DoorKey::new(config.clone()).map_err(|err| anyhow!("[env] {err}"))?;
                Ok(EnvChoice::DoorKey(config))
            }
            "officeworld" => {
                only("size", e.size.is_some(), "officeworld")?;
                only("keys", e.keys.is_some(), "officeworld")?;
                only("actions", e.actions.is_some(), "officeworld")?;
                let task_name = e.task.as_deref().unwrap_or("DeliverCoffee");
                let task = OfficeTask::from_name(task_name).ok_or_else(|| {
                    let names: Vec<_> = OfficeTask::ALL.iter().map(|t| t.name()).collect();
                    anyhow!("[env] task: `{task_name}` is not one of {names:?}")
                })?;
                let map = match e.map.as_deref() {
                    None | Some("paper") => MapSource::Paper,
                    Some(other) => match other.strip_prefix("random:").map(str::parse::<u64>) {
                        Some(Ok(seed)) => MapSource::Random(seed),
                        _ => bail!("[env] map: `{other}` is not `paper` or `random:SEED`"),
                    },
                };
                let observation = match e.observation.as_deref() {
                    None | Some("flags") => OfficeObservation::PositionAndFlags,
                    Some("position") => OfficeObservation::Position,
                    Some(other) => {
                        bail!("[env] observation: `{other}` is not `flags` or `position`")
                    }
                };
                Ok(EnvChoice::Office(OfficeWorldConfig {
                    task,
                    map,
                    observation,
                    max_steps: e.max_steps.unwrap_or(250),
                }))
            }
            other => bail!("[env] name: `{other}` is not `doorkey` or `officeworld`"),
        }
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
const PATH_KEYS: [&str; 2] = ["advisor.policy", "advisor.action_map"];

/// Sets `a.b.c = value` in `table`; the value is read as TOML, or taken as a string. Rule
/// paths ([`PATH_KEYS`]) are made absolute from the current folder: typed on a command line,
/// they are relative to where the user stands, not to the config file.
fn apply_set(table: &mut toml::Table, set: &str) -> anyhow::Result<()> {
    let (key, raw) = set
        .split_once('=')
        .ok_or_else(|| anyhow!("--set `{set}`: expected key=value"))?;
    let key = key.trim();
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {}", raw.trim())) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.trim().into())),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let value = if PATH_KEYS.contains(&key) {
        let cwd = std::env::current_dir().context("--set: the current folder")?;
        let absolute = |v: toml::Value| match v {
            toml::Value::String(p) => {
                toml::Value::String(cwd.join(p).to_string_lossy().into_owned())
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
        .ok_or_else(|| anyhow!("--set `{set}`: empty key"))?;
    let mut node = table;
    for part in parts {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| anyhow!("--set `{set}`: `{part}` is not a table"))?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "seed = 3\n[env]\nname = \"doorkey\"\nsize = 5\n[agent]\ngamma = 0.95\n";

    #[test]
    fn parses_and_overrides() {
        let c = RunConfig::parse(GOOD, "t.toml", &[]).unwrap();
        assert_eq!((c.seed, c.agent.gamma), (3, 0.95));
        assert_eq!(c.agent.batch_size, 32, "SB3 default");
        let sets = ["agent.gamma=0.9".to_string(), "env.keys=2".to_string()];
        let c = RunConfig::parse(GOOD, "t.toml", &sets).unwrap();
        assert_eq!((c.agent.gamma, c.env.keys), (0.9, Some(2)));
    }

    #[test]
    fn unknown_and_ill_typed_keys_name_key_and_line() {
        let text = "seed = 3\n[env]\nname = \"doorkey\"\n[agent]\ngama = 0.95\n";
        let err = RunConfig::parse(text, "t.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("t.toml") && err.contains("line 5") && err.contains("gama"),
            "{err}"
        );
        let text = "[env]\nname = \"doorkey\"\nsize = \"big\"\n";
        let err = RunConfig::parse(text, "t.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 3") && err.contains("size"), "{err}");
        let err = RunConfig::parse(GOOD, "t.toml", &["agent.gama=1".into()]).unwrap_err();
        assert!(err.to_string().contains("gama"), "{err}");
    }

    #[test]
    fn semantic_errors_name_the_key() {
        let cases = [
            ("[env]\nname = \"doorkey\"\nsize = 5\nkeys = 3\n", "keys"),
            (
                "[env]\nname = \"doorkey\"\ntask = \"DeliverCoffee\"\n",
                "task",
            ),
            ("[env]\nname = \"officeworld\"\ntask = \"Coffee\"\n", "task"),
            ("[env]\nname = \"grid\"\n", "name"),
            ("[env]\nname = \"doorkey\"\n[agent]\ngamma = 2.0\n", "gamma"),
            (
                "[env]\nname = \"doorkey\"\n[budget]\nepisodes = 5\ntotal_timesteps = 5\n",
                "budget",
            ),
        ];
        for (text, key) in cases {
            let err = format!("{:#}", RunConfig::parse(text, "t.toml", &[]).unwrap_err());
            assert!(err.contains(key), "{text}: {err}");
        }
    }
}

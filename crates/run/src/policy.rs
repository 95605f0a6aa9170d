//! A trained network and the configuration it was trained with, read from a run folder (its
//! `config.toml` and `model.bin`) or a checkpoint folder inside one (its `online.bin`): the one
//! loader behind `srdqn eval`, `srdqn explain` and Python's `srdqn.load`, and the evaluation of
//! such a network on the environment it was trained on, built by [`crate::build()`] with every
//! wrapper its configuration asks for (stacked views, the object memory, a reward machine's
//! state).

use std::path::{Path, PathBuf};

use srdqn_advisor::FeatureMap;
use srdqn_dqn::{EvalEpisode, evaluation_episode, net_config};
use srdqn_env::EnvSpec;
use srdqn_nn::QNetwork;

use crate::RunError;
use crate::assemble::{AdvisorUse, Built, RunEnv, WithRun, build};
use crate::config::RunConfig;
use crate::folder::{CONFIG_FILE, MODEL_FILE};

/// The network file of a checkpoint folder (the network with the optimizer's state).
const CHECKPOINT_MODEL_FILE: &str = "online.bin";

/// A trained network with its run's configuration.
#[derive(Clone, Debug)]
pub struct TrainedPolicy {
    /// The configuration it was trained with (its rule paths absolute, as recorded).
    pub config: RunConfig,
    /// The `config.toml` read.
    pub config_path: PathBuf,
    /// The model file read: `model.bin`, or a checkpoint's `online.bin`.
    pub model_path: PathBuf,
    /// The environment the network was trained on, as built (with any wrapper's entries).
    pub spec: EnvSpec,
    network: QNetwork,
}

/// Episodes of a trained network.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalReport {
    /// Each episode, in order.
    pub episodes: Vec<EvalEpisode>,
}

impl EvalReport {
    /// The mean return (0 for no episodes).
    pub fn mean_return(&self) -> f64 {
        let n = self.episodes.len().max(1) as f64;
        self.episodes.iter().map(|e| e.ret).sum::<f64>() / n
    }
}

/// Which episodes to play: `first..first + episodes` of the run's evaluation layouts
/// (`eval_seed(seed, k)`; the run's own evaluations play `0..n_eval_episodes`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalOptions {
    /// The first layout index k.
    pub first: u64,
    /// How many episodes.
    pub episodes: u64,
    /// The probability of a random action (0: greedy).
    pub epsilon: f64,
    /// The seed of the layouts (`None`: the run's own).
    pub seed: Option<u64>,
}

impl TrainedPolicy {
    /// Reads the run folder `dir`, or the checkpoint folder `dir` inside a run folder.
    pub fn load(dir: &Path) -> Result<TrainedPolicy, RunError> {
        let (config_path, model_path) = [
            (dir.join(CONFIG_FILE), dir.join(MODEL_FILE)),
            (
                dir.join("..").join(CONFIG_FILE),
                dir.join(CHECKPOINT_MODEL_FILE),
            ),
        ]
        .into_iter()
        .find(|(c, m)| c.is_file() && m.is_file())
        .ok_or_else(|| RunError::NoModel {
            dir: dir.to_path_buf(),
        })?;
        Self::load_model(&config_path, &model_path)
    }

    /// The network in `model_path` (a run's `model.bin`, `best_model.bin`, a snapshot, or a
    /// checkpoint's `online.bin`) of the run whose configuration is `config_path`.
    pub fn load_model(config_path: &Path, model_path: &Path) -> Result<TrainedPolicy, RunError> {
        let (config_path, model_path) = (config_path.to_path_buf(), model_path.to_path_buf());
        let config = RunConfig::load_recorded(&config_path)?;
        let spec = build(&config, AdvisorUse::Never, SpecOf)?;
        let bytes = std::fs::read(&model_path).map_err(|source| RunError::Io {
            path: model_path.clone(),
            action: "cannot read",
            source,
        })?;
        let mut network = QNetwork::zeroed(&net_config(&config.agent, &spec)?)
            .map_err(|e| RunError::config(format!("{}: {e}", config_path.display())))?;
        // A checkpoint's online.bin also holds the optimizer's state: read it and drop it.
        let mut adam = srdqn_nn::Adam::new(network.num_params(), srdqn_nn::AdamConfig::default());
        let optimizer = model_path
            .ends_with(CHECKPOINT_MODEL_FILE)
            .then_some(&mut adam);
        srdqn_nn::decode_into(&bytes, &mut network, optimizer).map_err(|e| {
            RunError::Checkpoint {
                path: model_path.clone(),
                message: format!("not a model of this run's network ({e})"),
            }
        })?;
        Ok(TrainedPolicy {
            config,
            config_path,
            model_path,
            spec,
            network,
        })
    }

    /// The network (a copy, to act with).
    pub fn network(&self) -> QNetwork {
        self.network.clone()
    }

    /// The network, to read (its parameters, its configuration).
    pub fn network_ref(&self) -> &QNetwork {
        &self.network
    }

    /// Plays `options.episodes` episodes on the environment the network was trained on, the
    /// network alone (no advice), as the run's own evaluations do.
    pub fn evaluate(&self, options: EvalOptions) -> Result<EvalReport, RunError> {
        build(
            &self.config,
            AdvisorUse::Never,
            Play {
                policy: self,
                options,
            },
        )?
    }
}

/// The spec of the environment a configuration builds.
struct SpecOf;

impl WithRun for SpecOf {
    type Output = EnvSpec;
    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> EnvSpec {
        built.env.spec().clone()
    }
}

struct Play<'a> {
    policy: &'a TrainedPolicy,
    options: EvalOptions,
}

impl WithRun for Play<'_> {
    type Output = Result<EvalReport, RunError>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        let mut env = built.env;
        let mut online = self.policy.network();
        let mut obs = vec![0u8; env.spec().obs_len()];
        let seed = self.options.seed.unwrap_or(self.policy.config.seed);
        let first = self.options.first;
        let episodes = (first..first + self.options.episodes)
            .map(|k| {
                evaluation_episode(
                    &mut env,
                    &mut online,
                    &mut obs,
                    seed,
                    k,
                    self.options.epsilon,
                    self.policy.config.agent.gamma,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(EvalReport { episodes })
    }
}

/// An environment built from a configuration, behind a trait object: for callers outside the
/// training loop that hold one environment of whatever type the configuration builds (Python's
/// `Policy.make_env`). The training loop keeps its static dispatch through [`crate::build()`].
pub trait BuiltEnv: Send {
    /// The spaces (with any wrapper's entries).
    fn spec(&self) -> &EnvSpec;
    /// Gymnasium's `reset`: the first observation into `obs`.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]);
    /// Gymnasium's `step`: the next observation into `obs`; the environment's own reward (a
    /// reward machine's share left out, as evaluations count it), terminated, truncated.
    fn step(&mut self, action: usize, obs: &mut [u8]) -> (f64, bool, bool);
    /// The state as text, one line per grid row.
    fn render(&self) -> String;
    /// The state as a MiniGrid-style picture.
    fn picture(&self, last_action: Option<usize>) -> srdqn_render::Image;
}

impl<E: RunEnv> BuiltEnv for E {
    fn spec(&self) -> &EnvSpec {
        srdqn_env::Environment::spec(self)
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        srdqn_env::Environment::reset(self, seed, obs)
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> (f64, bool, bool) {
        let step = srdqn_env::Environment::step(self, action, obs);
        (self.split_reward(&step).0, step.terminated, step.truncated)
    }

    fn render(&self) -> String {
        crate::Render::render(self)
    }

    fn picture(&self, last_action: Option<usize>) -> srdqn_render::Image {
        crate::Render::picture(self, last_action)
    }
}

/// The environment `config` trains on, every wrapper applied, as a [`BuiltEnv`].
pub fn build_env(config: &RunConfig) -> Result<Box<dyn BuiltEnv>, RunError> {
    struct Boxed;
    impl WithRun for Boxed {
        type Output = Box<dyn BuiltEnv>;
        fn run<E: RunEnv, F: FeatureMap + Send + 'static>(
            self,
            built: Built<E, F>,
        ) -> Self::Output {
            Box::new(built.env)
        }
    }
    build(config, AdvisorUse::Never, Boxed)
}

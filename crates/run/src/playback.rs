//! A trained network played episode by episode, with what tells a weak greedy policy apart:
//! the episodes that fall into a loop (and at which stage of the task the loops close), how
//! far apart its Q-values are, and — guided — SR-DQN's exploitation (Q·(1 + ε·w)) on top.
//! `srdqn eval` is this function with a [`Watcher`] that prints steps or draws GIF frames; the
//! binary only formats.
//!
//! Episode `k` is the run's evaluation episode `k` ([`srdqn_dqn::eval_seed`] of the seed, and
//! its own generator of random actions, [`srdqn_dqn::eval_noise_seed`]), so the first
//! `n_eval_episodes` of them unguided are the run's own evaluations.

use std::collections::{BTreeMap, HashSet};
use std::ops::Range;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_advisor::{Advisor, FeatureMap, Mode};
use srdqn_dqn::{Guidance, eval_noise_seed, eval_seed};
use srdqn_nn::argmax;

use crate::RunError;
use crate::assemble::{AdvisorUse, Built, Render, RunEnv, WithRun, build};
use crate::policy::TrainedPolicy;

/// What to play.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayOptions {
    /// Evaluation layouts `k` (of `eval_seed(seed, k)`).
    pub layouts: Range<u64>,
    /// The seed of the layouts (`None`: the run's own).
    pub seed: Option<u64>,
    /// A uniformly random action with this probability (0: greedy).
    pub eval_epsilon: f64,
    /// Act as SR-DQN's exploitation does, with this ε in Q·(1 + ε·w) (the run's `[advisor]`,
    /// or the domain's default rules); `None`: the network alone.
    pub guided: Option<f64>,
    /// Give each [`Frame`] the facts of its state (through the domain's feature map, the
    /// advisor reasoning at every step): for traces.
    pub facts: bool,
}

/// One state of an episode, as a [`Watcher`] sees it.
pub struct Frame<'a> {
    /// The episode's layout number `k`.
    pub episode: u64,
    /// Steps taken in the episode so far.
    pub step: u64,
    /// The world (text, picture, status).
    pub env: &'a dyn Render,
    /// The action taken from here, or `None` at the episode's end.
    pub action: Option<usize>,
    /// The action before (where a world without headings points the agent).
    pub last_action: Option<usize>,
    /// Guided: the actions the rules advise here (empty at the end).
    pub advice: Option<Vec<usize>>,
    /// The reward of the step into this state (0 at the start).
    pub reward: f64,
    /// The episode's return so far (the environment's reward alone).
    pub ret: f64,
    /// With [`PlayOptions::facts`], the facts of the state, as ASP atoms (`key(key_red)`).
    pub facts: Option<&'a [String]>,
}

/// Sees the episodes as they are played; every method does nothing by default.
pub trait Watcher {
    /// Episode `k` starts on the layout of `layout_seed`.
    fn start(&mut self, _k: u64, _layout_seed: u64, _env: &dyn Render) -> Result<(), RunError> {
        Ok(())
    }
    /// A state of the episode, before its action (and once at the end, `action: None`).
    fn frame(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }
    /// The episode ended.
    fn end(&mut self, _k: u64, _episode: &PlayedEpisode) -> Result<(), RunError> {
        Ok(())
    }
}

/// A [`Watcher`] that watches nothing.
pub struct Unwatched;
impl Watcher for Unwatched {}

/// One played episode.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayedEpisode {
    /// Σ rₜ, the environment's reward alone.
    pub ret: f64,
    /// Steps.
    pub length: u64,
    /// Whether it met a state a second time (a deterministic policy then repeats itself to
    /// the step limit); counted only when loops are detected ([`PlayReport::looped`]).
    pub in_loop: bool,
}

/// What [`play`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayReport {
    /// The environment's name.
    pub env_name: String,
    /// Every episode, in order.
    pub episodes: Vec<PlayedEpisode>,
    /// The ε of the random actions.
    pub eval_epsilon: f64,
    /// Guided: the ε of the rescaling.
    pub guided: Option<f64>,
    /// Loops are detected only for a deterministic, unguided policy (guided, the advisor's
    /// memory is part of the state too): `None` otherwise.
    pub looped: Option<LoopReport>,
    /// Mean over the steps of max Q − min Q (the network's, before any rescaling).
    pub mean_q_spread: f64,
}

/// The episodes that fell into a loop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoopReport {
    /// Episodes that fell into a loop.
    pub episodes: u64,
    /// Of them, the ones that failed (return ≤ 0).
    pub failed: u64,
    /// Of them, those whose loop closed in a state where the rules advise an action (`None`
    /// for a run with no advisor, as RM-DQN's).
    pub where_advised: Option<u64>,
    /// Where the loops closed, by the stage of the task ([`Render::stage`]).
    pub by_stage: BTreeMap<String, u64>,
}

impl PlayReport {
    /// Mean return.
    pub fn mean_return(&self) -> f64 {
        self.episodes.iter().map(|e| e.ret).sum::<f64>() / self.episodes.len().max(1) as f64
    }
    /// Episodes with a positive return.
    pub fn successes(&self) -> u64 {
        self.episodes.iter().filter(|e| e.ret > 0.0).count() as u64
    }
    /// Mean episode length.
    pub fn mean_length(&self) -> f64 {
        self.episodes.iter().map(|e| e.length as f64).sum::<f64>()
            / self.episodes.len().max(1) as f64
    }
}

/// Plays `options.layouts` with `policy` on the environment it was trained on, telling
/// `watcher` each state.
pub fn play(
    policy: &TrainedPolicy,
    options: &PlayOptions,
    watcher: &mut dyn Watcher,
) -> Result<PlayReport, RunError> {
    // Unguided, the advisor only looks on (mode observe): the network acts alone, and the
    // loops are told apart by whether the rules had advice where they closed. RM-DQN runs
    // have no advisor.
    if options.facts && policy.config.reward_machine.is_some() {
        return Err(RunError::config(
            "the facts of an RM-DQN run's states: it has no advisor (its feature map reads the \
             observation without the machine state); trace a DQN or SR-DQN run",
        ));
    }
    let advisor = if options.guided.is_some() {
        AdvisorUse::Always(None)
    } else if policy.config.reward_machine.is_none() {
        AdvisorUse::Always(Some(Mode::Observe))
    } else {
        AdvisorUse::Never
    };
    build(
        &policy.config,
        advisor,
        Play {
            policy,
            options,
            watcher,
        },
    )?
}

struct Play<'a> {
    policy: &'a TrainedPolicy,
    options: &'a PlayOptions,
    watcher: &'a mut dyn Watcher,
}

impl WithRun for Play<'_> {
    type Output = Result<PlayReport, RunError>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        let Built {
            env, mut advisor, ..
        } = built;
        if self.options.facts
            && let Some(a) = &mut advisor
        {
            // Every state reasoned afresh, so that the advisor holds its facts.
            a.set_memo(false);
        }
        episodes(env, self.policy, self.options, &mut advisor, self.watcher)
    }
}

fn episodes<E: RunEnv, F: FeatureMap>(
    mut env: E,
    policy: &TrainedPolicy,
    options: &PlayOptions,
    guidance: &mut Option<Advisor<F>>,
    watcher: &mut dyn Watcher,
) -> Result<PlayReport, RunError> {
    let config = &policy.config;
    let mut online = policy.network();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut q = vec![0f32; env.spec().num_actions()];
    let eval_epsilon = options.eval_epsilon;
    let guided = options.guided;
    // A deterministic policy that meets a state (the world and the observation, which is all
    // the policy sees) a second time repeats itself until the time limit: a loop.
    let detect_loops = eval_epsilon == 0.0 && guided.is_none();
    let mut loops = LoopReport {
        where_advised: guidance.is_some().then_some(0),
        ..LoopReport::default()
    };
    let mut seen = HashSet::new();
    let (mut spread_sum, mut spread_n) = (0.0f64, 0u64);
    let advice = |g: &Option<Advisor<F>>| -> Option<Vec<usize>> {
        g.as_ref()
            .filter(|_| guided.is_some())
            .map(|a| a.suggested().collect())
    };
    let nan = |e: srdqn_nn::NnError| RunError::Train(srdqn_dqn::TrainError::from(e));
    let seed = options.seed.unwrap_or(config.seed);
    let mut played = Vec::with_capacity((options.layouts.end - options.layouts.start) as usize);
    let mut facts: Vec<String> = Vec::new();
    for k in options.layouts.clone() {
        env.reset(Some(eval_seed(seed, k)), &mut obs);
        guidance.on_reset(&obs);
        watcher.start(k, eval_seed(seed, k), &env)?;
        let (mut ret, mut length, mut reward) = (0.0, 0u64, 0.0);
        let mut last = None;
        // The random actions of training's ε-greedy evaluations ([eval] epsilon), episode by
        // episode: the same episodes as there.
        let mut noise = Pcg64Mcg::seed_from_u64(eval_noise_seed(seed, k));
        seen.clear();
        let mut in_loop = false;
        loop {
            let mut closes_loop = false;
            if detect_loops && !in_loop {
                let mut key = env.render();
                key.push_str(&env.status());
                in_loop = !seen.insert((key, obs.clone()));
                closes_loop = in_loop;
            }
            // Greedy on Q, rescaled by the advice when guided.
            q.copy_from_slice(online.q_values_one(&obs).map_err(nan)?);
            let (lo, hi) = q
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            spread_sum += (hi - lo) as f64;
            spread_n += 1;
            if guidance.active() {
                guidance.advise(&obs);
                if let Some(epsilon) = guided {
                    guidance.rescale_q(epsilon, &mut q);
                }
            }
            if options.facts {
                facts.clear();
                if let Some(a) = guidance.as_ref() {
                    facts.extend(a.facts().texts(a.reasoner()));
                }
            }
            if closes_loop {
                if let Some(n) = &mut loops.where_advised {
                    *n += (guidance.advised_mask() != 0) as u64;
                }
                *loops.by_stage.entry(env.stage()).or_default() += 1;
            }
            let action = if eval_epsilon > 0.0 && noise.random::<f64>() < eval_epsilon {
                noise.random_range(0..q.len())
            } else {
                argmax(&q)
            };
            watcher.frame(&Frame {
                episode: k,
                step: length,
                env: &env,
                action: Some(action),
                last_action: last,
                advice: advice(guidance),
                reward,
                ret,
                facts: options.facts.then_some(facts.as_slice()),
            })?;
            last = Some(action);
            let step = env.step(action, &mut obs);
            // The environment's reward alone, as the run's evaluations count it (a reward
            // machine's share left out).
            reward = env.split_reward(&step).0;
            ret += reward;
            length += 1;
            if step.done() {
                watcher.frame(&Frame {
                    episode: k,
                    step: length,
                    env: &env,
                    action: None,
                    last_action: last,
                    advice: advice(guidance).map(|_| Vec::new()),
                    reward,
                    ret,
                    facts: None,
                })?;
                break;
            }
        }
        let episode = PlayedEpisode {
            ret,
            length,
            in_loop,
        };
        if in_loop {
            loops.episodes += 1;
            loops.failed += (ret <= 0.0) as u64;
        }
        watcher.end(k, &episode)?;
        played.push(episode);
    }
    Ok(PlayReport {
        env_name: env.spec().name.clone(),
        episodes: played,
        eval_epsilon,
        guided,
        looped: detect_loops.then_some(loops),
        mean_q_spread: spread_sum / spread_n.max(1) as f64,
    })
}

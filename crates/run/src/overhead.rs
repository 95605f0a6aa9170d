//! The symbolic overhead of a configuration's advisor, measured inside one training run.
//!
//! The run is DQN with the advisor in `observe` mode (consulted, never acted on), so the agent
//! takes the same steps whether or not the advisor is asked. The advisor is asked in
//! alternate blocks of steps and left idle in the others, and each block is timed: DQN steps
//! and DQN + advisor steps come from the same run, side by side, a few milliseconds apart, so
//! the slow drifts of a shared machine's speed cancel out, and the cost includes what the
//! advisor does to the caches of the network's code.
//!
//! With [`OverheadOptions::keep_mode`] the config's mode is kept (SR-DQN: the advice is acted
//! on in its blocks): the figure then also holds the cost of acting on the advice, and the
//! blocks' trajectories differ (advised blocks end more episodes, for one). `srdqn overhead`
//! is this function and its formatting.

use std::time::Instant;

use srdqn_advisor::{FeatureMap, Mode};
use srdqn_dqn::{Guidance, GuidanceStats, Observer, train};

use crate::assemble::{AdvisorUse, Built, RunEnv, WithRun, build};
use crate::{RunConfig, RunError};

/// How to measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OverheadOptions {
    /// Env steps per block (a multiple of `train_freq` gives every block the same number of
    /// gradient steps).
    pub block: u64,
    /// Keep the config's advisor mode instead of `observe`.
    pub keep_mode: bool,
}

/// Measures the overhead of `config`'s advisor (see the module documentation); `say` hears
/// the advisor's notes on the rules and what is being measured.
pub fn measure_overhead(
    mut config: RunConfig,
    options: OverheadOptions,
    say: &mut dyn FnMut(&str),
) -> Result<OverheadReport, RunError> {
    if options.block == 0 {
        return Err(RunError::config("the block must hold at least one step"));
    }
    let Some(section) = config.advisor.as_mut() else {
        return Err(RunError::config(
            "no [advisor] section: there is no symbolic part to measure",
        ));
    };
    if !options.keep_mode {
        section.mode = Mode::Observe;
    } else if section.mode == Mode::None {
        return Err(RunError::config(
            "[advisor] mode = \"none\" with the mode kept: the advisor would never be asked",
        ));
    }
    let mode = section.mode;
    let mut run = config.run_spec()?;
    run.n_eval_episodes = 0;
    run.checkpoint_freq = 0;
    run.checkpoint_secs = 0.0;
    run.snapshot_freq = 0;
    // Measure from the first block boundary after learning starts: earlier blocks have no
    // gradient steps and would not be alike.
    let start = config.agent.learning_starts.div_ceil(options.block) * options.block;
    let measure = Measure {
        config: &config,
        run: &run,
        block: options.block,
        start,
        say,
    };
    let report = build(&config, AdvisorUse::Always(None), measure)??;
    let Some(report) = report else {
        return Err(RunError::config(format!(
            "too few steps: no complete pair of {}-step blocks after learning_starts ({}); \
             raise budget.total_timesteps or make the blocks shorter",
            options.block, config.agent.learning_starts
        )));
    };
    Ok(OverheadReport { mode, ..report })
}

/// The measurement, given the built run.
struct Measure<'a, 's> {
    config: &'a RunConfig,
    run: &'a srdqn_dqn::RunSpec,
    block: u64,
    start: u64,
    say: &'s mut dyn FnMut(&str),
}

impl WithRun for Measure<'_, '_> {
    type Output = Result<Option<OverheadReport>, RunError>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        for note in &built.notes {
            (self.say)(note);
        }
        let Built {
            mut env, advisor, ..
        } = built;
        let Some(advisor) = advisor else {
            return Err(RunError::config(
                "[advisor]: the run builds no advisor to measure",
            ));
        };
        let mut guidance = Alternating::new(advisor, self.block, self.start);
        let mut eval_env = env.clone();
        (self.say)(&format!(
            "measuring the symbolic overhead on {}, seed {} ...",
            env.spec().name,
            self.config.seed
        ));
        train(
            &mut env,
            &mut eval_env,
            &self.config.agent,
            self.run,
            &mut guidance,
            &mut Discard,
            None,
        )?;
        guidance.finish();
        Ok(guidance.report())
    }
}

/// An observer that keeps nothing: the measurement is the run's timing alone.
struct Discard;

impl Observer for Discard {}

/// Guidance that passes steps to `inner` in alternate blocks from `start` and times every
/// block. Blocks go in pairs, the advised one first in even pairs and second in odd ones
/// (on, off, off, on, on, off, ...), so that a steady drift of the machine's speed favours
/// neither. Before `start` every step is passed on (warming the advisor up).
struct Alternating<G> {
    inner: G,
    block: u64,
    start: u64,
    /// Steps seen (one `advise` per env step).
    step: u64,
    /// Whether the current step goes to `inner`.
    on: bool,
    block_started: Option<Instant>,
    /// Seconds of each complete block from `start`, in order.
    blocks: Vec<f64>,
    /// The advisor's own time, and the steps it was asked, since `start`.
    advisor_nanos: u64,
    advised: u64,
}

impl<G: Guidance> Alternating<G> {
    fn new(inner: G, block: u64, start: u64) -> Self {
        Alternating {
            inner,
            block,
            start,
            step: 0,
            on: true,
            block_started: None,
            blocks: Vec::new(),
            advisor_nanos: 0,
            advised: 0,
        }
    }

    /// Whether block `b` (counted from `start`) is advised.
    fn advised_block(b: u64) -> bool {
        b.is_multiple_of(2) == (b / 2).is_multiple_of(2)
    }

    /// After the run: closes the last block if it is complete, and collects the advisor's
    /// time of the last episode.
    fn finish(&mut self) {
        if let Some(t) = self.block_started
            && (self.step - self.start).is_multiple_of(self.block)
        {
            self.blocks.push(t.elapsed().as_secs_f64());
        }
        self.take_stats();
    }

    fn report(&self) -> Option<OverheadReport> {
        let pairs = self.blocks.len() / 2;
        if pairs == 0 {
            return None;
        }
        let per_step = |secs: f64| 1e6 * secs / self.block as f64;
        let (mut on, mut off) = (0.0, 0.0);
        let logs: Vec<f64> = self.blocks[..2 * pairs]
            .chunks_exact(2)
            .enumerate()
            .map(|(m, p)| {
                let (a, b) = if m % 2 == 0 {
                    (p[0], p[1])
                } else {
                    (p[1], p[0])
                };
                on += a;
                off += b;
                (a / b).ln()
            })
            .collect();
        let n = pairs as f64;
        let mean = logs.iter().sum::<f64>() / n;
        let var = logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        let se = (var / n).sqrt();
        Some(OverheadReport {
            mode: Mode::Observe,
            block: self.block,
            pairs,
            on_us: per_step(on / n),
            off_us: per_step(off / n),
            overhead: mean.exp() - 1.0,
            overhead_se: mean.exp() * se,
            advisor_ns: self.advisor_nanos as f64 / self.advised.max(1) as f64,
        })
    }
}

/// The figures of a measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct OverheadReport {
    /// The advisor's mode in the advised blocks.
    pub mode: Mode,
    /// Steps per block.
    pub block: u64,
    /// Pairs of blocks measured.
    pub pairs: usize,
    /// Mean time per step of the blocks with the advisor, in µs.
    pub on_us: f64,
    /// Mean time per step of the blocks without it, in µs.
    pub off_us: f64,
    /// exp(mean of ln(on / off) over the pairs) − 1.
    pub overhead: f64,
    /// Its standard error.
    pub overhead_se: f64,
    /// The advisor's own time per advised step, in ns (sampled 1 step in 64).
    pub advisor_ns: f64,
}

impl<G: Guidance> Guidance for Alternating<G> {
    fn active(&self) -> bool {
        true
    }

    fn on_reset(&mut self, obs: &[u8]) {
        // Always: the advisor's episode memory must start afresh with every episode.
        self.inner.on_reset(obs);
    }

    fn advise(&mut self, obs: &[u8]) {
        if self.step >= self.start && (self.step - self.start).is_multiple_of(self.block) {
            let now = Instant::now();
            match self.block_started {
                Some(t) => self.blocks.push((now - t).as_secs_f64()),
                // The warm-up's advice time is not part of the measurement.
                None => drop(self.inner.take_stats()),
            }
            self.block_started = Some(now);
            self.on = Self::advised_block((self.step - self.start) / self.block);
        }
        self.step += 1;
        if self.on {
            self.advised += self.block_started.is_some() as u64;
            self.inner.advise(obs);
        }
    }

    fn exploration_weights(&mut self, weights: &mut [f64]) -> bool {
        // In observe mode the advisor itself declines.
        self.on && self.inner.exploration_weights(weights)
    }

    fn rescale_q(&mut self, epsilon: f64, q: &mut [f32]) {
        if self.on {
            self.inner.rescale_q(epsilon, q);
        }
    }

    fn on_action(&mut self, action: usize, explored: bool) {
        if self.on {
            self.inner.on_action(action, explored);
        }
    }

    fn take_stats(&mut self) -> GuidanceStats {
        let stats = self.inner.take_stats();
        if self.block_started.is_some() {
            self.advisor_nanos += stats.nanos;
        }
        GuidanceStats::default()
    }
}

//! `srdqn eval`: greedy episodes of a trained network, optionally drawn step by step (as
//! text, or as an animated GIF: `--gif FILE`, pictures from `srdqn_render`), with what tells
//! a weak greedy policy apart: ε-greedy evaluation (`--eval-epsilon`), the episodes that fell
//! into a loop, and how far apart the network's Q-values are (`--json` for scripts).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_advisor::{Advisor, FeatureMap};
use srdqn_dqn::{Guidance, eval_noise_seed, eval_seed};
use srdqn_nn::argmax;
use srdqn_run::{AdvisorUse, Built, RunEnv, TrainedPolicy, WithRun, build};

/// Arguments of `srdqn eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// A run folder written by `srdqn train` (its `config.toml` and `model.bin`), or a
    /// checkpoint folder inside it.
    #[arg(long)]
    checkpoint: PathBuf,
    /// Which network of the run folder: `final` (`model.bin`, the default), `best`
    /// (`best_model.bin`, its best greedy evaluation), or a file (a snapshot,
    /// `snapshots/model_N_steps.bin`).
    #[arg(long, value_name = "final|best|FILE")]
    model: Option<PathBuf>,
    /// Number of greedy episodes: the run's evaluation layouts 0 to N − 1 (the run's own
    /// evaluations play the first `n_eval_episodes` of them).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: u64,
    /// Play evaluation layouts FROM..TO (FROM included, TO not) instead: layouts past the
    /// run's `n_eval_episodes` were never evaluated during training (held out).
    #[arg(long, value_name = "FROM..TO", value_parser = layout_range, conflicts_with = "episodes")]
    layouts: Option<std::ops::Range<u64>>,
    /// Derive the layouts from this seed instead of the run's (`eval_seed(SEED, k)`): layouts
    /// the run never saw.
    #[arg(long)]
    seed: Option<u64>,
    /// Draw every step of every episode.
    #[arg(long)]
    render: bool,
    /// Act as SR-DQN's exploitation does: Q-values rescaled by the advisor, Q·(1 + ε·w),
    /// before the argmax (the run's `[advisor]` section, or the domain's default rules).
    #[arg(long)]
    guided: bool,
    /// ε of the guided rescaling; default: the run's final exploration rate.
    #[arg(long, requires = "guided")]
    epsilon: Option<f64>,
    /// Write the episodes as an animated GIF, MiniGrid-style: one frame per state (the first
    /// and one per step), captioned with the step, the action chosen there and, with
    /// `--guided`, the advice A_π.
    #[arg(long, value_name = "FILE")]
    gif: Option<PathBuf>,
    /// How long each GIF frame shows, in hundredths of a second.
    #[arg(long, default_value_t = 25, requires = "gif")]
    gif_delay: u16,
    /// ε-greedy evaluation: a uniformly random action with this probability (the ε = 0.05
    /// of DQN's Atari evaluations), the network's greedy one otherwise; 0 is greedy.
    /// Default: the run's `[eval] epsilon` (0 unless set).
    #[arg(long, value_parser = probability)]
    eval_epsilon: Option<f64>,
    /// Print no line per episode, only the summary.
    #[arg(long)]
    quiet: bool,
    /// Print the summary as one JSON object (episodes, mean return, success rate, loops,
    /// Q-value spread) instead of a sentence.
    #[arg(long)]
    json: bool,
}

/// `FROM..TO` with FROM < TO, for clap.
fn layout_range(text: &str) -> Result<std::ops::Range<u64>, String> {
    let parsed = text
        .split_once("..")
        .and_then(|(a, b)| Some((a.parse::<u64>().ok()?, b.parse::<u64>().ok()?)));
    match parsed {
        Some((from, to)) if from < to => Ok(from..to),
        _ => Err(format!(
            "`{text}` is not FROM..TO with FROM < TO (evaluation layout numbers, e.g. 100..200)"
        )),
    }
}

/// A probability in [0, 1], for clap.
fn probability(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err(format!("`{text}` is not a probability in [0, 1]")),
    }
}

/// Runs `srdqn eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<ExitCode> {
    if let Some(gif) = &args.gif
        && !gif
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gif"))
    {
        anyhow::bail!(
            "--gif {}: the file is an animated GIF; name it FILE.gif",
            gif.display()
        );
    }
    let policy = match args.model.as_deref() {
        None => TrainedPolicy::load(&args.checkpoint)?,
        Some(m) if m == Path::new("final") => TrainedPolicy::load(&args.checkpoint)?,
        Some(m) => {
            let file = match m == Path::new("best") {
                true => args.checkpoint.join(srdqn_run::folder::BEST_MODEL_FILE),
                false => m.to_path_buf(),
            };
            let config = args.checkpoint.join(srdqn_run::folder::CONFIG_FILE);
            TrainedPolicy::load_model(&config, &file)?
        }
    };
    // Unguided, the advisor only looks on (mode observe): the network acts alone, and the
    // loops are told apart by whether the rules had advice where they closed. RM-DQN runs
    // have no advisor.
    let advisor = if args.guided {
        AdvisorUse::Always(None)
    } else if policy.config.reward_machine.is_none() {
        AdvisorUse::Always(Some(srdqn_advisor::Mode::Observe))
    } else {
        AdvisorUse::Never
    };
    let job = Evaluate {
        policy: &policy,
        args: &args,
    };
    build(&policy.config, advisor, job)?
}

struct Evaluate<'a> {
    policy: &'a TrainedPolicy,
    args: &'a EvalArgs,
}

impl WithRun for Evaluate<'_> {
    type Output = anyhow::Result<ExitCode>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        let Built {
            env, mut advisor, ..
        } = built;
        evaluate(env, self.policy, self.args, &mut advisor)
    }
}

/// The caption of one GIF frame: the state's step and status, the action chosen there (or
/// the episode's end) and, when guided, the advice A_π of that state.
fn caption(
    env: &impl RunEnv,
    episode: u64,
    step: u64,
    action: Result<&str, f64>,
    advice: Option<Vec<&str>>,
) -> Vec<String> {
    let mut lines = vec![
        format!("episode {} step {step}", episode + 1),
        env.status(),
        match action {
            Ok(a) => format!("action: {a}"),
            Err(ret) => format!("done: return {ret:.3}"),
        },
    ];
    if let Some(advice) = advice {
        lines.push(if advice.is_empty() {
            "advice: none".into()
        } else {
            format!("advice: {{{}}}", advice.join(","))
        });
    }
    lines
}

/// The GIF of `--gif`: frames with captions, the frame size fixed by the first.
struct GifWriter {
    file: Option<srdqn_render::GifFile>,
    path: PathBuf,
    delay: u16,
}

impl GifWriter {
    fn push(&mut self, picture: &srdqn_render::Image, lines: &[String]) -> anyhow::Result<()> {
        // Font pixels of 2 where a line of 36 characters fits, else of 1.
        let scale = if picture.width() >= 36 * 12 { 2 } else { 1 };
        let framed = picture.with_caption(lines, scale);
        if self.file.is_none() {
            self.file = Some(srdqn_render::GifFile::create(
                &self.path,
                framed.width(),
                framed.height(),
                self.delay,
            )?);
        }
        if let Some(file) = &mut self.file {
            file.push(&framed)?;
        }
        Ok(())
    }
}

fn evaluate<E: RunEnv, F: FeatureMap>(
    mut env: E,
    policy: &TrainedPolicy,
    args: &EvalArgs,
    guidance: &mut Option<Advisor<F>>,
) -> anyhow::Result<ExitCode> {
    let config = &policy.config;
    let epsilon = args.epsilon.unwrap_or(config.agent.exploration_final_eps);
    let mut online = policy.network();
    let names = env.spec().action_names.clone();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut q = vec![0f32; env.spec().num_actions()];
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let (mut total, mut wins) = (0.0, 0u64);
    // A deterministic policy that meets a state (the world and the observation, which is all
    // the policy sees) a second time repeats itself until the time limit: a loop. (Guided,
    // the advisor's memory is part of the state too: no loops are counted then.)
    let eval_epsilon = args.eval_epsilon.unwrap_or(config.eval.epsilon);
    let detect_loops = eval_epsilon == 0.0 && !args.guided;
    let mut seen = std::collections::HashSet::new();
    let (mut looped, mut looped_failures, mut length_sum) = (0u64, 0u64, 0u64);
    let mut looped_advised = 0u64;
    // Where the loops close, by the stage of the task (DoorKey: what the agent carries,
    // whether that key is the door's, the door's state).
    let mut looped_by_state = std::collections::BTreeMap::<String, u64>::new();
    let (mut spread_sum, mut spread_n) = (0.0f64, 0u64);
    let mut gif = args.gif.as_ref().map(|path| GifWriter {
        file: None,
        path: path.clone(),
        delay: args.gif_delay,
    });
    // Unguided, the advisor only looks on: its advice is not shown (it did not act).
    let advice = |g: &Option<Advisor<F>>| -> Option<Vec<&str>> {
        g.as_ref()
            .filter(|_| args.guided)
            .map(|a| a.suggested().map(|s| names[s]).collect())
    };
    let seed = args.seed.unwrap_or(config.seed);
    let layouts = args.layouts.clone().unwrap_or(0..args.episodes);
    let episodes = layouts.end - layouts.start;
    for k in layouts {
        env.reset(Some(eval_seed(seed, k)), &mut obs);
        guidance.on_reset(&obs);
        if args.render {
            writeln!(
                out,
                "episode {} (seed {})\n{}",
                k + 1,
                eval_seed(seed, k),
                env.render()
            )?;
        }
        let (mut ret, mut length) = (0.0, 0u64);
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
            // Greedy on Q, rescaled by the advice when guided (NoGuidance leaves Q as it is).
            q.copy_from_slice(online.q_values_one(&obs)?);
            let (lo, hi) = q
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            spread_sum += (hi - lo) as f64;
            spread_n += 1;
            if guidance.active() {
                guidance.advise(&obs);
                guidance.rescale_q(epsilon, &mut q);
            }
            if closes_loop {
                looped_advised += (guidance.advised_mask() != 0) as u64;
                *looped_by_state.entry(env.stage()).or_default() += 1;
            }
            let action = if eval_epsilon > 0.0 && noise.random::<f64>() < eval_epsilon {
                noise.random_range(0..q.len())
            } else {
                argmax(&q)
            };
            if let Some(gif) = &mut gif {
                let lines = caption(&env, k, length, Ok(names[action]), advice(guidance));
                gif.push(&env.picture(last), &lines)?;
            }
            last = Some(action);
            let step = env.step(action, &mut obs);
            // The environment's reward alone, as the run's evaluations count it (a reward
            // machine's share left out).
            ret += env.split_reward(&step).0;
            length += 1;
            if args.render {
                writeln!(
                    out,
                    "step {length}: {}  reward {:.4}\n{}",
                    names[action],
                    step.reward,
                    env.render()
                )?;
            }
            if step.done() {
                if let Some(gif) = &mut gif {
                    let lines =
                        caption(&env, k, length, Err(ret), advice(guidance).map(|_| vec![]));
                    gif.push(&env.picture(last), &lines)?;
                }
                break;
            }
        }
        if !args.quiet {
            let note = if in_loop { " (in a loop)" } else { "" };
            writeln!(
                out,
                "episode {}: return {ret:.4}, {length} steps{note}",
                k + 1
            )?;
        }
        total += ret;
        wins += (ret > 0.0) as u64;
        looped += in_loop as u64;
        looped_failures += (in_loop && ret <= 0.0) as u64;
        length_sum += length;
    }
    if let Some(GifWriter {
        file: Some(file),
        path,
        ..
    }) = gif
    {
        let frames = file.finish()?;
        writeln!(out, "wrote {} ({frames} frames)", path.display())?;
    }
    let n = episodes.max(1) as f64;
    let mean_spread = spread_sum / spread_n.max(1) as f64;
    if args.json {
        let summary = serde_json::json!({
            "episodes": episodes,
            "eval_epsilon": eval_epsilon,
            "guided": args.guided,
            "mean_return": total / n,
            "success_rate": wins as f64 / n,
            "mean_length": length_sum as f64 / n,
            "looped": if detect_loops { Some(looped) } else { None },
            "looped_failures": if detect_loops { Some(looped_failures) } else { None },
            "looped_where_advised": if detect_loops && guidance.is_some() {
                Some(looped_advised)
            } else {
                None
            },
            "looped_by_state": if detect_loops { Some(&looped_by_state) } else { None },
            "mean_q_spread": mean_spread,
        });
        writeln!(out, "{summary}")?;
        return Ok(ExitCode::SUCCESS);
    }
    let policy = if eval_epsilon > 0.0 {
        format!("epsilon-greedy ({eval_epsilon})")
    } else {
        "greedy".to_string()
    };
    writeln!(
        out,
        "mean return {:.4}, success {}/{} over {} {policy} episodes of {}{}",
        total / n,
        wins,
        episodes,
        episodes,
        env.spec().name,
        if args.guided {
            format!(" (guided: Q rescaled with epsilon {epsilon})")
        } else {
            String::new()
        }
    )?;
    if detect_loops {
        // Only a run trained with advice is asked whether its rules would have helped there.
        let advised = if guidance.is_some() && config.guided() {
            format!(", {looped_advised} of them in a state where the run's rules suggest an action")
        } else {
            String::new()
        };
        writeln!(
            out,
            "{looped} of {episodes} episodes fell into a loop ({looped_failures} of them failed{advised}); \
             max Q - min Q is {mean_spread:.4} on average"
        )?;
        if !looped_by_state.is_empty() {
            let mut states: Vec<_> = looped_by_state.iter().collect();
            states.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
            let listed: Vec<String> = states.iter().map(|(s, n)| format!("{n} {s}")).collect();
            writeln!(out, "loops closed where: {}", listed.join("; "))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

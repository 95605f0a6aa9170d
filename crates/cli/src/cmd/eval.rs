//! `srdqn eval`: greedy episodes of a trained network, optionally drawn step by step (as
//! text, or as an animated GIF: `--gif FILE`, pictures from `srdqn_render`), with what tells
//! a weak greedy policy apart: ε-greedy evaluation (`--eval-epsilon`), the episodes that fell
//! into a loop, and how far apart the network's Q-values are (`--json` for scripts).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use srdqn_run::playback::{Frame, PlayOptions, PlayReport, PlayedEpisode, Watcher, play};
use srdqn_run::{Render, RunError, TrainedPolicy};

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
    /// Write a trace of every step as JSON Lines (what `srdqn induce` learns from): the
    /// state's facts through the domain's feature map, the action taken, its reward and the
    /// episode's return.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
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
    let config = &policy.config;
    let options = PlayOptions {
        layouts: args.layouts.clone().unwrap_or(0..args.episodes),
        seed: args.seed,
        eval_epsilon: args.eval_epsilon.unwrap_or(config.eval.epsilon),
        guided: args
            .guided
            .then(|| args.epsilon.unwrap_or(config.agent.exploration_final_eps)),
        facts: args.trace.is_some(),
    };
    let stdout = std::io::stdout();
    let mut console = Console {
        out: stdout.lock(),
        args: &args,
        names: policy.spec.action_names.clone(),
        gif: args.gif.as_ref().map(|path| GifWriter {
            file: None,
            path: path.clone(),
            delay: args.gif_delay,
        }),
        trace: args.trace.as_ref().map(|_| Trace::default()),
    };
    let report = play(&policy, &options, &mut console)?;
    let mut out = console.out;
    if let Some(GifWriter {
        file: Some(file),
        path,
        ..
    }) = console.gif
    {
        let frames = file.finish()?;
        writeln!(out, "wrote {} ({frames} frames)", path.display())?;
    }
    if let (Some(trace), Some(path)) = (console.trace, &args.trace) {
        srdqn_run::folder::write_atomic(path, trace.text.as_bytes())?;
        writeln!(out, "wrote {} ({} steps)", path.display(), trace.steps)?;
    }
    summarise(&mut out, &report, &args, config.guided())?;
    Ok(ExitCode::SUCCESS)
}

/// What `srdqn eval` shows while the episodes play: each step drawn (`--render`), GIF frames
/// (`--gif`), a line per episode.
struct Console<'a, W: Write> {
    out: W,
    args: &'a EvalArgs,
    names: Vec<&'static str>,
    gif: Option<GifWriter>,
    trace: Option<Trace>,
}

/// The trace of `--trace`: the lines of the episode being played (its return is known at its
/// end), then the text of those before.
#[derive(Default)]
struct Trace {
    /// (step, facts, action) of the episode so far, and the reward of each step once known.
    pending: Vec<(u64, Vec<String>, &'static str, f64)>,
    text: String,
    steps: u64,
}

/// Turns an I/O error of the console into the library's error type.
fn console_error(e: impl std::fmt::Display) -> RunError {
    RunError::Output(format!("{e:#}"))
}

impl<W: Write> Watcher for Console<'_, W> {
    fn start(&mut self, k: u64, layout_seed: u64, env: &dyn Render) -> Result<(), RunError> {
        if self.args.render {
            writeln!(
                self.out,
                "episode {} (seed {layout_seed})\n{}",
                k + 1,
                env.render()
            )
            .map_err(console_error)?;
        }
        Ok(())
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), RunError> {
        if let Some(trace) = &mut self.trace {
            // This frame's reward is the previous step's.
            if let Some(last) = trace.pending.last_mut()
                && frame.step > 0
            {
                last.3 = frame.reward;
            }
            if let (Some(a), Some(facts)) = (frame.action, frame.facts) {
                trace
                    .pending
                    .push((frame.step, facts.to_vec(), self.names[a], 0.0));
            }
        }
        if self.args.render && frame.step > 0 {
            writeln!(
                self.out,
                "step {}: {}  reward {:.4}\n{}",
                frame.step,
                frame.last_action.map_or("", |a| self.names[a]),
                frame.reward,
                frame.env.render()
            )
            .map_err(console_error)?;
        }
        if let Some(gif) = &mut self.gif {
            let action = frame.action.map(|a| self.names[a]).ok_or(frame.ret);
            let advice = frame
                .advice
                .as_ref()
                .map(|a| a.iter().map(|&i| self.names[i]).collect());
            let lines = caption(frame.env, frame.episode, frame.step, action, advice);
            gif.push(&frame.env.picture(frame.last_action), &lines)
                .map_err(console_error)?;
        }
        Ok(())
    }

    fn end(&mut self, k: u64, episode: &PlayedEpisode) -> Result<(), RunError> {
        if let Some(trace) = &mut self.trace {
            for (step, facts, action, reward) in trace.pending.drain(..) {
                let line = serde_json::json!({
                    "episode": k,
                    "step": step,
                    "facts": facts,
                    "action": action,
                    "reward": reward,
                    "return": episode.ret,
                });
                trace.text.push_str(&line.to_string());
                trace.text.push('\n');
                trace.steps += 1;
            }
        }
        if !self.args.quiet {
            let note = if episode.in_loop { " (in a loop)" } else { "" };
            writeln!(
                self.out,
                "episode {}: return {:.4}, {} steps{note}",
                k + 1,
                episode.ret,
                episode.length
            )
            .map_err(console_error)?;
        }
        Ok(())
    }
}

/// The caption of one GIF frame: the state's step and status, the action chosen there (or
/// the episode's end) and, when guided, the advice A_π of that state.
fn caption(
    env: &dyn Render,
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

/// The closing lines: a sentence, or `--json`'s object. `trained_guided`: the run itself was
/// SR-DQN (only then is it said whether its rules would have helped where loops closed).
fn summarise(
    out: &mut impl Write,
    report: &PlayReport,
    args: &EvalArgs,
    trained_guided: bool,
) -> anyhow::Result<()> {
    let episodes = report.episodes.len();
    let looped = report.looped.as_ref();
    if args.json {
        let summary = serde_json::json!({
            "episodes": episodes,
            "eval_epsilon": report.eval_epsilon,
            "guided": report.guided.is_some(),
            "mean_return": report.mean_return(),
            "success_rate": report.successes() as f64 / episodes.max(1) as f64,
            "mean_length": report.mean_length(),
            "looped": looped.map(|l| l.episodes),
            "looped_failures": looped.map(|l| l.failed),
            "looped_where_advised": looped.and_then(|l| l.where_advised),
            "looped_by_state": looped.map(|l| &l.by_stage),
            "mean_q_spread": report.mean_q_spread,
        });
        writeln!(out, "{summary}")?;
        return Ok(());
    }
    let policy = if report.eval_epsilon > 0.0 {
        format!("epsilon-greedy ({})", report.eval_epsilon)
    } else {
        "greedy".to_string()
    };
    writeln!(
        out,
        "mean return {:.4}, success {}/{} over {} {policy} episodes of {}{}",
        report.mean_return(),
        report.successes(),
        episodes,
        episodes,
        report.env_name,
        match report.guided {
            Some(epsilon) => format!(" (guided: Q rescaled with epsilon {epsilon})"),
            None => String::new(),
        }
    )?;
    if let Some(loops) = looped {
        // Only a run trained with advice is asked whether its rules would have helped there.
        let advised = match loops.where_advised {
            Some(n) if trained_guided => {
                format!(", {n} of them in a state where the run's rules suggest an action")
            }
            _ => String::new(),
        };
        writeln!(
            out,
            "{} of {episodes} episodes fell into a loop ({} of them failed{advised}); \
             max Q - min Q is {:.4} on average",
            loops.episodes, loops.failed, report.mean_q_spread
        )?;
        if !loops.by_stage.is_empty() {
            let mut states: Vec<_> = loops.by_stage.iter().collect();
            states.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
            let listed: Vec<String> = states.iter().map(|(s, n)| format!("{n} {s}")).collect();
            writeln!(out, "loops closed where: {}", listed.join("; "))?;
        }
    }
    Ok(())
}

//! `srdqn eval`: greedy episodes of a trained network, optionally drawn step by step (as
//! text, or as an animated GIF: `--gif FILE`, pictures from `srdqn_render`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;
use srdqn_advisor::{Advisor, FeatureMap};
use srdqn_dqn::{Guidance, eval_seed, net_config};
use srdqn_nn::{QNetwork, argmax};
use srdqn_run::{AdvisorUse, Built, RunConfig, RunEnv, WithRun, build};

/// Arguments of `srdqn eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// A run folder written by `srdqn train` (its `config.toml` and `model.bin`), or a
    /// checkpoint folder inside it.
    #[arg(long)]
    checkpoint: PathBuf,
    /// Number of greedy episodes.
    #[arg(long, default_value_t = 10)]
    episodes: u64,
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
}

/// Runs `srdqn eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<ExitCode> {
    let (config_path, model) = locate(&args.checkpoint)?;
    let config = RunConfig::load(&config_path, &[])?;
    let bytes =
        std::fs::read(&model).with_context(|| format!("cannot read {}", model.display()))?;
    let advisor = if args.guided {
        AdvisorUse::Always(None)
    } else {
        AdvisorUse::Never
    };
    let job = Evaluate {
        config: &config,
        bytes: &bytes,
        model: &model,
        args: &args,
    };
    build(&config, advisor, job)?
}

/// The config and model files of a run folder, or of a checkpoint folder inside one.
fn locate(dir: &Path) -> anyhow::Result<(PathBuf, PathBuf)> {
    for (config, model) in [
        (dir.join("config.toml"), dir.join("model.bin")),
        (dir.join("../config.toml"), dir.join("online.bin")),
    ] {
        if config.exists() && model.exists() {
            return Ok((config, model));
        }
    }
    bail!(
        "{} holds no trained model (expected config.toml and model.bin from `srdqn train`, or \
         a checkpoint folder with online.bin inside a run folder)",
        dir.display()
    )
}

struct Evaluate<'a> {
    config: &'a RunConfig,
    bytes: &'a [u8],
    model: &'a Path,
    args: &'a EvalArgs,
}

impl WithRun for Evaluate<'_> {
    type Output = anyhow::Result<ExitCode>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        let Built {
            env, mut advisor, ..
        } = built;
        evaluate(
            env,
            self.config,
            self.bytes,
            self.model,
            self.args,
            &mut advisor,
        )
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
struct Recorder {
    file: Option<srdqn_render::GifFile>,
    path: PathBuf,
    delay: u16,
}

impl Recorder {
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
    config: &RunConfig,
    bytes: &[u8],
    model: &Path,
    args: &EvalArgs,
    guidance: &mut Option<Advisor<F>>,
) -> anyhow::Result<ExitCode> {
    let epsilon = args.epsilon.unwrap_or(config.agent.exploration_final_eps);
    let net = net_config(&config.agent, env.spec())?;
    let mut online = QNetwork::zeroed(&net)?;
    // A checkpoint's online.bin also holds the optimizer's state: read it and drop it.
    let mut adam = srdqn_nn::Adam::new(online.num_params(), srdqn_nn::AdamConfig::default());
    let optimizer = model.ends_with("online.bin").then_some(&mut adam);
    srdqn_nn::decode_into(bytes, &mut online, optimizer)
        .with_context(|| format!("{}: not a model of this config's network", model.display()))?;
    let names = env.spec().action_names.clone();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut q = vec![0f32; env.spec().num_actions()];
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let (mut total, mut wins) = (0.0, 0u64);
    let mut gif = args.gif.as_ref().map(|path| Recorder {
        file: None,
        path: path.clone(),
        delay: args.gif_delay,
    });
    let advice = |g: &Option<Advisor<F>>| -> Option<Vec<&str>> {
        g.as_ref()
            .map(|a| a.suggested().map(|s| names[s]).collect())
    };
    for k in 0..args.episodes {
        env.reset(Some(eval_seed(config.seed, k)), &mut obs);
        guidance.on_reset(&obs);
        if args.render {
            writeln!(
                out,
                "episode {} (seed {})\n{}",
                k + 1,
                eval_seed(config.seed, k),
                env.render()
            )?;
        }
        let (mut ret, mut length) = (0.0, 0u64);
        let mut last = None;
        loop {
            // Greedy on Q, rescaled by the advice when guided (NoGuidance leaves Q as it is).
            q.copy_from_slice(online.q_values_one(&obs)?);
            if guidance.active() {
                guidance.advise(&obs);
                guidance.rescale_q(epsilon, &mut q);
            }
            let action = argmax(&q);
            if let Some(gif) = &mut gif {
                let lines = caption(&env, k, length, Ok(names[action]), advice(guidance));
                gif.push(&env.picture(last), &lines)?;
            }
            last = Some(action);
            let step = env.step(action, &mut obs);
            ret += step.reward;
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
        writeln!(out, "episode {}: return {ret:.4}, {length} steps", k + 1)?;
        total += ret;
        wins += (ret > 0.0) as u64;
    }
    if let Some(Recorder {
        file: Some(file),
        path,
        ..
    }) = gif
    {
        let frames = file.finish()?;
        writeln!(out, "wrote {} ({frames} frames)", path.display())?;
    }
    writeln!(
        out,
        "mean return {:.4}, success {}/{} over {} greedy episodes of {}{}",
        total / args.episodes.max(1) as f64,
        wins,
        args.episodes,
        args.episodes,
        env.spec().name,
        if args.guided {
            format!(" (guided: Q rescaled with epsilon {epsilon})")
        } else {
            String::new()
        }
    )?;
    Ok(ExitCode::SUCCESS)
}

//! `srdqn induce`: rules learned from traces (`srdqn-induce`), written as a rule file with the
//! figures of each rule, and the policy's precision and recall per action on held-out steps.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use srdqn_induce::trace::{self, examples, split, with_noise};
use srdqn_induce::{Bias, evaluate, learn};

/// Arguments of `srdqn induce`.
#[derive(Args)]
pub struct InduceArgs {
    /// Trace files (JSON Lines, one step a line: `srdqn eval --trace`).
    #[arg(required = true)]
    traces: Vec<PathBuf>,
    /// The mode bias (TOML: heads, body predicates with types, search bounds).
    #[arg(long)]
    bias: PathBuf,
    /// Where the learned rules go.
    #[arg(long)]
    out: PathBuf,
    /// Learn from every episode, not only those whose return is at least the mean.
    #[arg(long)]
    all: bool,
    /// Hold out every K-th episode and report the policy's precision and recall on it (0:
    /// none held out).
    #[arg(long, default_value_t = 5)]
    hold_out: u64,
    /// Replace this fraction of the traces' actions by random ones first (a noise study).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// The seed of that replacement.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Traces of other instances (larger ones, say) to report precision and recall on too.
    #[arg(long)]
    test: Vec<PathBuf>,
}

/// Learns, writes the rules, prints the figures.
pub fn run(args: InduceArgs) -> anyhow::Result<ExitCode> {
    if !(0.0..=1.0).contains(&args.noise) {
        anyhow::bail!("--noise {}: a fraction in [0, 1]", args.noise);
    }
    let bias = Bias::load(&args.bias)?;
    let map_text = match &bias.action_map {
        Some(p) => Some(
            std::fs::read_to_string(p)
                .with_context(|| format!("{}: the bias's action map", p.display()))?,
        ),
        None => None,
    };
    let steps = trace::read(&args.traces)?;
    let actions = match bias.constants_of("action") {
        Some(names) => names.to_vec(),
        None => trace::action_names(&steps),
    };
    let steps = if args.noise > 0.0 {
        with_noise(&steps, &actions, args.noise, args.seed)
    } else {
        steps
    };
    let (train, held_out) = split(&steps, args.hold_out);
    let ex = examples(&train, &actions, args.all)?;
    let map_name = bias
        .action_map
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_default();
    let map = map_text.as_deref().map(|t| (map_name.as_str(), t));
    let started = Instant::now();
    let learned = learn(&ex, &bias, map)?;
    let seconds = started.elapsed().as_secs_f64();
    let header = format!(
        "Learned by srdqn induce from {} steps ({} states){} of {}; bias {}.\n\
         Precision: right predictions (the action taken) over predictions; coverage: new right \
         predictions over all steps.",
        learned.steps,
        learned.states,
        if args.all {
            ""
        } else {
            ", the episodes at or above the mean return"
        },
        args.traces
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        args.bias.display(),
    );
    let text = learned.text(&header);
    srdqn_run::folder::write_atomic(&args.out, text.as_bytes())?;
    println!(
        "{} rules from {} steps ({} states) in {seconds:.1} s, {} candidates scored -> {}",
        learned.rules.len(),
        learned.steps,
        learned.states,
        learned.candidates,
        args.out.display()
    );
    let mut sources = vec![("learned", text.as_str())];
    if let Some(m) = map {
        sources.push(m);
    }
    let report = |name: &str, steps: &[trace::Step]| -> anyhow::Result<()> {
        if steps.is_empty() {
            return Ok(());
        }
        let ex = examples(steps, &actions, true)?;
        println!("{name}: {} steps", ex.positives());
        for s in evaluate(&sources, &ex)? {
            let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
            println!(
                "  {:10} precision {}  recall {}  (suggested {}, taken {})",
                s.action,
                f(s.precision()),
                f(s.recall()),
                s.suggested,
                s.taken
            );
        }
        Ok(())
    };
    report("held-out episodes", &held_out)?;
    for t in &args.test {
        let steps = trace::read(std::slice::from_ref(t))?;
        report(&t.display().to_string(), &steps)?;
    }
    Ok(ExitCode::SUCCESS)
}

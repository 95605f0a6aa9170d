//! `srdqn overhead`: the symbolic overhead of a configuration's advisor, measured inside one
//! training run ([`srdqn_run::overhead`]); this module parses and formats.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use srdqn_run::RunConfig;
use srdqn_run::overhead::{OverheadOptions, measure_overhead};

/// Arguments of `srdqn overhead`.
#[derive(Args)]
pub struct OverheadArgs {
    /// Run configuration (TOML) with an `[advisor]` section; its mode is replaced by `observe`.
    #[arg(long)]
    config: PathBuf,
    /// Override a config key, e.g. `--set budget.total_timesteps=300000` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Override the seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Env steps per block (a multiple of `train_freq` gives every block the same number of
    /// gradient steps).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..))]
    block: u64,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
    /// Keep the config's advisor mode instead of `observe`: in its blocks the advisor also
    /// acts (SR-DQN), so the two kinds of blocks take different steps and the figure also
    /// holds the cost of acting on the advice and the effect of the different trajectories.
    #[arg(long)]
    keep_mode: bool,
}

/// Runs `srdqn overhead`.
pub fn run(args: OverheadArgs) -> anyhow::Result<ExitCode> {
    let mut config = RunConfig::load(&args.config, &args.sets)?;
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let seed = config.seed;
    let options = OverheadOptions {
        block: args.block,
        keep_mode: args.keep_mode,
    };
    let report = measure_overhead(config, options, &mut |line| eprintln!("{line}"))
        .with_context(|| args.config.display().to_string())?;
    let machine = machine();
    if args.json {
        let json = serde_json::json!({
            "config": args.config.display().to_string(),
            "mode": report.mode.name(),
            "seed": seed,
            "machine": machine,
            "block": args.block,
            "pairs": report.pairs,
            "dqn_us_per_step": report.off_us,
            "dqn_with_advisor_us_per_step": report.on_us,
            "overhead": report.overhead,
            "overhead_standard_error": report.overhead_se,
            "advisor_ns_per_step": report.advisor_ns,
            "advisor_share_of_dqn_step": report.advisor_ns / (1000.0 * report.off_us),
        });
        println!("{json}");
    } else {
        println!(
            "{} (seed {seed}): the advisor in {} mode, asked in alternate blocks of {} steps",
            args.config.display(),
            report.mode.name(),
            args.block
        );
        println!("machine: {machine}");
        println!(
            "{} pairs of blocks after learning_starts ({} steps)",
            report.pairs,
            2 * report.pairs as u64 * args.block
        );
        println!("DQN steps:            {:.3} µs per step", report.off_us);
        println!("DQN + advisor steps:  {:.3} µs per step", report.on_us);
        println!(
            "symbolic overhead:    {:+.2}% ± {:.2}% (standard error over the pairs)",
            100.0 * report.overhead,
            100.0 * report.overhead_se
        );
        println!(
            "advisor's own time:   {:.0} ns per step ({:.2}% of a DQN step; sampled 1 step in 64)",
            report.advisor_ns,
            report.advisor_ns / (10.0 * report.off_us)
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The processor and core count, for the record.
fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{cores} cores, {model}")
}

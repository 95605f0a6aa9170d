//! `srdqn`: the command line of the srdqn toolkit.
//!
//! A thin binary: each subcommand lives in its own module under `cmd/`, parses its arguments
//! with clap and calls the library crates. Errors are `anyhow` here and nowhere else; `main`
//! maps them to exit codes.

#![forbid(unsafe_code)]
// The doc comments of the argument structs are the `--help` text (clap), written for a
// terminal: `[set]` there is a TOML table and `<file>` a placeholder, not rustdoc links or tags.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod cmd;
mod signals;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Sample-efficient neurosymbolic deep reinforcement learning (SR-DQN).
#[derive(Parser)]
#[command(name = "srdqn", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Environments: replay recorded traces, draw episodes.
    #[command(subcommand)]
    Env(cmd::env::EnvCommand),
    /// Train an agent from a TOML config (default: DQN on DoorKey-5x5).
    Train(cmd::train::TrainArgs),
    /// Run greedy episodes of a trained agent.
    Eval(cmd::eval::EvalArgs),
    /// Step by step: view, facts, fired rules, advice, Q-values and the action chosen.
    Explain(cmd::explain::ExplainArgs),
    /// The symbolic overhead of a config's advisor, measured inside one training run.
    Overhead(cmd::overhead::OverheadArgs),
    /// Answer set of rule files in clingo's syntax (stratified normal programs).
    Reason(cmd::reason::ReasonArgs),
    /// Plot learning curves of run folders (PNG or SVG).
    Plot(cmd::plot::PlotArgs),
    /// Run a grid of trainings from an experiment file: all cores, resumable, shardable.
    Sweep(cmd::sweep::SweepArgs),
    /// Compare run folders: learning curve by tenth of the run, evaluations, throughput.
    Summary(cmd::summary::SummaryArgs),
    /// The paper's reproduction: every experiment file in order, then the report.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// The reproduction's report: figures, final-return tables, times, claims and verdicts.
    Report(cmd::report::ReportArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Env(c) => cmd::env::run(c),
        Command::Train(a) => cmd::train::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Explain(a) => cmd::explain::run(a),
        Command::Overhead(a) => cmd::overhead::run(a),
        Command::Reason(a) => cmd::reason::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::Sweep(a) => cmd::sweep::run(a),
        Command::Summary(a) => cmd::summary::run(a),
        Command::Reproduce(a) => cmd::reproduce::run(a),
        Command::Report(a) => cmd::report::run(a),
    };
    match result {
        Ok(code) => code,
        // A closed pipe (`srdqn ... | head`) is the reader's choice, not an error.
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        // Stopped by Ctrl-C or SIGTERM, with a checkpoint: not an input error.
        Err(err)
            if matches!(
                err.downcast_ref::<srdqn_run::RunError>(),
                Some(srdqn_run::RunError::Interrupted { .. })
            ) =>
        {
            eprintln!("{err}");
            ExitCode::from(130)
        }
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(cmd::EXIT_INPUT_ERROR)
        }
    }
}

fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

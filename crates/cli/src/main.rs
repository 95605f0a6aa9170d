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
    /// Write a trained network as safetensors for PyTorch (nn.Sequential) or SB3.
    Export(cmd::export::ExportArgs),
    /// The symbolic overhead of a config's advisor, measured inside one training run.
    Overhead(cmd::overhead::OverheadArgs),
    /// Learn a partial policy's rules from traces (a mode bias, greedy covering).
    Induce(cmd::induce::InduceArgs),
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
    quiet_on_closed_pipes();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Env(c) => cmd::env::run(c),
        Command::Train(a) => cmd::train::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Explain(a) => cmd::explain::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Overhead(a) => cmd::overhead::run(a),
        Command::Induce(a) => cmd::induce::run(a),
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
            eprintln!("{err}{}", hint(&err));
            ExitCode::from(130)
        }
        Err(err) => {
            let text = format!("{err:#}");
            // A rule file's error is already clingo's line, `FILE:LINE:COL: error: ...`.
            if is_diagnostic(&text) {
                eprintln!("{text}");
            } else {
                eprintln!("error: {text}{}", hint(&err));
            }
            ExitCode::from(cmd::EXIT_INPUT_ERROR)
        }
    }
}

/// What to do about a run's error, in the command line's terms (the library states the facts).
fn hint(err: &anyhow::Error) -> String {
    use srdqn_run::RunError as E;
    let resume = |dir: &std::path::Path| {
        format!(
            "; continue with `srdqn train --resume --out {}`",
            dir.display()
        )
    };
    match err.downcast_ref::<E>() {
        Some(E::Exists { .. }) => "; choose another --out, or pass --force to replace it".into(),
        Some(E::Complete { .. }) => {
            "; train it further with `srdqn train --resume --out DIR --total-timesteps N`".into()
        }
        Some(E::NoCheckpoint { started: true, .. }) => "; start it afresh with --force".into(),
        Some(E::Checkpoint { .. }) => "; start the run afresh with --force".into(),
        Some(E::Interrupted { dir, .. }) => resume(dir),
        Some(E::Output(message)) => match message.rsplit_once(" is kept in ") {
            Some((_, dir)) => resume(std::path::Path::new(dir)),
            None => String::new(),
        },
        _ => String::new(),
    }
}

/// Whether `text` starts as a diagnostic of `srdqn_asp` does: `FILE:LINE:COL: error: `.
fn is_diagnostic(text: &str) -> bool {
    let first = text.lines().next().unwrap_or("");
    let Some(at) = first.find(": error: ") else {
        return false;
    };
    let mut fields = first[..at].rsplitn(3, ':');
    let number =
        |f: Option<&str>| f.is_some_and(|f| !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit()));
    number(fields.next()) && number(fields.next()) && fields.next().is_some_and(|f| !f.is_empty())
}

/// A closed pipe on standard output or error (`srdqn ... | head`, `2>&1 | head`) ends the
/// process quietly, as SIGPIPE ends other tools, wherever it is met: the commands write
/// through `?` (see `main`), and a `println!` or `eprintln!` that meets one panics, which this
/// hook turns into a quiet exit. Every other panic is reported as before.
fn quiet_on_closed_pipes() {
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        // std's message: "failed printing to stdout: Broken pipe (os error 32)".
        if message.starts_with("failed printing to std")
            && message.to_lowercase().contains("broken pipe")
        {
            std::process::exit(0);
        }
        report(info);
    }));
}

fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn diagnostics_are_told_apart_by_file_line_and_column() {
        for (text, expected) in [
            ("rules/syn.lp:16:19: error: syntax error", true),
            ("/tmp/a b.lp:1:2: error: unsafe variables in:\nmore", true),
            ("<facts>:3:1: error: syntax error", true),
            ("cannot read x.toml: error: no", false),
            ("x.lp:16: error: no column", false),
            ("x.lp:a:1: error: not a line", false),
            (":1:1: error: no file", false),
            ("stopped at step 5", false),
        ] {
            assert_eq!(super::is_diagnostic(text), expected, "{text}");
        }
    }
}

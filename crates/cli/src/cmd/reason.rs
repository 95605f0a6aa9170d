//! `srdqn reason`: compute the answer set of rule files, printing it as clingo does.

use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use srdqn_asp::{Outcome, Program, Reasoner};

/// Exit code for a satisfiable program (as clingo).
const EXIT_SAT: u8 = 10;
/// Exit code for an unsatisfiable program (as clingo).
const EXIT_UNSAT: u8 = 20;

/// Arguments of `srdqn reason`.
#[derive(Args)]
pub struct ReasonArgs {
    /// Rule files, read in order as one program (as clingo reads them); `-` is standard
    /// input, which is also read when no file is given (as clingo does).
    files: Vec<PathBuf>,
    /// Files of facts added to the program (may be repeated; `-` is standard input).
    #[arg(long)]
    facts: Vec<PathBuf>,
    /// Also print to standard error each compiled rule's join plan and, after solving, every
    /// ground rule that fired with its variable bindings.
    #[arg(long)]
    explain: bool,
}

/// Prints `Answer: 1`, the shown atoms and `SATISFIABLE`, or `UNSATISFIABLE`; errors and
/// infos go to standard error as `FILE:LINE:COL: ...`.
pub fn run(args: ReasonArgs) -> anyhow::Result<ExitCode> {
    let stdin = [PathBuf::from("-")];
    let files = if args.files.is_empty() {
        &stdin[..]
    } else {
        &args.files
    };
    let paths: Vec<&PathBuf> = files.iter().chain(&args.facts).collect();
    let compiled = read(&paths).and_then(|p| Reasoner::new(&p, &[]));
    let mut reasoner = match compiled {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            eprintln!("*** ERROR: (srdqn): parsing failed");
            return Ok(ExitCode::from(super::EXIT_INPUT_ERROR));
        }
    };
    for info in reasoner.infos() {
        eprintln!("{info}");
    }
    if args.explain {
        eprint!("{}", reasoner.explain());
    }
    // Written through `?`, so a closed pipe (`srdqn reason ... | head`) is not a panic.
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let outcome = reasoner.solve();
    if args.explain && outcome == Outcome::Satisfiable {
        for f in reasoner.fired() {
            eprintln!("{}", fired_line(&f));
        }
    }
    match outcome {
        Outcome::Satisfiable => {
            writeln!(out, "Answer: 1")?;
            writeln!(out, "{}", reasoner.shown_atoms().join(" "))?;
            writeln!(out, "SATISFIABLE")?;
            Ok(ExitCode::from(EXIT_SAT))
        }
        Outcome::Unsatisfiable => {
            writeln!(out, "UNSATISFIABLE")?;
            Ok(ExitCode::from(EXIT_UNSAT))
        }
    }
}

/// The files as one program, `-` standing for standard input (named `-` in messages, as
/// clingo names it; read once: a second `-` adds nothing, as in clingo).
fn read(paths: &[&PathBuf]) -> Result<Program, srdqn_asp::Error> {
    let mut program = Program::default();
    let mut stdin_read = false;
    for path in paths {
        let name = path.display().to_string();
        let text = if path.as_os_str() == "-" {
            let mut text = String::new();
            if !std::mem::replace(&mut stdin_read, true) {
                std::io::stdin()
                    .read_to_string(&mut text)
                    .map_err(|e| cannot_read(&name, &e))?;
            }
            text
        } else {
            std::fs::read_to_string(path).map_err(|e| cannot_read(&name, &e))?
        };
        program.add_source(&name, &text)?;
    }
    Ok(program)
}

/// A file that cannot be read, as `Program::read_files` reports it.
fn cannot_read(name: &str, e: &std::io::Error) -> srdqn_asp::Error {
    srdqn_asp::Error {
        diagnostics: vec![srdqn_asp::Diagnostic {
            severity: srdqn_asp::Severity::Error,
            file: name.to_string(),
            line: 1,
            col: 1,
            message: format!("cannot read file: {e}"),
            notes: vec![],
        }],
    }
}

/// `fired: HEAD  by RULE  with X=v, Y=w` (file:line of the rule).
pub fn fired_line(f: &srdqn_asp::FiredRule) -> String {
    let with = if f.bindings.is_empty() {
        String::new()
    } else {
        let b: Vec<String> = f.bindings.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!("  with {}", b.join(", "))
    };
    format!(
        "fired: {}  by `{}` (line {}){with}",
        f.head, f.rule, f.pos.line
    )
}

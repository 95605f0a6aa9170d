//! Diagnostics (errors and infos) formatted as `FILE:LINE:COL: error: message`.

use std::fmt;

/// How serious a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The program is rejected.
    Error,
    /// Worth knowing, the program is accepted (clingo's `info:`).
    Info,
}

/// A message attached to a place in a source file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or info.
    pub severity: Severity,
    /// Name of the source file, as given when the program was read.
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub col: u32,
    /// The message, without position and severity.
    pub message: String,
    /// Further places, each `(file, line, col, text)`, printed as `note:` lines.
    pub notes: Vec<(String, u32, u32, String)>,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Info => "info",
        };
        write!(
            f,
            "{}:{}:{}: {sev}: {}",
            self.file, self.line, self.col, self.message
        )?;
        for (file, line, col, text) in &self.notes {
            write!(f, "\n{file}:{line}:{col}: note: {text}")?;
        }
        Ok(())
    }
}

/// Why a program was rejected: one or more error diagnostics.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", display_all(.diagnostics))]
pub struct Error {
    /// The errors, the one to fix first first; never empty when made by this crate.
    pub diagnostics: Vec<Diagnostic>,
}

fn display_all(ds: &[Diagnostic]) -> String {
    ds.iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

impl Error {
    /// The first error (the one to fix first); `None` only for an `Error` built by hand with
    /// no diagnostics.
    pub fn first(&self) -> Option<&Diagnostic> {
        self.diagnostics.first()
    }
}

/// Misuse of the per-query API (not a program error).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum QueryError {
    /// The predicate was not declared as a per-query input when compiling.
    #[error("predicate {0} is not a declared input predicate")]
    NotInput(String),
    /// A symbol id that this reasoner's symbol table did not hand out.
    #[error("symbol id {0} is not from this reasoner's symbol table")]
    UnknownSymbol(u32),
    /// The number of arguments does not match the predicate's arity.
    #[error("predicate {name} has arity {arity}, got {got} arguments")]
    Arity {
        /// Predicate name/arity.
        name: String,
        /// Its arity.
        arity: usize,
        /// Arguments given.
        got: usize,
    },
}

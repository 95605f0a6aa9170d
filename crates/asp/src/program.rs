//! A program read from one or more sources, as clingo reads several files as one program.

use crate::ast;
use crate::error::{Diagnostic, Error, Severity};
use crate::pos::Pos;
use std::path::Path;

/// A parsed program and the names of the files it came from.
#[derive(Clone, Debug, Default)]
pub struct Program {
    files: Vec<String>,
    ast: ast::Program,
}

impl Program {
    /// Parses sources given as `(file name, text)`, in order, as one program.
    pub fn parse(sources: &[(&str, &str)]) -> Result<Program, Error> {
        let mut p = Program::default();
        for (name, text) in sources {
            p.add_source(name, text)?;
        }
        Ok(p)
    }

    /// Parses one source.
    pub fn parse_str(name: &str, text: &str) -> Result<Program, Error> {
        Self::parse(&[(name, text)])
    }

    /// Reads and parses files, in order, as one program.
    pub fn read_files<P: AsRef<Path>>(paths: &[P]) -> Result<Program, Error> {
        let mut p = Program::default();
        for path in paths {
            let name = path.as_ref().display().to_string();
            let text = std::fs::read_to_string(path).map_err(|e| Error {
                diagnostics: vec![Diagnostic {
                    severity: Severity::Error,
                    file: name.clone(),
                    line: 1,
                    col: 1,
                    message: format!("cannot read file: {e}"),
                    notes: vec![],
                }],
            })?;
            p.add_source(&name, &text)?;
        }
        Ok(p)
    }

    /// Appends the statements of one more source.
    pub fn add_source(&mut self, name: &str, text: &str) -> Result<(), Error> {
        let file = self.files.len() as u32;
        self.files.push(name.to_string());
        let parsed = crate::parser::parse(text, file).map_err(|es| Error {
            diagnostics: es
                .into_iter()
                .map(|e| self.diag(Severity::Error, e.pos, e.message))
                .collect(),
        })?;
        self.ast.statements.extend(parsed.statements);
        Ok(())
    }

    /// The statements of all sources.
    pub fn ast(&self) -> &ast::Program {
        &self.ast
    }

    /// The name of source number `file` (as in [`Pos::file`]).
    pub fn file_name(&self, file: u32) -> &str {
        self.files.get(file as usize).map_or("<unknown>", |s| s)
    }

    /// A diagnostic at `pos`.
    pub fn diag(&self, severity: Severity, pos: Pos, message: String) -> Diagnostic {
        Diagnostic {
            severity,
            file: self.file_name(pos.file).to_string(),
            line: pos.line,
            col: pos.col,
            message,
            notes: vec![],
        }
    }

    /// A note `(file, line, col, text)` at `pos`.
    pub(crate) fn note(&self, pos: Pos, text: String) -> (String, u32, u32, String) {
        (
            self.file_name(pos.file).to_string(),
            pos.line,
            pos.col,
            text,
        )
    }
}

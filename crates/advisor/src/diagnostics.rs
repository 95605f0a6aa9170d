//! Clingo-style infos on rules that cannot act: `do(c)` for no action `c`, no `do/1` at all
//! (body atoms that nothing defines come from the reasoner itself).

use srdqn_asp::ast::{Statement, Term};
use srdqn_asp::{Diagnostic, Pos, Program, Severity};

/// Infos for `do(c)` heads whose `c` names no action of the environment, and for a program
/// without any `do/1` head (reported at the start of source `last`, the action map).
pub(crate) fn action_notes(
    program: &Program,
    spec: &srdqn_env::EnvSpec,
    last: u32,
) -> Vec<Diagnostic> {
    let mut notes = Vec::new();
    let mut any = false;
    for statement in &program.ast().statements {
        let Statement::Rule(rule) = statement else {
            continue;
        };
        let Some(head) = rule
            .head
            .as_ref()
            .filter(|h| h.name == "do" && h.args.len() == 1)
        else {
            continue;
        };
        any = true;
        let named = match &head.args[0] {
            Term::Func(c, args) if args.is_empty() => Some(c.clone()),
            Term::Int(v) => Some(v.to_string()),
            Term::Str(v) => Some(format!("{v:?}")),
            _ => None, // a variable or term: its values show only at run time
        };
        if let Some(c) = named.filter(|c| !spec.action_names.iter().any(|a| a == c)) {
            notes.push(program.diag(
                Severity::Info,
                head.pos,
                format!(
                    "do({c}) names no action of {} ({}): it is never suggested",
                    spec.name,
                    spec.action_names.join(", ")
                ),
            ));
        }
    }
    if !any {
        let pos = Pos {
            file: last,
            line: 1,
            col: 1,
        };
        notes.push(program.diag(
            Severity::Info,
            pos,
            "no rule derives do/1: the advisor never suggests an action".into(),
        ));
    }
    notes
}

/// A predicate the rules read and no rule defines: what a feature map must write for them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReadPredicate {
    /// Its name.
    pub name: String,
    /// Its arity.
    pub arity: usize,
    /// Where a rule first reads it: the source's name, line and column.
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub col: u32,
}

/// The predicates `program`'s rule bodies read (`p(..)` or `not p(..)`) that no rule head
/// defines, in the order they are first read, each with where. (`#defined` predicates count
/// as read only where a body reads them.) Comparisons and `do/1` heads play no part.
pub fn read_predicates(program: &Program) -> Vec<ReadPredicate> {
    use srdqn_asp::ast::Literal;
    let defined: std::collections::HashSet<(&str, usize)> = program
        .ast()
        .statements
        .iter()
        .filter_map(|s| match s {
            Statement::Rule(rule) => rule.head.as_ref().map(|h| (h.name.as_str(), h.args.len())),
            _ => None,
        })
        .collect();
    let mut read: Vec<ReadPredicate> = Vec::new();
    for statement in &program.ast().statements {
        let Statement::Rule(rule) = statement else {
            continue;
        };
        for literal in &rule.body {
            let (Literal::Pos(atom) | Literal::Neg(atom)) = literal else {
                continue;
            };
            let sig = (atom.name.as_str(), atom.args.len());
            if defined.contains(&sig) || read.iter().any(|r| (r.name.as_str(), r.arity) == sig) {
                continue;
            }
            read.push(ReadPredicate {
                name: atom.name.clone(),
                arity: atom.args.len(),
                file: program.file_name(atom.pos.file).to_string(),
                line: atom.pos.line,
                col: atom.pos.col,
            });
        }
    }
    read
}

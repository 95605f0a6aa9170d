//! `#const` definitions: checks them (no redefinition, no cycle) and substitutes their values
//! for the constants in every rule, as clingo does before grounding.

use crate::ast::{Atom, Literal, Program, Statement, Term};
use crate::pos::Pos;
use std::collections::HashMap;

/// A `#const` problem: message, position and notes `(pos, text)`.
pub(crate) struct ConstError {
    pub pos: Pos,
    pub message: String,
    pub notes: Vec<(Pos, String)>,
}

/// Replaces every constant defined by `#const` with its value, in place.
pub(crate) fn substitute(program: &mut Program) -> Result<(), ConstError> {
    let mut defs: HashMap<String, (Term, Pos)> = HashMap::new();
    for s in &program.statements {
        if let Statement::Const { name, value, pos } = s {
            if let Some((_, first)) = defs.get(name) {
                return Err(ConstError {
                    pos: *pos,
                    message: format!("redefinition of constant: #const {name}={value}."),
                    notes: vec![(*first, "constant also defined here".into())],
                });
            }
            if !value.is_ground() {
                return Err(ConstError {
                    pos: *pos,
                    message: format!("the value of constant {name} must be ground: {value}"),
                    notes: vec![],
                });
            }
            defs.insert(name.clone(), (value.clone(), *pos));
        }
    }
    // Resolve definitions in terms of each other, rejecting cycles.
    let mut resolved: HashMap<String, Term> = HashMap::new();
    let mut names: Vec<&String> = defs.keys().collect();
    names.sort_by_key(|n| defs[*n].1);
    for name in names {
        let mut visiting = Vec::new();
        resolve(name, &defs, &mut resolved, &mut visiting)?;
    }
    if resolved.is_empty() {
        return Ok(());
    }
    for s in &mut program.statements {
        if let Statement::Rule(r) = s {
            if let Some(h) = &mut r.head {
                subst_atom(h, &resolved);
            }
            for l in &mut r.body {
                match l {
                    Literal::Pos(a) | Literal::Neg(a) => subst_atom(a, &resolved),
                    Literal::Cmp { lhs, rhs, .. } => {
                        subst(lhs, &resolved);
                        subst(rhs, &resolved);
                    }
                }
            }
        }
    }
    Ok(())
}

fn resolve(
    name: &str,
    defs: &HashMap<String, (Term, Pos)>,
    resolved: &mut HashMap<String, Term>,
    visiting: &mut Vec<String>,
) -> Result<Term, ConstError> {
    if let Some(t) = resolved.get(name) {
        return Ok(t.clone());
    }
    let (value, pos) = &defs[name];
    if visiting.len() > 64 {
        return Err(ConstError {
            pos: *pos,
            message: format!(
                "constant definitions nested more than 64 deep: #const {name}={value}."
            ),
            notes: vec![],
        });
    }
    if visiting.iter().any(|v| v == name) {
        return Err(ConstError {
            pos: *pos,
            message: format!("cyclic constant definition: #const {name}={value}."),
            notes: visiting
                .iter()
                .map(|v| (defs[v].1, format!("cycle involves definition of {v}")))
                .collect(),
        });
    }
    visiting.push(name.to_string());
    let mut t = value.clone();
    let mut err = None;
    replace(&mut t, &mut |n| {
        if err.is_some() || !defs.contains_key(n) {
            return None;
        }
        match resolve(n, defs, resolved, visiting) {
            Ok(v) => Some(v),
            Err(e) => {
                err = Some(e);
                None
            }
        }
    });
    visiting.pop();
    if let Some(e) = err {
        return Err(e);
    }
    resolved.insert(name.to_string(), t.clone());
    Ok(t)
}

fn replace(t: &mut Term, f: &mut impl FnMut(&str) -> Option<Term>) {
    match t {
        Term::Func(n, a) if a.is_empty() => {
            if let Some(v) = f(n) {
                *t = v;
            }
        }
        Term::Func(_, a) | Term::Tuple(a) => a.iter_mut().for_each(|x| replace(x, f)),
        Term::Unary(_, x) => replace(x, f),
        Term::Binary(_, a, b) | Term::Interval(a, b) => {
            replace(a, f);
            replace(b, f);
        }
        Term::Int(_) | Term::Str(_) | Term::Var(..) | Term::Anon(_) => {}
    }
}

fn subst(t: &mut Term, defs: &HashMap<String, Term>) {
    replace(t, &mut |n| defs.get(n).cloned());
}

fn subst_atom(a: &mut Atom, defs: &HashMap<String, Term>) {
    a.args.iter_mut().for_each(|t| subst(t, defs));
}

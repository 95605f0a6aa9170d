//! Safety, as clingo checks it: every variable of a rule must be bound by a positive body
//! literal: an argument of a positive atom (not under arithmetic), or one side of `X = t`
//! whose other side is bound.

use crate::ast::{CmpOp, Literal, Rule, Term};
use crate::pos::Pos;
use std::collections::HashSet;

/// Variables a term binds when matched against a ground value: those not under arithmetic.
pub(crate) fn pattern_vars<'a>(t: &'a Term, out: &mut Vec<&'a str>) {
    match t {
        Term::Var(v, _) => out.push(v),
        Term::Func(_, a) | Term::Tuple(a) => a.iter().for_each(|x| pattern_vars(x, out)),
        _ => {}
    }
}

/// True when `t` can be matched against a value: arithmetic in it has only bound variables.
pub(crate) fn matchable(t: &Term, bound: &HashSet<&str>) -> bool {
    match t {
        Term::Var(..) | Term::Anon(_) | Term::Int(_) | Term::Str(_) => true,
        Term::Func(_, a) | Term::Tuple(a) => a.iter().all(|x| matchable(x, bound)),
        Term::Unary(..) | Term::Binary(..) | Term::Interval(..) => all_bound(t, bound),
    }
}

/// True when every named variable of `t` is bound and `t` has no anonymous variable.
pub(crate) fn all_bound(t: &Term, bound: &HashSet<&str>) -> bool {
    if has_anon(t) {
        return false;
    }
    let mut ok = true;
    t.for_each_var(&mut |v, _| ok &= bound.contains(v));
    ok
}

pub(crate) fn has_anon(t: &Term) -> bool {
    match t {
        Term::Anon(_) => true,
        Term::Var(..) | Term::Int(_) | Term::Str(_) => false,
        Term::Func(_, a) | Term::Tuple(a) => a.iter().any(has_anon),
        Term::Unary(_, x) => has_anon(x),
        Term::Binary(_, a, b) | Term::Interval(a, b) => has_anon(a) || has_anon(b),
    }
}

/// The variables a rule's positive body binds (fixpoint over `=` literals).
pub(crate) fn bound_vars(rule: &Rule) -> HashSet<&str> {
    let mut bound = HashSet::new();
    for l in &rule.body {
        if let Literal::Pos(a) = l {
            let mut vs = Vec::new();
            a.args.iter().for_each(|t| pattern_vars(t, &mut vs));
            bound.extend(vs);
        }
    }
    loop {
        let before = bound.len();
        for l in &rule.body {
            if let Literal::Cmp {
                lhs,
                op: CmpOp::Eq,
                rhs,
                ..
            } = l
            {
                for (a, b) in [(lhs, rhs), (rhs, lhs)] {
                    if all_bound(a, &bound) && matchable(b, &bound) {
                        let mut vs = Vec::new();
                        pattern_vars(b, &mut vs);
                        bound.extend(vs);
                    }
                }
            }
        }
        if bound.len() == before {
            return bound;
        }
    }
}

/// The unsafe variable occurrences of a rule (`_` for anonymous ones), in source order.
pub(crate) fn unsafe_vars(rule: &Rule) -> Vec<(String, Pos)> {
    let bound = bound_vars(rule);
    let mut bad: Vec<(String, Pos)> = Vec::new();
    let mut seen = HashSet::new();
    let mut check = |t: &Term, anon_ok: bool, bad: &mut Vec<(String, Pos)>| {
        t.for_each_var(&mut |v, p| {
            if !bound.contains(v) && seen.insert(v.to_string()) {
                bad.push((v.to_string(), p));
            }
        });
        if !anon_ok {
            anon_positions(t, bad);
        }
    };
    if let Some(h) = &rule.head {
        h.args.iter().for_each(|t| check(t, false, &mut bad));
    }
    for l in &rule.body {
        match l {
            Literal::Pos(a) | Literal::Neg(a) => {
                for t in &a.args {
                    // `_` as a plain argument (or inside a function) is fine: it matches anything.
                    check(t, matchable_anon(t), &mut bad);
                }
            }
            Literal::Cmp { lhs, op, rhs, .. } => {
                // In `pattern = value`, `_` in the pattern matches anything.
                let is_match = |pat: &Term, val: &Term| {
                    *op == CmpOp::Eq && all_bound(val, &bound) && matchable_anon(pat)
                };
                check(lhs, is_match(lhs, rhs), &mut bad);
                check(rhs, is_match(rhs, lhs), &mut bad);
            }
        }
    }
    bad.sort_by_key(|(_, p)| *p);
    bad
}

/// `_` occurs only where it can match (not under arithmetic).
fn matchable_anon(t: &Term) -> bool {
    match t {
        Term::Func(_, a) | Term::Tuple(a) => a.iter().all(matchable_anon),
        Term::Unary(..) | Term::Binary(..) | Term::Interval(..) => !has_anon(t),
        _ => true,
    }
}

fn anon_positions(t: &Term, out: &mut Vec<(String, Pos)>) {
    match t {
        Term::Anon(p) => out.push(("_".into(), *p)),
        Term::Var(..) | Term::Int(_) | Term::Str(_) => {}
        Term::Func(_, a) | Term::Tuple(a) => a.iter().for_each(|x| anon_positions(x, out)),
        Term::Unary(_, x) => anon_positions(x, out),
        Term::Binary(_, a, b) | Term::Interval(a, b) => {
            anon_positions(a, out);
            anon_positions(b, out);
        }
    }
}

//! Safety, as clingo checks it: every variable of a rule must be bound by a positive body
//! literal: an argument of a positive atom (not under arithmetic), or one side of `X = t`
//! whose other side is bound.

use crate::ast::{BinOp, CmpOp, Literal, Rule, Term, UnOp};
use crate::pos::Pos;
use std::collections::HashSet;

/// Variables a term binds when matched against a ground value: those not under arithmetic,
/// and the variable of a linear term `a*X+b` (which clingo solves for `X`).
pub(crate) fn pattern_vars<'a>(t: &'a Term, out: &mut Vec<&'a str>) {
    match t {
        Term::Var(v, _) => out.push(v),
        Term::Func(_, a) | Term::Tuple(a) => a.iter().for_each(|x| pattern_vars(x, out)),
        Term::Unary(UnOp::Neg, x) if is_compound(x) => pattern_vars(x, out),
        Term::Unary(..) | Term::Binary(..) => {
            if let Some((v, _, _)) = linear(t) {
                out.push(v);
            }
        }
        _ => {}
    }
}

/// True when `t` can be matched against a value: arithmetic in it has only bound variables
/// or is linear in one variable.
pub(crate) fn matchable(t: &Term, bound: &HashSet<&str>) -> bool {
    match t {
        Term::Var(..) | Term::Anon(_) | Term::Int(_) | Term::Str(_) => true,
        Term::Func(_, a) | Term::Tuple(a) => a.iter().all(|x| matchable(x, bound)),
        Term::Unary(UnOp::Neg, x) if is_compound(x) => matchable(x, bound),
        Term::Unary(..) | Term::Binary(..) => all_bound(t, bound) || linear(t).is_some(),
        Term::Interval(..) => all_bound(t, bound),
    }
}

/// The value of an integer expression without variables (`None` if undefined or not one).
pub(crate) fn const_int(t: &Term) -> Option<i32> {
    match t {
        Term::Int(i) => Some(*i),
        Term::Unary(UnOp::Neg, x) => const_int(x).map(i32::wrapping_neg),
        Term::Binary(BinOp::Add, a, b) => Some(const_int(a)?.wrapping_add(const_int(b)?)),
        Term::Binary(BinOp::Sub, a, b) => Some(const_int(a)?.wrapping_sub(const_int(b)?)),
        Term::Binary(BinOp::Mul, a, b) => Some(const_int(a)?.wrapping_mul(const_int(b)?)),
        _ => None,
    }
}

/// `t` as `a*X + b` with one occurrence of one variable `X` and integer constants (`a != 0`),
/// built with `+`, `-`, `*` and unary minus: the terms clingo solves for `X` when matching.
pub(crate) fn linear(t: &Term) -> Option<(&str, i64, i64)> {
    let (v, a, b) = linear_inner(t)?;
    (a != 0).then_some((v, a, b))
}

fn linear_inner(t: &Term) -> Option<(&str, i64, i64)> {
    match t {
        Term::Var(v, _) => Some((v, 1, 0)),
        Term::Unary(UnOp::Neg, x) => linear_inner(x).map(|(v, a, b)| (v, -a, -b)),
        Term::Binary(op @ (BinOp::Add | BinOp::Sub | BinOp::Mul), x, y) => {
            let sign = if *op == BinOp::Sub { -1 } else { 1 };
            match (const_int(x), const_int(y)) {
                (None, Some(c)) => {
                    let (v, a, b) = linear_inner(x)?;
                    let c = c as i64;
                    Some(if *op == BinOp::Mul {
                        (v, a * c, b * c)
                    } else {
                        (v, a, b + sign * c)
                    })
                }
                (Some(c), None) => {
                    let (v, a, b) = linear_inner(y)?;
                    let c = c as i64;
                    Some(if *op == BinOp::Mul {
                        (v, a * c, b * c)
                    } else {
                        (v, sign * a, c + sign * b)
                    })
                }
                _ => None,
            }
            .filter(|(_, a, b)| a.abs() <= i32::MAX as i64 && b.abs() <= i32::MAX as i64)
        }
        _ => None,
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

/// `-f(...)` or `-(...)`: a signed function term, matched like a function term.
pub(crate) fn is_compound(t: &Term) -> bool {
    matches!(t, Term::Func(_, a) if !a.is_empty()) || matches!(t, Term::Tuple(_))
}

/// `_` occurs only where it can match (not under arithmetic).
fn matchable_anon(t: &Term) -> bool {
    match t {
        Term::Func(_, a) | Term::Tuple(a) => a.iter().all(matchable_anon),
        Term::Unary(UnOp::Neg, x) if is_compound(x) => matchable_anon(x),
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

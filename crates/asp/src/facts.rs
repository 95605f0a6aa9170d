//! Facts: the ground tuples a fact stands for, with intervals (`p(1..3, a).`) expanded.

use crate::ast::{Rule, Term};
use crate::compile::err;
use crate::error::Error;
use crate::eval::eval_ground;
use crate::program::Program;
use crate::symbol::{Sym, Symbols};

/// Most atoms one fact with intervals may stand for.
const MAX_FACT_EXPANSION: usize = 1 << 22;

/// Ground values of a fact argument, expanding intervals (`1..3`) into several; `false` when
/// they would be more than [`MAX_FACT_EXPANSION`] or an interval is under arithmetic.
fn fact_values(t: &Term, planner_syms: &mut Symbols, out: &mut Vec<Sym>) -> bool {
    match t {
        Term::Unary(_, x) if contains_interval(x) => false,
        Term::Binary(_, x, y) if contains_interval(x) || contains_interval(y) => false,
        Term::Interval(lo, hi) => {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            if !fact_values(lo, planner_syms, &mut a) || !fact_values(hi, planner_syms, &mut b) {
                return false;
            }
            for &x in &a {
                for &y in &b {
                    if let (Some(x), Some(y)) = (planner_syms.as_int(x), planner_syms.as_int(y)) {
                        if (y as i64 - x as i64) + out.len() as i64 >= MAX_FACT_EXPANSION as i64 {
                            return false;
                        }
                        for v in x..=y {
                            out.push(planner_syms.int(v));
                        }
                    }
                }
            }
            true
        }
        Term::Func(_, args) | Term::Tuple(args) if contains_interval(t) => {
            let name = if let Term::Func(n, _) = t {
                n.as_str()
            } else {
                ""
            };
            let mut combos: Vec<Vec<Sym>> = vec![vec![]];
            for a in args {
                let mut vals = Vec::new();
                if !fact_values(a, planner_syms, &mut vals)
                    || combos.len().saturating_mul(vals.len()) > MAX_FACT_EXPANSION
                {
                    return false;
                }
                combos = combos
                    .into_iter()
                    .flat_map(|c| vals.iter().map(move |v| [c.clone(), vec![*v]].concat()))
                    .collect();
            }
            let id = planner_syms.name(name);
            for c in combos {
                out.push(planner_syms.function_id(id, false, &c));
            }
            true
        }
        _ => {
            let e = match ground_expr(t, planner_syms) {
                Some(e) => e,
                None => return false,
            };
            if let Some(s) = eval_ground(&e, planner_syms) {
                out.push(s);
            }
            true
        }
    }
}

pub(crate) fn contains_interval(t: &Term) -> bool {
    match t {
        Term::Interval(..) => true,
        Term::Func(_, a) | Term::Tuple(a) => a.iter().any(contains_interval),
        Term::Unary(_, x) => contains_interval(x),
        Term::Binary(_, a, b) => contains_interval(a) || contains_interval(b),
        _ => false,
    }
}

fn ground_expr(t: &Term, s: &mut Symbols) -> Option<crate::plan::Expr> {
    use crate::plan::Expr;
    Some(match t {
        Term::Int(i) => Expr::Const(s.int(*i)),
        Term::Str(x) => Expr::Const(s.string(x)),
        Term::Func(n, a) => {
            let args = a
                .iter()
                .map(|x| ground_expr(x, s))
                .collect::<Option<Vec<_>>>()?;
            Expr::Func {
                name: s.name(n),
                negative: false,
                args: args.into(),
            }
        }
        Term::Tuple(a) => {
            let args = a
                .iter()
                .map(|x| ground_expr(x, s))
                .collect::<Option<Vec<_>>>()?;
            Expr::Func {
                name: s.name(""),
                negative: false,
                args: args.into(),
            }
        }
        Term::Unary(op, x) => Expr::Un(*op, Box::new(ground_expr(x, s)?)),
        Term::Binary(op, a, b) => Expr::Bin(
            *op,
            Box::new(ground_expr(a, s)?),
            Box::new(ground_expr(b, s)?),
        ),
        Term::Var(..) | Term::Anon(_) | Term::Interval(..) => return None,
    })
}

/// The ground tuples a fact stands for (intervals expand to the cross product).
pub(crate) fn fact_tuples(
    program: &Program,
    r: &Rule,
    symbols: &mut Symbols,
) -> Result<Vec<Vec<Sym>>, Error> {
    let mut tuples: Vec<Vec<Sym>> = vec![vec![]];
    let mut buf = Vec::new();
    for t in r.head.iter().flat_map(|h| &h.args) {
        buf.clear();
        if !fact_values(t, symbols, &mut buf)
            || tuples.len().saturating_mul(buf.len()) > MAX_FACT_EXPANSION
        {
            return Err(Error {
                diagnostics: vec![err(
                    program,
                    r.pos,
                    format!(
                        "the intervals of this fact stand for more than {MAX_FACT_EXPANSION} atoms, or \
                         one is under arithmetic (outside the supported fragment): {r}"
                    ),
                )],
            });
        }
        tuples = tuples
            .into_iter()
            .flat_map(|tu| buf.iter().map(move |v| [tu.clone(), vec![*v]].concat()))
            .collect();
    }
    Ok(tuples)
}

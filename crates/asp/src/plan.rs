//! Join plans: how one rule is evaluated, as a sequence of steps over variable slots.
//!
//! A plan reads like the rule: each positive atom becomes a [`Step::Scan`] (or a membership
//! test when all its arguments are known), each comparison a filter or a binding, each negated
//! atom a test that nothing matches. Steps are ordered greedily: tests as soon as their variables
//! are bound, then the atom with most known arguments. In a recursive rule one variant exists
//! per recursive atom, that atom scanning only the recent tuples (the delta rule).

use crate::ast::{BinOp, CmpOp, Literal, Rule, Term, UnOp};
use crate::relation::Range;
use crate::safety::{all_bound, has_anon};
use crate::symbol::{Sym, Symbols};
use std::collections::{HashMap, HashSet};
use std::fmt::Write;

/// An expression evaluated from bound variables.
#[derive(Clone, Debug)]
pub(crate) enum Expr {
    Const(Sym),
    Var(u16),
    Func {
        name: u32,
        negative: bool,
        args: Box<[Expr]>,
    },
    Un(UnOp, Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
}

/// A pattern matched against one ground value.
#[derive(Clone, Debug)]
pub(crate) enum Pat {
    /// `_`: anything.
    Skip,
    /// First occurrence of a variable: bind the slot.
    Bind(u16),
    /// Must equal this bound slot.
    Same(u16),
    /// Must equal this symbol.
    Const(Sym),
    /// Must equal the value of this expression (evaluated before the scan).
    Eval(Expr),
    /// A function term with at least one non-ground argument.
    Func {
        name: u32,
        negative: bool,
        args: Box<[Pat]>,
    },
    /// `a*X + b` for an unbound `X`: an integer `v` binds `X = (v - b) / a` when exact.
    Linear { slot: u16, a: i64, b: i64 },
}

/// Where a scan's index key value comes from.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Key {
    /// A variable bound before the scan.
    Var(u16),
    /// A constant.
    Const(Sym),
    /// The `n`-th value the scan's `Eval` patterns computed.
    Eval(usize),
}

/// One step of a plan.
#[derive(Clone, Debug)]
pub(crate) enum Step {
    /// For each tuple of `pred` in `range` matching `args`, go on. With `index`, a large
    /// relation is searched through that column index (on the arguments known before the scan).
    Scan {
        index: Option<(u32, Box<[Key]>)>,
        pred: u32,
        range: Range,
        args: Box<[Pat]>,
    },
    /// Go on iff the ground tuple `args` is (or, when `negated`, is not) in `pred`.
    Test {
        pred: u32,
        args: Box<[Expr]>,
        negated: bool,
    },
    /// Go on iff no tuple of `pred` matches `args` (`not p(X, _)`).
    NoneMatch { pred: u32, args: Box<[Pat]> },
    /// Go on iff `lhs op rhs` under the order of terms.
    Filter { lhs: Expr, op: CmpOp, rhs: Expr },
    /// `pat = expr`: bind the pattern's variables from the value.
    Match { pat: Pat, expr: Expr },
}

/// A compiled rule body plus its head.
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    pub steps: Vec<Step>,
    /// Head predicate and arguments; `None` for an integrity constraint.
    pub head: Option<(u32, Box<[Expr]>)>,
    /// Some ground part of the rule is undefined (e.g. `1/0`): it never fires.
    pub dead: bool,
    /// Variable slots the plan uses.
    pub nslots: usize,
    /// The name of each slot (for [`explain`]).
    pub slot_names: Box<[Box<str>]>,
}

/// Predicate lookup for the planner.
pub(crate) trait Preds {
    fn id(&self, name: &str, arity: usize) -> u32;
}

/// Compiles rules to plans: assigns variable slots and orders the steps.
pub(crate) struct Planner<'a, P: Preds> {
    pub symbols: &'a mut Symbols,
    pub preds: &'a P,
    /// Predicates of the stratum being evaluated (recursive atoms).
    pub recursive: &'a HashSet<u32>,
    /// Column indexes the plans use: (predicate, columns), in order of creation.
    pub indexes: &'a mut Vec<(u32, Vec<usize>)>,
}

struct Ctx<'r> {
    slots: HashMap<&'r str, u16>,
    /// Slots in use (named variables and hidden ones).
    nslots: u16,
    bound: HashSet<&'r str>,
    /// Variables bound by the step being built: arithmetic over them is checked after it.
    step_vars: HashSet<&'r str>,
    /// Filters to run right after the step being built.
    post: Vec<Step>,
    dead: bool,
}

/// How many `Eval` patterns (nested ones too) `pats` hold: the values a scan computes first.
pub(crate) fn count_evals(pats: &[Pat]) -> usize {
    pats.iter()
        .map(|p| match p {
            Pat::Eval(_) => 1,
            Pat::Func { args, .. } => count_evals(args),
            _ => 0,
        })
        .sum()
}

/// Names of the slots: the variables', and `#1`, `#2`, ... for hidden ones.
fn slot_names(cx: &Ctx<'_>) -> Box<[Box<str>]> {
    let mut names: Vec<Box<str>> = (1..=cx.nslots).map(|i| format!("#{i}").into()).collect();
    for (v, &s) in &cx.slots {
        names[s as usize] = (*v).into();
    }
    names.into()
}

impl<P: Preds> Planner<'_, P> {
    /// Positions (in `rule.body`) of the positive atoms over recursive predicates.
    pub fn recursive_atoms(&self, rule: &Rule) -> Vec<usize> {
        rule.body
            .iter()
            .enumerate()
            .filter_map(|(i, l)| match l {
                Literal::Pos(a)
                    if self
                        .recursive
                        .contains(&self.preds.id(&a.name, a.args.len())) =>
                {
                    Some(i)
                }
                _ => None,
            })
            .collect()
    }

    /// The plan of `rule` in which the recursive atom at body position `delta` (if any) reads
    /// only recent tuples, recursive atoms before it only stable ones, the others everything.
    pub fn plan(&mut self, rule: &Rule, delta: Option<usize>) -> Plan {
        let mut cx = Ctx {
            slots: HashMap::new(),
            nslots: 0,
            bound: HashSet::new(),
            step_vars: HashSet::new(),
            post: Vec::new(),
            dead: false,
        };
        let rec = self.recursive_atoms(rule);
        let range_of = |i: usize| match delta {
            Some(d) if i == d => Range::Recent,
            Some(d) if i < d && rec.contains(&i) => Range::Stable,
            _ => Range::Full,
        };
        let mut pending: Vec<usize> = (0..rule.body.len()).collect();
        let mut steps = Vec::new();
        if let Some(d) = delta {
            pending.retain(|&i| i != d);
            let Literal::Pos(a) = &rule.body[d] else {
                unreachable!("delta is a positive atom")
            };
            steps.push(self.scan(&mut cx, a, Range::Recent));
            steps.append(&mut cx.post);
        }
        loop {
            // Tests and bindings whose inputs are known.
            let mut progress = true;
            while progress {
                progress = false;
                let mut k = 0;
                while k < pending.len() {
                    let i = pending[k];
                    if let Some(step) = self.ready(&mut cx, &rule.body[i]) {
                        steps.push(step);
                        steps.append(&mut cx.post);
                        pending.remove(k);
                        progress = true;
                    } else {
                        k += 1;
                    }
                }
            }
            // The positive atom with the most known arguments.
            let best = pending
                .iter()
                .enumerate()
                .filter_map(|(k, &i)| match &rule.body[i] {
                    Literal::Pos(a) => {
                        let known = a.args.iter().filter(|t| all_bound(t, &cx.bound)).count();
                        Some((known, std::cmp::Reverse(k), k, i))
                    }
                    _ => None,
                })
                .max();
            let Some((_, _, k, i)) = best else { break };
            pending.remove(k);
            let Literal::Pos(a) = &rule.body[i] else {
                unreachable!("only positive atoms are picked")
            };
            steps.push(self.scan(&mut cx, a, range_of(i)));
            steps.append(&mut cx.post);
        }
        debug_assert!(
            pending.is_empty(),
            "safety guarantees every literal gets ready"
        );
        let head = rule.head.as_ref().map(|h| {
            let args = h.args.iter().map(|t| self.expr(&mut cx, t)).collect();
            (self.preds.id(&h.name, h.args.len()), args)
        });
        Plan {
            steps,
            head,
            dead: cx.dead || !pending.is_empty(),
            nslots: cx.nslots as usize,
            slot_names: slot_names(&cx),
        }
    }

    fn slot<'r>(cx: &mut Ctx<'r>, v: &'r str) -> u16 {
        let n = cx.nslots;
        let s = *cx.slots.entry(v).or_insert(n);
        if s == n {
            cx.nslots += 1;
        }
        s
    }

    /// A fresh slot no variable names.
    fn hidden(cx: &mut Ctx<'_>) -> u16 {
        cx.nslots += 1;
        cx.nslots - 1
    }

    /// A literal that can run now without scanning a positive atom, as a step.
    fn ready<'r>(&mut self, cx: &mut Ctx<'r>, l: &'r Literal) -> Option<Step> {
        match l {
            Literal::Pos(a) => {
                let pred = self.preds.id(&a.name, a.args.len());
                if self.recursive.contains(&pred) || !a.args.iter().all(|t| all_bound(t, &cx.bound))
                {
                    return None;
                }
                let args = a.args.iter().map(|t| self.expr(cx, t)).collect();
                Some(Step::Test {
                    pred,
                    args,
                    negated: false,
                })
            }
            Literal::Neg(a) => {
                let mut named_bound = true;
                a.args
                    .iter()
                    .for_each(|t| t.for_each_var(&mut |v, _| named_bound &= cx.bound.contains(v)));
                if !named_bound {
                    return None;
                }
                let pred = self.preds.id(&a.name, a.args.len());
                if a.args.iter().any(has_anon) {
                    let args = a.args.iter().map(|t| self.pat(cx, t)).collect();
                    Some(Step::NoneMatch { pred, args })
                } else {
                    let args = a.args.iter().map(|t| self.expr(cx, t)).collect();
                    Some(Step::Test {
                        pred,
                        args,
                        negated: true,
                    })
                }
            }
            Literal::Cmp { lhs, op, rhs, .. } => {
                let (lb, rb) = (all_bound(lhs, &cx.bound), all_bound(rhs, &cx.bound));
                if lb && rb {
                    let (lhs, rhs) = (self.expr(cx, lhs), self.expr(cx, rhs));
                    return Some(Step::Filter { lhs, op: *op, rhs });
                }
                if *op != CmpOp::Eq {
                    return None;
                }
                let (known, pattern) = if lb {
                    (lhs, rhs)
                } else if rb {
                    (rhs, lhs)
                } else {
                    return None;
                };
                if !crate::safety::matchable(pattern, &cx.bound) {
                    return None;
                }
                let expr = self.expr(cx, known);
                cx.step_vars.clear();
                let pat = self.pat(cx, pattern);
                Some(Step::Match { pat, expr })
            }
        }
    }

    fn scan<'r>(&mut self, cx: &mut Ctx<'r>, a: &'r crate::ast::Atom, range: Range) -> Step {
        let pred = self.preds.id(&a.name, a.args.len());
        cx.step_vars.clear();
        let args: Box<[Pat]> = a.args.iter().map(|t| self.pat(cx, t)).collect();
        // The index key: arguments known before the scan (not variables this scan binds).
        let bound_here: HashSet<u16> = cx.step_vars.iter().map(|v| cx.slots[v]).collect();
        let (mut cols, mut key) = (Vec::new(), Vec::new());
        let mut evals = 0;
        for (i, p) in args.iter().enumerate() {
            let k = match p {
                Pat::Same(v) if !bound_here.contains(v) => Some(Key::Var(*v)),
                Pat::Const(s) => Some(Key::Const(*s)),
                Pat::Eval(_) => Some(Key::Eval(evals)),
                _ => None,
            };
            if let Some(k) = k {
                cols.push(i);
                key.push(k);
            }
            evals += count_evals(std::slice::from_ref(p));
        }
        let index = (!cols.is_empty()).then(|| {
            // Number the index among those of the same predicate.
            let same_pred = self.indexes.iter().filter(|(p, _)| *p == pred);
            let ix = match same_pred.clone().position(|(_, c)| *c == cols) {
                Some(i) => i as u32,
                None => {
                    let n = same_pred.count() as u32;
                    self.indexes.push((pred, cols));
                    n
                }
            };
            (ix, key.into())
        });
        Step::Scan {
            index,
            pred,
            range,
            args,
        }
    }

    /// A pattern for `t`, binding its unbound variables.
    fn pat<'r>(&mut self, cx: &mut Ctx<'r>, t: &'r Term) -> Pat {
        match t {
            Term::Anon(_) => Pat::Skip,
            Term::Var(v, _) => {
                if cx.bound.contains(v.as_str()) {
                    Pat::Same(Self::slot(cx, v))
                } else {
                    cx.bound.insert(v.as_str());
                    cx.step_vars.insert(v.as_str());
                    Pat::Bind(Self::slot(cx, v))
                }
            }
            _ if t.is_ground() => match self.expr(cx, t) {
                Expr::Const(s) => Pat::Const(s),
                e => Pat::Eval(e),
            },
            Term::Func(name, args) if !name.is_empty() || !args.is_empty() => {
                let args = args.iter().map(|x| self.pat(cx, x)).collect();
                Pat::Func {
                    name: self.symbols.name(name),
                    negative: false,
                    args,
                }
            }
            Term::Tuple(args) => {
                let args = args.iter().map(|x| self.pat(cx, x)).collect();
                Pat::Func {
                    name: self.symbols.name(""),
                    negative: false,
                    args,
                }
            }
            Term::Unary(UnOp::Neg, inner) if crate::safety::is_compound(inner) => {
                match self.pat(cx, inner) {
                    Pat::Func {
                        name,
                        negative,
                        args,
                    } => Pat::Func {
                        name,
                        negative: !negative,
                        args,
                    },
                    // A ground inner term was folded: the signed term is ground too (handled above).
                    other => other,
                }
            }
            _ if !all_bound(t, &cx.bound) => match crate::safety::linear(t) {
                Some((v, a, b)) => {
                    cx.bound.insert(v);
                    cx.step_vars.insert(v);
                    Pat::Linear {
                        slot: Self::slot(cx, v),
                        a,
                        b,
                    }
                }
                // Unreachable after the safety check; never matches.
                None => {
                    cx.dead = true;
                    Pat::Skip
                }
            },
            _ => {
                let mut late = false;
                t.for_each_var(&mut |v, _| late |= cx.step_vars.contains(v));
                let expr = self.expr(cx, t);
                if !late {
                    return Pat::Eval(expr);
                }
                // Its variables are bound by this very step: bind the value, compare after.
                let h = Self::hidden(cx);
                cx.post.push(Step::Filter {
                    lhs: Expr::Var(h),
                    op: CmpOp::Eq,
                    rhs: expr,
                });
                Pat::Bind(h)
            }
        }
    }

    /// An expression for `t` (all its variables bound); ground parts are folded.
    fn expr<'r>(&mut self, cx: &mut Ctx<'r>, t: &'r Term) -> Expr {
        let e = match t {
            Term::Int(i) => return Expr::Const(self.symbols.int(*i)),
            Term::Str(s) => return Expr::Const(self.symbols.string(s)),
            Term::Var(v, _) => return Expr::Var(Self::slot(cx, v)),
            // Only reachable for `_` in a failed safety check; treat as never matching.
            Term::Anon(_) | Term::Interval(..) => {
                cx.dead = true;
                return Expr::Const(Sym(0));
            }
            Term::Func(name, args) => {
                let args = args.iter().map(|x| self.expr(cx, x)).collect();
                Expr::Func {
                    name: self.symbols.name(name),
                    negative: false,
                    args,
                }
            }
            Term::Tuple(args) => {
                let args = args.iter().map(|x| self.expr(cx, x)).collect();
                Expr::Func {
                    name: self.symbols.name(""),
                    negative: false,
                    args,
                }
            }
            Term::Unary(op, x) => Expr::Un(*op, Box::new(self.expr(cx, x))),
            Term::Binary(op, a, b) => {
                Expr::Bin(*op, Box::new(self.expr(cx, a)), Box::new(self.expr(cx, b)))
            }
        };
        if t.is_ground() {
            match crate::eval::eval_ground(&e, self.symbols) {
                Some(s) => Expr::Const(s),
                None => {
                    cx.dead = true;
                    e
                }
            }
        } else {
            e
        }
    }
}

/// Writes a plan in a readable form, naming predicates with `pred_name`: one line per step,
/// variables by their names in the rule (`#1`, ... for values checked after a step).
pub(crate) fn explain(
    plan: &Plan,
    symbols: &Symbols,
    pred_name: &dyn Fn(u32) -> String,
    out: &mut String,
) {
    let x = Explain {
        symbols,
        names: &plan.slot_names,
    };
    for s in &plan.steps {
        let line = match s {
            Step::Scan {
                pred, range, args, ..
            } => {
                let r = match range {
                    Range::Full => "all",
                    Range::Stable => "stable",
                    Range::Recent => "recent",
                };
                format!(
                    "for each {}{} in {r} tuples",
                    pred_name(*pred),
                    x.pats(args)
                )
            }
            Step::Test {
                pred,
                args,
                negated,
            } => {
                format!(
                    "{}{}({})",
                    if *negated { "if not " } else { "if " },
                    pred_name(*pred),
                    x.exprs(args)
                )
            }
            Step::NoneMatch { pred, args } => format!("if no {}{}", pred_name(*pred), x.pats(args)),
            Step::Filter { lhs, op, rhs } => format!("if {} {op} {}", x.expr(lhs), x.expr(rhs)),
            Step::Match { pat, expr } => format!("match {} = {}", x.pat(pat), x.expr(expr)),
        };
        let _ = writeln!(out, "    {line}");
    }
    let _ = match &plan.head {
        Some((p, args)) => writeln!(out, "    derive {}({})", pred_name(*p), x.exprs(args)),
        None => writeln!(out, "    => unsatisfiable"),
    };
}

struct Explain<'a> {
    symbols: &'a Symbols,
    names: &'a [Box<str>],
}

impl Explain<'_> {
    fn var(&self, v: u16) -> &str {
        self.names.get(v as usize).map_or("?", |n| n)
    }

    fn pats(&self, args: &[Pat]) -> String {
        format!(
            "({})",
            args.iter()
                .map(|p| self.pat(p))
                .collect::<Vec<_>>()
                .join(",")
        )
    }

    fn pat(&self, p: &Pat) -> String {
        match p {
            Pat::Skip => "_".into(),
            Pat::Bind(v) => format!("{}!", self.var(*v)),
            Pat::Same(v) => self.var(*v).into(),
            Pat::Const(s) => self.symbols.display(*s).to_string(),
            Pat::Eval(e) => self.expr(e),
            Pat::Linear { slot, a, b } => format!("{a}*{}!+{b}", self.var(*slot)),
            Pat::Func {
                name,
                negative,
                args,
            } => {
                format!(
                    "{}{}{}",
                    if *negative { "-" } else { "" },
                    self.symbols.name_str(*name),
                    self.pats(args)
                )
            }
        }
    }

    fn exprs(&self, args: &[Expr]) -> String {
        args.iter()
            .map(|a| self.expr(a))
            .collect::<Vec<_>>()
            .join(",")
    }

    fn expr(&self, e: &Expr) -> String {
        match e {
            Expr::Const(s) => self.symbols.display(*s).to_string(),
            Expr::Var(v) => self.var(*v).into(),
            Expr::Func {
                name,
                negative,
                args,
            } => {
                format!(
                    "{}{}({})",
                    if *negative { "-" } else { "" },
                    self.symbols.name_str(*name),
                    self.exprs(args)
                )
            }
            Expr::Un(UnOp::Neg, a) => format!("-({})", self.expr(a)),
            Expr::Un(UnOp::Abs, a) => format!("|{}|", self.expr(a)),
            Expr::Un(UnOp::Not, a) => format!("~({})", self.expr(a)),
            Expr::Bin(op, a, b) => format!("({}{op}{})", self.expr(a), self.expr(b)),
        }
    }
}

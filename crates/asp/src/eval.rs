//! Execution of plans: expression evaluation, joins, and the semi-naive loop of a stratum.

use crate::ast::{BinOp, CmpOp, UnOp};
use crate::plan::{Expr, Key, Pat, Plan, Step};
use crate::relation::{Relation, hash_iter};
use crate::symbol::{Sym, Symbols};
use std::cmp::Ordering;

/// Integer operation, `None` where clingo says "operation undefined".
fn int_op(op: BinOp, a: i32, b: i32) -> Option<i32> {
    Some(match op {
        BinOp::Add => a.wrapping_add(b),
        BinOp::Sub => a.wrapping_sub(b),
        BinOp::Mul => a.wrapping_mul(b),
        BinOp::Div => {
            if b == 0 {
                return None;
            }
            a.wrapping_div(b)
        }
        BinOp::Mod => {
            if b == 0 {
                return None;
            }
            a.wrapping_rem(b)
        }
        BinOp::Pow => {
            if b < 0 {
                if a == 0 {
                    return None;
                }
                // |a| > 1 gives a fraction truncated to 0; ±1 stay ±1.
                match a {
                    1 => 1,
                    -1 => {
                        if b % 2 == 0 {
                            1
                        } else {
                            -1
                        }
                    }
                    _ => 0,
                }
            } else {
                a.wrapping_pow(b as u32)
            }
        }
        BinOp::And => a & b,
        BinOp::Or => a | b,
        BinOp::Xor => a ^ b,
    })
}

/// Evaluates an expression without variables (constant folding at compile time).
pub(crate) fn eval_ground(e: &Expr, symbols: &mut Symbols) -> Option<Sym> {
    let mut stack = Vec::new();
    eval(e, &[], symbols, &mut stack)
}

/// Evaluates `e` under `vars`; `stack` is scratch space (left as found).
pub(crate) fn eval(
    e: &Expr,
    vars: &[Sym],
    symbols: &mut Symbols,
    stack: &mut Vec<Sym>,
) -> Option<Sym> {
    match e {
        Expr::Const(s) => Some(*s),
        Expr::Var(v) => Some(vars[*v as usize]),
        Expr::Func {
            name,
            negative,
            args,
        } => {
            let base = stack.len();
            for a in args.iter() {
                match eval(a, vars, symbols, stack) {
                    Some(s) => stack.push(s),
                    None => {
                        stack.truncate(base);
                        return None;
                    }
                }
            }
            let s = symbols.function_id(*name, *negative, &stack[base..]);
            stack.truncate(base);
            Some(s)
        }
        Expr::Un(op, a) => {
            let v = eval(a, vars, symbols, stack)?;
            match op {
                UnOp::Neg => symbols.negate(v),
                UnOp::Abs => {
                    let i = symbols.as_int(v)?;
                    Some(symbols.int(i.wrapping_abs()))
                }
                UnOp::Not => {
                    let i = symbols.as_int(v)?;
                    Some(symbols.int(!i))
                }
            }
        }
        Expr::Bin(op, a, b) => {
            let x = eval(a, vars, symbols, stack)?;
            let y = eval(b, vars, symbols, stack)?;
            let r = int_op(*op, symbols.as_int(x)?, symbols.as_int(y)?)?;
            Some(symbols.int(r))
        }
    }
}

/// Pushes the values of the `Eval` patterns in `pats` (depth first) onto `stack`.
fn push_evals(pats: &[Pat], vars: &[Sym], symbols: &mut Symbols, stack: &mut Vec<Sym>) -> bool {
    for p in pats {
        match p {
            Pat::Eval(e) => match eval(e, vars, symbols, stack) {
                Some(s) => stack.push(s),
                None => return false,
            },
            Pat::Func { args, .. } if !push_evals(args, vars, symbols, stack) => return false,
            _ => {}
        }
    }
    true
}

/// Matches `value` against `p`, binding slots; `evals` holds the precomputed `Eval` values,
/// consumed from `*k` on.
fn matches(
    p: &Pat,
    value: Sym,
    vars: &mut [Sym],
    symbols: &mut Symbols,
    evals: &[Sym],
    k: &mut usize,
) -> bool {
    match p {
        Pat::Skip => true,
        Pat::Bind(v) => {
            vars[*v as usize] = value;
            true
        }
        Pat::Same(v) => vars[*v as usize] == value,
        Pat::Const(s) => *s == value,
        Pat::Eval(_) => {
            let e = evals[*k];
            *k += 1;
            e == value
        }
        Pat::Linear { slot, a, b } => {
            let Some(v) = symbols.as_int(value) else {
                // `-X` also matches signed constants, functions and tuples (clingo).
                if (*a, *b) == (-1, 0)
                    && let Some(s) = symbols.negate(value)
                {
                    vars[*slot as usize] = s;
                    return true;
                }
                return false;
            };
            let d = v as i64 - b;
            if d % a != 0 {
                return false;
            }
            match i32::try_from(d / a) {
                Ok(x) => {
                    vars[*slot as usize] = symbols.int(x);
                    true
                }
                Err(_) => false,
            }
        }
        Pat::Func {
            name,
            negative,
            args,
        } => {
            if !symbols.is_func(value, *name, *negative, args.len()) {
                skip_evals(args, k);
                return false;
            }
            let mut ok = true;
            for (i, a) in args.iter().enumerate() {
                if ok {
                    let v = symbols.arg(value, i);
                    ok = matches(a, v, vars, symbols, evals, k);
                } else {
                    skip_evals(std::slice::from_ref(a), k);
                }
            }
            ok
        }
    }
}

fn skip_evals(pats: &[Pat], k: &mut usize) {
    for p in pats {
        match p {
            Pat::Eval(_) => *k += 1,
            Pat::Func { args, .. } => skip_evals(args, k),
            _ => {}
        }
    }
}

fn compare(op: CmpOp, o: Ordering) -> bool {
    match op {
        CmpOp::Eq => o == Ordering::Equal,
        CmpOp::Ne => o != Ordering::Equal,
        CmpOp::Lt => o == Ordering::Less,
        CmpOp::Le => o != Ordering::Greater,
        CmpOp::Gt => o == Ordering::Greater,
        CmpOp::Ge => o != Ordering::Less,
    }
}

/// The mutable state plans run against. `vars` and `stack` are reused scratch buffers.
pub(crate) struct Exec<'a> {
    pub rels: &'a mut [Relation],
    pub symbols: &'a mut Symbols,
    pub vars: &'a mut Vec<Sym>,
    pub stack: &'a mut Vec<Sym>,
    /// Provenance mode: instead of deriving heads, record every match as (head arguments,
    /// variable slots) — run over a solved program's relations, the ground rules that fired.
    pub fired: Option<&'a mut Vec<(Vec<Sym>, Vec<Sym>)>>,
}

impl Exec<'_> {
    /// Runs `plan`: derives its head for every match. For an integrity constraint returns
    /// `true` as soon as the body holds (the program is unsatisfiable).
    pub fn run(&mut self, plan: &Plan) -> bool {
        if plan.dead {
            return false;
        }
        self.step(plan, 0)
    }

    fn step(&mut self, plan: &Plan, i: usize) -> bool {
        let Some(step) = plan.steps.get(i) else {
            return self.head(plan);
        };
        match step {
            Step::Scan {
                index,
                pred,
                range,
                args,
            } => {
                let base = self.stack.len();
                if !push_evals(args, self.vars, self.symbols, self.stack) {
                    self.stack.truncate(base);
                    return false;
                }
                let rel = &self.rels[*pred as usize];
                let (lo, hi) = rel.range(*range);
                let stop = match index {
                    Some((ix, key)) if rel.indexed() => {
                        // Walk the bucket of the known arguments' values, newest row first.
                        let evals = &self.stack[base..];
                        let h = hash_iter(key.iter().map(|k| match *k {
                            Key::Var(v) => self.vars[v as usize],
                            Key::Const(s) => s,
                            Key::Eval(n) => evals[n],
                        }));
                        let mut cur = rel.chain_head(*ix, h);
                        let mut stop = false;
                        while cur != 0 {
                            let row = cur as usize - 1;
                            if row < lo {
                                break;
                            }
                            if row < hi && self.try_row(plan, i, *pred, row, args, base) {
                                stop = true;
                                break;
                            }
                            cur = self.rels[*pred as usize].chain_next(*ix, row);
                        }
                        stop
                    }
                    _ => (lo..hi).any(|row| self.try_row(plan, i, *pred, row, args, base)),
                };
                self.stack.truncate(base);
                stop
            }
            Step::Test {
                pred,
                args,
                negated,
            } => {
                let base = self.stack.len();
                for a in args.iter() {
                    match eval(a, self.vars, self.symbols, self.stack) {
                        Some(s) => self.stack.push(s),
                        None => {
                            self.stack.truncate(base);
                            return false;
                        }
                    }
                }
                let found = self.rels[*pred as usize].contains(&self.stack[base..]);
                self.stack.truncate(base);
                if found != *negated {
                    self.step(plan, i + 1)
                } else {
                    false
                }
            }
            Step::NoneMatch { pred, args } => {
                let base = self.stack.len();
                if !push_evals(args, self.vars, self.symbols, self.stack) {
                    self.stack.truncate(base);
                    return false;
                }
                let rel = &self.rels[*pred as usize];
                let any = (0..rel.len()).any(|row| {
                    let mut k = 0;
                    let evals = &self.stack[base..];
                    args.iter()
                        .zip(rel.row(row))
                        .all(|(p, v)| matches(p, *v, self.vars, self.symbols, evals, &mut k))
                });
                self.stack.truncate(base);
                if any { false } else { self.step(plan, i + 1) }
            }
            Step::Filter { lhs, op, rhs } => {
                let Some(a) = eval(lhs, self.vars, self.symbols, self.stack) else {
                    return false;
                };
                let Some(b) = eval(rhs, self.vars, self.symbols, self.stack) else {
                    return false;
                };
                let holds = match op {
                    CmpOp::Eq => a == b,
                    CmpOp::Ne => a != b,
                    _ => compare(*op, self.symbols.cmp(a, b)),
                };
                if holds { self.step(plan, i + 1) } else { false }
            }
            Step::Match { pat, expr } => {
                let Some(v) = eval(expr, self.vars, self.symbols, self.stack) else {
                    return false;
                };
                let base = self.stack.len();
                let pats = std::slice::from_ref(pat);
                if !push_evals(pats, self.vars, self.symbols, self.stack) {
                    self.stack.truncate(base);
                    return false;
                }
                let mut k = 0;
                let ok = matches(pat, v, self.vars, self.symbols, &self.stack[base..], &mut k);
                self.stack.truncate(base);
                if ok { self.step(plan, i + 1) } else { false }
            }
        }
    }

    /// Matches `row` of `pred` against the scan's `args` (evaluated values from `base` on the
    /// stack) and, if it matches, runs the rest of the plan. Returns whether to stop.
    fn try_row(
        &mut self,
        plan: &Plan,
        i: usize,
        pred: u32,
        row: usize,
        args: &[Pat],
        base: usize,
    ) -> bool {
        let ok = {
            let tuple = self.rels[pred as usize].row(row);
            let mut k = 0;
            let evals = &self.stack[base..];
            args.iter()
                .zip(tuple)
                .all(|(p, v)| matches(p, *v, self.vars, self.symbols, evals, &mut k))
        };
        ok && self.step(plan, i + 1)
    }

    fn head(&mut self, plan: &Plan) -> bool {
        let Some((pred, args)) = &plan.head else {
            return true;
        };
        let base = self.stack.len();
        for a in args.iter() {
            match eval(a, self.vars, self.symbols, self.stack) {
                Some(s) => self.stack.push(s),
                None => {
                    self.stack.truncate(base);
                    return false;
                }
            }
        }
        match &mut self.fired {
            Some(fired) => fired.push((
                self.stack[base..].to_vec(),
                self.vars[..plan.nslots.min(self.vars.len())].to_vec(),
            )),
            None => {
                self.rels[*pred as usize].insert(&self.stack[base..]);
            }
        }
        self.stack.truncate(base);
        false
    }
}

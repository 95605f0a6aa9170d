//! Candidate rules: a head and a conjunction of (possibly negated) body literals over typed
//! variables and constants, with their ASP text and their one-literal refinements.

use std::fmt::Write;

use crate::bias::{Bias, Mode};

/// An argument: a variable (by index) or a constant.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Term {
    /// Variable `i` of the rule (printed `X`, `Y`, `Z`, `W`, then `V4`, …).
    Var(usize),
    /// A constant.
    Const(String),
}

/// A literal: `p(args)` or `not p(args)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Literal {
    /// `false` for `not p(..)`.
    pub positive: bool,
    /// The predicate.
    pub pred: String,
    /// The arguments.
    pub args: Vec<Term>,
}

/// A rule `head :- body.`, its variables typed.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Rule {
    /// The head (positive).
    pub head: Literal,
    /// The body, in the order literals were added.
    pub body: Vec<Literal>,
    /// The type of each variable.
    pub var_types: Vec<String>,
}

/// The printed name of variable `i`.
fn var_name(i: usize) -> String {
    match i {
        0 => "X".into(),
        1 => "Y".into(),
        2 => "Z".into(),
        3 => "W".into(),
        i => format!("V{i}"),
    }
}

fn write_atom(out: &mut String, pred: &str, args: &[Term]) {
    out.push_str(pred);
    if !args.is_empty() {
        out.push('(');
        for (i, a) in args.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            match a {
                Term::Var(v) => out.push_str(&var_name(*v)),
                Term::Const(c) => out.push_str(c),
            }
        }
        out.push(')');
    }
}

impl Rule {
    /// The heads a mode gives: one per combination of constants of the constant-typed
    /// arguments, the others variables (`do(action)` gives `do(left)`, `do(right)`, …;
    /// `pickup(obj)` gives `pickup(X)`).
    pub fn heads(mode: &Mode, bias: &Bias) -> Vec<Rule> {
        let mut rules = vec![Rule {
            head: Literal {
                positive: true,
                pred: mode.pred.clone(),
                args: Vec::new(),
            },
            body: Vec::new(),
            var_types: Vec::new(),
        }];
        for ty in &mode.types {
            let mut next = Vec::new();
            for r in rules {
                match bias.constants_of(ty) {
                    Some(cs) => {
                        for c in cs {
                            let mut r = r.clone();
                            r.head.args.push(Term::Const(c.clone()));
                            next.push(r);
                        }
                    }
                    None => {
                        let mut r = r.clone();
                        r.head.args.push(Term::Var(r.var_types.len()));
                        r.var_types.push(ty.clone());
                        next.push(r);
                    }
                }
            }
            rules = next;
        }
        rules
    }

    /// Whether clingo accepts it: every variable of the head and of a negated literal occurs
    /// in a positive body literal.
    pub fn is_safe(&self) -> bool {
        let bound = |v: usize| {
            self.body
                .iter()
                .filter(|l| l.positive)
                .any(|l| l.args.contains(&Term::Var(v)))
        };
        let vars_of = |l: &Literal| {
            l.args
                .iter()
                .filter_map(|a| match a {
                    Term::Var(v) => Some(*v),
                    Term::Const(_) => None,
                })
                .collect::<Vec<_>>()
        };
        vars_of(&self.head).into_iter().all(bound)
            && self
                .body
                .iter()
                .filter(|l| !l.positive)
                .all(|l| vars_of(l).into_iter().all(bound))
    }

    /// Its ASP text, each predicate named by `name` (the learner renames the heads of each
    /// candidate of a round).
    pub fn text_with(&self, name: &dyn Fn(&str) -> String) -> String {
        let mut out = String::new();
        write_atom(&mut out, &name(&self.head.pred), &self.head.args);
        if !self.body.is_empty() {
            out.push_str(" :- ");
            for (i, l) in self.body.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                if !l.positive {
                    out.push_str("not ");
                }
                write_atom(&mut out, &name(&l.pred), &l.args);
            }
        }
        out.push('.');
        out
    }

    /// Its ASP text.
    pub fn text(&self) -> String {
        self.text_with(&|p| p.to_string())
    }

    /// The rules with one more body literal, as `bias` allows: every body predicate, its
    /// arguments each a variable of the argument's type already in the rule or a new one
    /// (while the rule has fewer than `max_vars`), or a constant of a constant-typed
    /// argument; negated only when its variables are already in the rule. Duplicate
    /// literals are left out.
    pub fn refinements(&self, bias: &Bias) -> Vec<Rule> {
        let mut out = Vec::new();
        if self.body.len() >= bias.search.max_body {
            return out;
        }
        for mode in &bias.body {
            let mut partial: Vec<(Vec<Term>, Vec<String>)> = vec![(Vec::new(), Vec::new())];
            for ty in &mode.types {
                let mut next = Vec::new();
                for (args, new_types) in &partial {
                    if let Some(cs) = bias.constants_of(ty) {
                        for c in cs {
                            let mut a = args.clone();
                            a.push(Term::Const(c.clone()));
                            next.push((a, new_types.clone()));
                        }
                        continue;
                    }
                    let known = self.var_types.len() + new_types.len();
                    for v in 0..known {
                        let t = if v < self.var_types.len() {
                            &self.var_types[v]
                        } else {
                            &new_types[v - self.var_types.len()]
                        };
                        if t == ty {
                            let mut a = args.clone();
                            a.push(Term::Var(v));
                            next.push((a, new_types.clone()));
                        }
                    }
                    if known < bias.search.max_vars {
                        let mut a = args.clone();
                        a.push(Term::Var(known));
                        let mut n = new_types.clone();
                        n.push(ty.clone());
                        next.push((a, n));
                    }
                }
                partial = next;
            }
            for (args, new_types) in partial {
                for positive in [true, false] {
                    if !positive && (!bias.search.negation || !new_types.is_empty()) {
                        continue;
                    }
                    let literal = Literal {
                        positive,
                        pred: mode.pred.clone(),
                        args: args.clone(),
                    };
                    let clash = self
                        .body
                        .iter()
                        .any(|l| l.pred == literal.pred && l.args == literal.args);
                    if clash {
                        continue;
                    }
                    let mut r = self.clone();
                    r.var_types.extend(new_types.iter().cloned());
                    r.body.push(literal);
                    out.push(r);
                }
            }
        }
        out
    }
}

/// Rules as a file's text, each after its comment lines.
pub fn program_text(rules: &[(Rule, String)]) -> String {
    let mut out = String::new();
    for (rule, comment) in rules {
        for line in comment.lines() {
            let _ = writeln!(out, "% {line}");
        }
        let _ = writeln!(out, "{}", rule.text());
    }
    out
}

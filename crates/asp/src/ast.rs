//! The abstract syntax of the accepted fragment, with source positions, and its printing.
//!
//! Printing ([`std::fmt::Display`]) produces clingo syntax that parses back to the same tree
//! (positions aside): binary operations are fully parenthesised, unary minus is printed as
//! `-(t)` so that it is never mistaken for a negative number.

use crate::pos::Pos;
use std::fmt;

/// A whole program: the statements of all its files, in order.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Program {
    /// Statements in source order.
    pub statements: Vec<Statement>,
}

/// One statement.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Statement {
    /// A fact, rule or integrity constraint.
    Rule(Rule),
    /// `#const name = term.`
    Const {
        /// Constant name.
        name: String,
        /// Its value.
        value: Term,
        /// Position of `#const`.
        pos: Pos,
    },
    /// `#show name/arity.`, or `#show.` when `sig` is `None`.
    Show {
        /// The shown signature.
        sig: Option<(String, usize)>,
        /// Position of `#show`.
        pos: Pos,
    },
    /// `#defined name/arity.`: the predicate may have no rule (no info about it).
    Defined {
        /// The signature.
        sig: (String, usize),
        /// Position of `#defined`.
        pos: Pos,
    },
}

/// `head :- body.`; a fact has an empty body, an integrity constraint no head.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rule {
    /// The head atom, `None` for an integrity constraint.
    pub head: Option<Atom>,
    /// Body literals (a conjunction).
    pub body: Vec<Literal>,
    /// Position of the first token of the rule.
    pub pos: Pos,
}

/// `name(t1, ..., tn)` or `name`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Atom {
    /// Predicate name.
    pub name: String,
    /// Arguments.
    pub args: Vec<Term>,
    /// Position of the name.
    pub pos: Pos,
}

/// A body literal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Literal {
    /// An atom.
    Pos(Atom),
    /// `not atom`.
    Neg(Atom),
    /// `lhs op rhs`.
    Cmp {
        /// Left operand.
        lhs: Term,
        /// Relation.
        op: CmpOp,
        /// Right operand.
        rhs: Term,
        /// Position of the left operand.
        pos: Pos,
    },
}

/// Comparison relations (under clingo's total order of terms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CmpOp {
    /// `=`
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

/// Binary arithmetic operators on integers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/` (truncating)
    Div,
    /// `\` (remainder of truncating division)
    Mod,
    /// `**`
    Pow,
    /// `&`
    And,
    /// `?`
    Or,
    /// `^`
    Xor,
}

/// Unary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    /// `-t`: negation of integers, sign of constants and functions.
    Neg,
    /// `|t|`
    Abs,
    /// `~t`
    Not,
}

/// A term.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Term {
    /// An integer.
    Int(i32),
    /// A quoted string (unescaped content).
    Str(String),
    /// A variable with its position.
    Var(String, Pos),
    /// The anonymous variable `_`, with its position.
    Anon(Pos),
    /// A constant `c` (no arguments) or function term `f(t1, ...)`.
    Func(String, Vec<Term>),
    /// A tuple `(t1, ..., tn)` (n != 1 prints without trailing comma, n = 1 as `(t,)`).
    Tuple(Vec<Term>),
    /// A unary operation.
    Unary(UnOp, Box<Term>),
    /// A binary operation.
    Binary(BinOp, Box<Term>, Box<Term>),
    /// `lo..hi` (only in facts).
    Interval(Box<Term>, Box<Term>),
}

impl Term {
    /// Calls `f` on each variable occurrence (not `_`) with its position.
    pub fn for_each_var<'a>(&'a self, f: &mut impl FnMut(&'a str, Pos)) {
        match self {
            Term::Var(v, p) => f(v, *p),
            Term::Int(_) | Term::Str(_) | Term::Anon(_) => {}
            Term::Func(_, a) | Term::Tuple(a) => a.iter().for_each(|t| t.for_each_var(f)),
            Term::Unary(_, t) => t.for_each_var(f),
            Term::Binary(_, a, b) | Term::Interval(a, b) => {
                a.for_each_var(f);
                b.for_each_var(f);
            }
        }
    }

    /// True when the term contains no variable (named or anonymous).
    pub fn is_ground(&self) -> bool {
        match self {
            Term::Var(..) | Term::Anon(_) => false,
            Term::Int(_) | Term::Str(_) => true,
            Term::Func(_, a) | Term::Tuple(a) => a.iter().all(Term::is_ground),
            Term::Unary(_, t) => t.is_ground(),
            Term::Binary(_, a, b) | Term::Interval(a, b) => a.is_ground() && b.is_ground(),
        }
    }
}

fn list<T: fmt::Display>(items: &[T], f: &mut fmt::Formatter<'_>) -> fmt::Result {
    for (i, t) in items.iter().enumerate() {
        if i > 0 {
            f.write_str(",")?;
        }
        write!(f, "{t}")?;
    }
    Ok(())
}

impl fmt::Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Term::Int(i) => write!(f, "{i}"),
            Term::Str(s) => crate::symbol::write_escaped(f, s),
            Term::Var(v, _) => f.write_str(v),
            Term::Anon(_) => f.write_str("_"),
            Term::Func(n, a) if a.is_empty() => f.write_str(n),
            Term::Func(n, a) => {
                write!(f, "{n}(")?;
                list(a, f)?;
                f.write_str(")")
            }
            Term::Tuple(a) => {
                f.write_str("(")?;
                list(a, f)?;
                if a.len() == 1 {
                    f.write_str(",")?;
                }
                f.write_str(")")
            }
            Term::Unary(UnOp::Neg, t) => write!(f, "-({t})"),
            Term::Unary(UnOp::Not, t) => write!(f, "~({t})"),
            Term::Unary(UnOp::Abs, t) => write!(f, "|{t}|"),
            Term::Binary(op, a, b) => write!(f, "({a}{op}{b})"),
            Term::Interval(a, b) => write!(f, "({a}..{b})"),
        }
    }
}

impl fmt::Display for BinOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Mod => "\\",
            BinOp::Pow => "**",
            BinOp::And => "&",
            BinOp::Or => "?",
            BinOp::Xor => "^",
        })
    }
}

impl fmt::Display for Atom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)?;
        if !self.args.is_empty() {
            f.write_str("(")?;
            list(&self.args, f)?;
            f.write_str(")")?;
        }
        Ok(())
    }
}

impl fmt::Display for CmpOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CmpOp::Eq => "=",
            CmpOp::Ne => "!=",
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        })
    }
}

impl fmt::Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Literal::Pos(a) => write!(f, "{a}"),
            Literal::Neg(a) => write!(f, "not {a}"),
            Literal::Cmp { lhs, op, rhs, .. } => write!(f, "{lhs}{op}{rhs}"),
        }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(h) = &self.head {
            write!(f, "{h}")?;
        }
        if !self.body.is_empty() {
            f.write_str(if self.head.is_some() { " :- " } else { ":- " })?;
            list(&self.body, f)?;
        } else if self.head.is_none() {
            f.write_str(":-")?;
        }
        f.write_str(".")
    }
}

impl fmt::Display for Statement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Statement::Rule(r) => write!(f, "{r}"),
            Statement::Const { name, value, .. } => write!(f, "#const {name} = {value}."),
            Statement::Show { sig: None, .. } => f.write_str("#show."),
            Statement::Show {
                sig: Some((n, a)), ..
            } => write!(f, "#show {n}/{a}."),
            Statement::Defined { sig: (n, a), .. } => write!(f, "#defined {n}/{a}."),
        }
    }
}

impl fmt::Display for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for s in &self.statements {
            writeln!(f, "{s}")?;
        }
        Ok(())
    }
}

//! `srdqn-asp`: a reasoner for stratified normal logic programs written in clingo's syntax,
//! built to answer the same small query thousands of times per second.
//!
//! SR-DQN asks a partial policy, written in Answer Set Programming, for advice at every
//! environment step. This crate parses such rule files (the same files clingo reads), checks
//! them as clingo does (syntax, safety), and computes their unique answer set bottom-up,
//! stratum by stratum, with semi-naive evaluation.
//!
//! **What it is not.** It is not a general ASP solver: choice rules, disjunction, aggregates,
//! optimisation and `#external` are rejected with an error naming them, and so is negation
//! through recursion (a program must be stratified). The reasoner knows nothing of
//! environments or learning: callers turn their observations into facts.
//!
//! # Brief overview
//!
//! - [`Program`]: the parsed statements of one or more files ([`ast`] is their syntax tree).
//! - [`Reasoner`]: the checked, compiled program (symbols interned to [`Sym`] ids, rules
//!   compiled to join plans). It is built once with the *input predicates* that each query
//!   provides, then answers queries: [`Reasoner::clear_inputs`], [`Reasoner::add_fact`],
//!   [`Reasoner::solve`], [`Reasoner::atoms`]. A query allocates nothing in steady state.
//! - [`Symbols`]: the symbol table, with clingo's total order of terms.
//! - [`Error`] / [`Diagnostic`]: errors formatted `FILE:LINE:COL: error: ...`.
//!
//! Design decision: strata that do not depend on the inputs are evaluated once when the
//! reasoner is built, so a query only pays for the rules the inputs can change.
//!
//! # Example
//!
//! ```
//! use srdqn_asp::{Outcome, Program, Reasoner};
//!
//! let program = Program::parse_str(
//!     "policy.lp",
//!     "goto(X) :- goal(X), unlocked.\n\
//!      do(left) :- goto(X), on_left(X).\n\
//!      #show do/1.",
//! )?;
//! let mut r = Reasoner::new(&program, &[("goal", 1), ("unlocked", 0), ("on_left", 1)])?;
//! let (goal, unlocked, on_left) =
//!     (r.predicate("goal", 1).unwrap(), r.predicate("unlocked", 0).unwrap(), r.predicate("on_left", 1).unwrap());
//! let g = r.constant("goal");
//! let act = r.predicate("do", 1).unwrap();
//!
//! // One query (in a loop, this allocates nothing).
//! r.clear_inputs();
//! r.add_fact(goal, &[g])?;
//! r.add_fact(unlocked, &[])?;
//! r.add_fact(on_left, &[g])?;
//! assert_eq!(r.solve(), Outcome::Satisfiable);
//! let actions: Vec<String> = r.atoms(act).map(|a| r.symbols().display(a[0]).to_string()).collect();
//! assert_eq!(actions, ["left"]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]

pub mod ast;
mod compile;
mod consts;
mod error;
mod eval;
mod facts;
mod lexer;
mod parser;
mod plan;
mod pos;
mod program;
mod reasoner;
mod relation;
mod safety;
mod strata;
mod symbol;

pub use error::{Diagnostic, Error, QueryError, Severity};
pub use pos::Pos;
pub use program::Program;
pub use reasoner::{DisplayAtom, FiredRule, Outcome, PredId, Reasoner};
pub use symbol::{DisplaySym, Sym, SymbolRef, Symbols};

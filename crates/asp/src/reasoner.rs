//! The compiled program and its per-query API.

use crate::compile::{CompiledRule, PredInfo, Stratum};
use crate::error::{Diagnostic, Error, QueryError};
use crate::eval::Exec;
use crate::program::Program;
use crate::relation::Relation;
use crate::symbol::{Sym, Symbols};
use std::collections::HashMap;
use std::fmt;

/// A predicate of a compiled program (name and arity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PredId(pub u32);

/// The result of [`Reasoner::solve`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// One answer set (the perfect model); read it with [`Reasoner::atoms`].
    Satisfiable,
    /// An integrity constraint is violated: no answer set.
    Unsatisfiable,
}

/// A compiled program, ready to answer queries.
///
/// Built once with the predicates that each query provides (the *inputs*). Per query:
/// [`clear_inputs`](Self::clear_inputs), [`add_fact`](Self::add_fact) for each input fact,
/// [`solve`](Self::solve), then read [`atoms`](Self::atoms) of the predicates of interest.
/// Strata that do not depend on inputs are evaluated once at construction; a query evaluates
/// only the others. Buffers are reused, so a query does not allocate once the relations have
/// reached their usual sizes and the symbols their usual set.
#[derive(Clone, Debug)]
pub struct Reasoner {
    symbols: Symbols,
    preds: Vec<PredInfo>,
    /// Predicate ids by name, then arity (looked up without allocating).
    pred_index: HashMap<String, Vec<(usize, u32)>>,
    rels: Vec<Relation>,
    /// Strata evaluated per query, dependencies first.
    strata: Vec<Stratum>,
    /// Strata evaluated once at construction (kept for [`Reasoner::explain`]).
    static_strata: Vec<Stratum>,
    /// Integrity constraints checked per query.
    constraints: Vec<CompiledRule>,
    /// A constraint over input-independent predicates is violated.
    always_unsat: bool,
    infos: Vec<Diagnostic>,
    vars: Vec<Sym>,
    stack: Vec<Sym>,
    outcome: Option<Outcome>,
}

impl Reasoner {
    /// Checks and compiles `program`. `inputs` are the predicates (name, arity) whose facts each
    /// query provides. Infos (e.g. atoms that occur in no rule head) are kept in
    /// [`infos`](Self::infos).
    pub fn new(program: &Program, inputs: &[(&str, usize)]) -> Result<Reasoner, Error> {
        let c = crate::compile::compile(program, inputs)?;
        let mut pred_index: HashMap<String, Vec<(usize, u32)>> = HashMap::new();
        for (i, p) in c.preds.iter().enumerate() {
            pred_index
                .entry(p.name.clone())
                .or_default()
                .push((p.arity, i as u32));
        }
        let nvars = (c.static_strata.iter().chain(&c.strata))
            .flat_map(|s| &s.rules)
            .chain(c.static_constraints.iter().chain(&c.constraints))
            .flat_map(|r| std::iter::once(&r.once).chain(&r.variants))
            .map(|p| p.nslots)
            .max()
            .unwrap_or(0);
        let mut reasoner = Reasoner {
            symbols: c.symbols,
            preds: c.preds,
            pred_index,
            rels: c.rels,
            strata: c.static_strata,
            static_strata: Vec::new(),
            constraints: c.static_constraints,
            always_unsat: false,
            infos: c.infos,
            vars: vec![Sym(0); nvars],
            stack: Vec::new(),
            outcome: None,
        };
        // Evaluate the input-independent part once; it becomes part of the base.
        for rel in &mut reasoner.rels {
            rel.base_len = rel.len();
            rel.input_len = rel.len();
        }
        reasoner.always_unsat = reasoner.solve() == Outcome::Unsatisfiable;
        for rel in &mut reasoner.rels {
            rel.base_len = rel.len();
            rel.input_len = rel.len();
        }
        reasoner.static_strata = std::mem::replace(&mut reasoner.strata, c.strata);
        reasoner.constraints = c.constraints;
        reasoner.outcome = None;
        Ok(reasoner)
    }

    /// Infos found while compiling (atoms that occur in no rule head, ...).
    pub fn infos(&self) -> &[Diagnostic] {
        &self.infos
    }

    /// The id of predicate `name/arity`, if the program or the inputs mention it.
    pub fn predicate(&self, name: &str, arity: usize) -> Option<PredId> {
        let ids = self.pred_index.get(name)?;
        ids.iter()
            .find(|(a, _)| *a == arity)
            .map(|&(_, i)| PredId(i))
    }

    /// Name and arity of a predicate.
    pub fn signature(&self, p: PredId) -> (&str, usize) {
        self.preds
            .get(p.0 as usize)
            .map_or(("", 0), |i| (&i.name, i.arity))
    }

    /// All predicates, in id order.
    pub fn predicates(&self) -> impl Iterator<Item = PredId> + '_ {
        (0..self.preds.len() as u32).map(PredId)
    }

    /// The symbol table (to print symbols or look at them).
    pub fn symbols(&self) -> &Symbols {
        &self.symbols
    }

    /// The symbol table, to intern the symbols of input facts (do it once, not per query).
    pub fn symbols_mut(&mut self) -> &mut Symbols {
        &mut self.symbols
    }

    /// Shorthand for `symbols_mut().constant(name)`.
    pub fn constant(&mut self, name: &str) -> Sym {
        self.symbols.constant(name)
    }

    /// Removes the input facts of the previous query.
    pub fn clear_inputs(&mut self) {
        for (rel, p) in self.rels.iter_mut().zip(&self.preds) {
            if p.input {
                rel.truncate(rel.base_len);
                rel.input_len = rel.base_len;
            }
        }
        self.outcome = None;
    }

    /// Adds the input fact `pred(args)` for the next [`solve`](Self::solve).
    pub fn add_fact(&mut self, pred: PredId, args: &[Sym]) -> Result<(), QueryError> {
        let Some(p) = self.preds.get(pred.0 as usize) else {
            return Err(QueryError::NotInput(format!("#{}", pred.0)));
        };
        if !p.input {
            return Err(QueryError::NotInput(format!("{}/{}", p.name, p.arity)));
        }
        if let Some(s) = args.iter().find(|s| s.0 as usize >= self.symbols.len()) {
            return Err(QueryError::UnknownSymbol(s.0));
        }
        if p.arity != args.len() {
            return Err(QueryError::Arity {
                name: format!("{}/{}", p.name, p.arity),
                arity: p.arity,
                got: args.len(),
            });
        }
        let rel = &mut self.rels[pred.0 as usize];
        rel.truncate(rel.input_len);
        rel.insert(args);
        rel.input_len = rel.len();
        self.outcome = None;
        Ok(())
    }

    /// Computes the answer set of the program plus the current input facts.
    pub fn solve(&mut self) -> Outcome {
        for rel in &mut self.rels {
            rel.truncate(rel.input_len);
            rel.settle();
        }
        let mut exec = Exec {
            rels: &mut self.rels,
            symbols: &mut self.symbols,
            vars: &mut self.vars,
            stack: &mut self.stack,
            fired: None,
        };
        for s in &self.strata {
            run_stratum(&mut exec, s);
        }
        let violated = self.always_unsat || self.constraints.iter().any(|c| exec.run(&c.once));
        let o = if violated {
            Outcome::Unsatisfiable
        } else {
            Outcome::Satisfiable
        };
        self.outcome = Some(o);
        o
    }

    /// The outcome of the last [`solve`](Self::solve), `None` if inputs changed since.
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }

    /// The atoms of `pred` in the answer set (after a satisfiable [`solve`](Self::solve)), as
    /// argument tuples.
    pub fn atoms(&self, pred: PredId) -> impl Iterator<Item = &[Sym]> + '_ {
        let rel = self.rels.get(pred.0 as usize);
        let n = rel.map_or(0, |r| r.len());
        (0..n).filter_map(move |i| rel.map(|r| r.row(i)))
    }

    /// Whether the atoms of `pred` are shown (by `#show`, or all when there is none).
    pub fn is_shown(&self, pred: PredId) -> bool {
        self.preds.get(pred.0 as usize).is_some_and(|p| p.shown)
    }

    /// The shown atoms of the answer set, each formatted as clingo prints it, sorted.
    pub fn shown_atoms(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .predicates()
            .filter(|&p| self.is_shown(p))
            .flat_map(|p| {
                self.atoms(p)
                    .map(move |a| self.display_atom(p, a).to_string())
            })
            .collect();
        out.sort();
        out
    }

    /// A value printing `pred(args)` in clingo's syntax.
    pub fn display_atom<'a>(&'a self, pred: PredId, args: &'a [Sym]) -> DisplayAtom<'a> {
        DisplayAtom {
            reasoner: self,
            pred,
            args,
        }
    }

    /// Provenance of the last satisfiable [`solve`](Self::solve): every ground instance of a
    /// rule whose body holds in the answer set, with its variable bindings — found by the
    /// reasoner's own evaluation (joins, comparisons, arithmetic, negation), in program order
    /// of the strata. Allocates: for explanations, not for the per-step path.
    pub fn fired(&mut self) -> Vec<FiredRule> {
        let mut out = Vec::new();
        let rules: Vec<_> = self
            .static_strata
            .iter()
            .chain(self.strata.iter())
            .flat_map(|s| s.rules.iter())
            .cloned()
            .collect();
        for rule in &rules {
            let mut fired = Vec::new();
            let mut exec = Exec {
                rels: &mut self.rels,
                symbols: &mut self.symbols,
                vars: &mut self.vars,
                stack: &mut self.stack,
                fired: Some(&mut fired),
            };
            if exec.vars.len() < rule.once.nslots {
                exec.vars.resize(rule.once.nslots, Sym::default());
            }
            exec.run(&rule.once);
            let Some((pred, _)) = &rule.once.head else {
                continue;
            };
            let pred = PredId(*pred);
            for (head, vars) in fired {
                let bindings = rule
                    .once
                    .slot_names
                    .iter()
                    .zip(&vars)
                    .filter(|(name, _)| !name.starts_with('#') && !name.starts_with('_'))
                    .map(|(name, v)| (name.to_string(), self.symbols.display(*v).to_string()))
                    .collect();
                out.push(FiredRule {
                    rule: rule.text.clone(),
                    pos: rule.pos,
                    head: self.display_atom(pred, &head).to_string(),
                    bindings,
                });
            }
        }
        out
    }

    /// Each compiled rule with its join plan, in a readable form (for debugging rule files).
    pub fn explain(&self) -> String {
        let mut out = String::new();
        let name = |p: u32| {
            self.preds
                .get(p as usize)
                .map_or(String::new(), |i| i.name.clone())
        };
        let all = self
            .static_strata
            .iter()
            .map(|s| (s, "once"))
            .chain(self.strata.iter().map(|s| (s, "per query")));
        for (i, (s, when)) in all.enumerate() {
            let preds: Vec<String> = s
                .preds
                .iter()
                .map(|&p| {
                    format!(
                        "{}/{}",
                        self.preds[p as usize].name, self.preds[p as usize].arity
                    )
                })
                .collect();
            let rec = if s.recursive { ", recursive" } else { "" };
            out.push_str(&format!(
                "stratum {i} {{{}}} ({when}{rec})\n",
                preds.join(", ")
            ));
            for r in &s.rules {
                out.push_str(&format!("  {}\n", r.text));
                if r.variants.is_empty() {
                    crate::plan::explain(&r.once, &self.symbols, &name, &mut out);
                }
                for (k, v) in r.variants.iter().enumerate() {
                    out.push_str(&format!("  delta variant {k}:\n"));
                    crate::plan::explain(v, &self.symbols, &name, &mut out);
                }
            }
        }
        for c in &self.constraints {
            out.push_str(&format!("constraint {}\n", c.text));
            crate::plan::explain(&c.once, &self.symbols, &name, &mut out);
        }
        out
    }
}

/// A ground rule that fired: [`Reasoner::fired`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FiredRule {
    /// The rule as written (after `#const` substitution).
    pub rule: String,
    /// Where it is written.
    pub pos: crate::Pos,
    /// The ground head, as clingo prints atoms.
    pub head: String,
    /// Each named variable of the rule and its value, in the rule's slot order.
    pub bindings: Vec<(String, String)>,
}

/// Evaluates one stratum to its fixpoint (see [`Relation`] for the lifecycle).
fn run_stratum(exec: &mut Exec<'_>, s: &Stratum) {
    for &p in &s.preds {
        exec.rels[p as usize].start();
    }
    if !s.recursive {
        for r in &s.rules {
            exec.run(&r.once);
        }
    } else {
        let mut first = true;
        loop {
            for r in &s.rules {
                if r.variants.is_empty() {
                    if first {
                        exec.run(&r.once);
                    }
                } else {
                    for v in &r.variants {
                        exec.run(v);
                    }
                }
            }
            first = false;
            let mut more = false;
            for &p in &s.preds {
                more |= exec.rels[p as usize].advance();
            }
            if !more {
                break;
            }
        }
    }
    for &p in &s.preds {
        exec.rels[p as usize].settle();
    }
}

/// Prints an atom as clingo does (see [`Reasoner::display_atom`]).
pub struct DisplayAtom<'a> {
    reasoner: &'a Reasoner,
    pred: PredId,
    args: &'a [Sym],
}

impl fmt::Display for DisplayAtom<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (name, _) = self.reasoner.signature(self.pred);
        f.write_str(name)?;
        if !self.args.is_empty() {
            f.write_str("(")?;
            for (i, a) in self.args.iter().enumerate() {
                if i > 0 {
                    f.write_str(",")?;
                }
                write!(f, "{}", self.reasoner.symbols.display(*a))?;
            }
            f.write_str(")")?;
        }
        Ok(())
    }
}

//! The compiled program and its per-query API.

use crate::ast::{Literal, Rule, Statement, Term};
use crate::error::{Diagnostic, Error, QueryError, Severity};
use crate::eval::{Exec, eval_ground};
use crate::plan::{Plan, Planner, Preds};
use crate::program::Program;
use crate::relation::Relation;
use crate::symbol::{Sym, Symbols};
use std::collections::{HashMap, HashSet};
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

#[derive(Clone, Debug)]
struct PredInfo {
    name: String,
    arity: usize,
    input: bool,
    shown: bool,
}

/// One rule: its source text, a plan for the first round and one delta variant per
/// recursive body atom.
#[derive(Clone, Debug)]
struct CompiledRule {
    text: String,
    once: Plan,
    variants: Vec<Plan>,
}

/// A strongly connected set of predicates and the rules defining them.
#[derive(Clone, Debug)]
struct Stratum {
    preds: Vec<u32>,
    rules: Vec<CompiledRule>,
    recursive: bool,
}

#[derive(Default)]
struct PredTable {
    index: HashMap<(String, usize), u32>,
    info: Vec<PredInfo>,
}

impl PredTable {
    fn add(&mut self, name: &str, arity: usize) -> u32 {
        if let Some(&id) = self.index.get(&(name.to_string(), arity)) {
            return id;
        }
        let id = self.info.len() as u32;
        self.info.push(PredInfo {
            name: name.to_string(),
            arity,
            input: false,
            shown: false,
        });
        self.index.insert((name.to_string(), arity), id);
        id
    }
}

impl Preds for PredTable {
    fn id(&self, name: &str, arity: usize) -> u32 {
        self.index
            .get(&(name.to_string(), arity))
            .copied()
            .unwrap_or(0)
    }
}

/// A compiled program, ready to answer queries.
///
/// Built once with the predicates that each query provides (the *inputs*). Per query:
/// [`clear_inputs`](Self::clear_inputs), [`add_fact`](Self::add_fact) for each input fact,
/// [`solve`](Self::solve), then read [`atoms`](Self::atoms) of the predicates of interest.
/// Strata that do not depend on inputs are evaluated once at construction; a query evaluates
/// only the others. Buffers are reused, so a query does not allocate once the relations have
/// reached their usual sizes and the symbols their usual set.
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

fn err(program: &Program, pos: crate::pos::Pos, message: String) -> Diagnostic {
    program.diag(Severity::Error, pos, message)
}

/// Most atoms one fact with intervals may stand for.
const MAX_FACT_EXPANSION: usize = 1 << 22;

/// Ground values of a fact argument, expanding intervals (`1..3`) into several; `false` when
/// they would be more than [`MAX_FACT_EXPANSION`].
fn fact_values(t: &Term, planner_syms: &mut Symbols, out: &mut Vec<Sym>) -> bool {
    match t {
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

fn contains_interval(t: &Term) -> bool {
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

fn interval_outside_fact(rule: &Rule) -> Option<crate::pos::Pos> {
    let has = |t: &Term| contains_interval(t);
    let in_body = rule.body.iter().any(|l| match l {
        Literal::Pos(a) | Literal::Neg(a) => a.args.iter().any(has),
        Literal::Cmp { lhs, rhs, .. } => has(lhs) || has(rhs),
    });
    let in_head = rule.head.as_ref().is_some_and(|h| h.args.iter().any(has));
    if in_body || (in_head && !rule.body.is_empty()) {
        Some(rule.pos)
    } else {
        None
    }
}

impl Reasoner {
    /// Checks and compiles `program`. `inputs` are the predicates (name, arity) whose facts each
    /// query provides. Infos (e.g. atoms that occur in no rule head) are kept in
    /// [`infos`](Self::infos).
    pub fn new(program: &Program, inputs: &[(&str, usize)]) -> Result<Reasoner, Error> {
        let mut ast = program.ast().clone();
        crate::consts::substitute(&mut ast).map_err(|e| Error {
            diagnostics: vec![Diagnostic {
                notes: e
                    .notes
                    .into_iter()
                    .map(|(p, t)| program.note(p, t))
                    .collect(),
                ..err(program, e.pos, e.message)
            }],
        })?;
        let mut errors = Vec::new();
        let mut rules: Vec<&Rule> = Vec::new();
        let mut shows = Vec::new();
        let mut defined = HashSet::new();
        for s in &ast.statements {
            match s {
                Statement::Rule(r) => rules.push(r),
                Statement::Show { sig, .. } => shows.push(sig.clone()),
                Statement::Defined { sig, .. } => {
                    defined.insert(sig.clone());
                }
                Statement::Const { .. } => {}
            }
        }
        for r in &rules {
            if let Some(pos) = interval_outside_fact(r) {
                errors.push(err(
                    program,
                    pos,
                    format!(
                        "an interval (..) outside a fact is outside the supported fragment; {}: {r}",
                        crate::parser::FRAGMENT
                    ),
                ));
                continue;
            }
            let bad = crate::safety::unsafe_vars(r);
            if !bad.is_empty() {
                let mut d = err(program, r.pos, format!("unsafe variables in: {r}"));
                d.notes = bad
                    .iter()
                    .map(|(v, p)| program.note(*p, format!("'{v}' is unsafe")))
                    .collect();
                errors.push(d);
            }
        }
        if !errors.is_empty() {
            return Err(Error {
                diagnostics: errors,
            });
        }

        // Predicates.
        let mut pt = PredTable::default();
        for (n, a) in inputs {
            let id = pt.add(n, *a);
            pt.info[id as usize].input = true;
        }
        for r in &rules {
            if let Some(h) = &r.head {
                pt.add(&h.name, h.args.len());
            }
            for l in &r.body {
                if let Literal::Pos(a) | Literal::Neg(a) = l {
                    pt.add(&a.name, a.args.len());
                }
            }
        }
        for (n, a) in shows.iter().flatten().chain(defined.iter()) {
            pt.add(n, *a);
        }
        let show_all = shows.is_empty();
        for sig in shows.iter().flatten() {
            let id = pt.add(&sig.0, sig.1);
            pt.info[id as usize].shown = true;
        }
        if show_all {
            pt.info.iter_mut().for_each(|p| p.shown = true);
        }
        let npred = pt.info.len();

        // Dependency graph and strata.
        let mut edges: Vec<Vec<u32>> = vec![Vec::new(); npred];
        let mut has_head = vec![false; npred];
        for r in &rules {
            let Some(h) = &r.head else { continue };
            let hp = pt.id(&h.name, h.args.len());
            has_head[hp as usize] = true;
            if r.body.is_empty() {
                continue;
            }
            for l in &r.body {
                if let Literal::Pos(a) | Literal::Neg(a) = l {
                    edges[hp as usize].push(pt.id(&a.name, a.args.len()));
                }
            }
        }
        let comps = crate::strata::components(&edges);
        let mut comp_of = vec![0usize; npred];
        for (c, comp) in comps.iter().enumerate() {
            for &p in comp {
                comp_of[p as usize] = c;
            }
        }
        for r in &rules {
            let Some(h) = &r.head else { continue };
            let hp = pt.id(&h.name, h.args.len());
            for l in &r.body {
                if let Literal::Neg(a) = l {
                    let q = pt.id(&a.name, a.args.len());
                    if comp_of[q as usize] == comp_of[hp as usize] {
                        let cycle: Vec<String> = comps[comp_of[hp as usize]]
                            .iter()
                            .map(|&p| {
                                format!(
                                    "{}/{}",
                                    pt.info[p as usize].name, pt.info[p as usize].arity
                                )
                            })
                            .collect();
                        errors.push(err(
                            program,
                            a.pos,
                            format!(
                                "negation through recursion: {}/{} depends on 'not {a}' within the cycle {{{}}}; \
                                 the program is not stratified, which is outside the supported fragment; {}",
                                h.name,
                                h.args.len(),
                                cycle.join(", "),
                                crate::parser::FRAGMENT
                            ),
                        ));
                    }
                }
            }
        }
        if !errors.is_empty() {
            return Err(Error {
                diagnostics: errors,
            });
        }

        // Infos: body atoms nothing defines.
        let mut infos = Vec::new();
        for r in &rules {
            for l in &r.body {
                if let Literal::Pos(a) | Literal::Neg(a) = l {
                    let p = pt.id(&a.name, a.args.len()) as usize;
                    let sig = (a.name.clone(), a.args.len());
                    if !has_head[p] && !pt.info[p].input && !defined.contains(&sig) {
                        infos.push(program.diag(
                            Severity::Info,
                            a.pos,
                            format!("atom does not occur in any rule head: {a}"),
                        ));
                    }
                }
            }
        }

        // Which components depend on per-query inputs.
        let mut dynamic = vec![false; comps.len()];
        for (c, comp) in comps.iter().enumerate() {
            dynamic[c] = comp.iter().any(|&p| {
                pt.info[p as usize].input
                    || edges[p as usize]
                        .iter()
                        .any(|&q| dynamic[comp_of[q as usize]])
            });
        }

        // Facts, plans.
        let mut symbols = Symbols::new();
        let mut rels: Vec<Relation> = pt.info.iter().map(|p| Relation::new(p.arity)).collect();
        let mut by_comp: Vec<Vec<CompiledRule>> = vec![Vec::new(); comps.len()];
        let mut constraints = Vec::new();
        let mut static_constraints = Vec::new();
        let mut buf = Vec::new();
        for r in &rules {
            match &r.head {
                Some(h) if r.body.is_empty() => {
                    // A fact: expand intervals into the cross product of argument values.
                    let mut tuples: Vec<Vec<Sym>> = vec![vec![]];
                    for t in &h.args {
                        buf.clear();
                        if !fact_values(t, &mut symbols, &mut buf)
                            || tuples.len().saturating_mul(buf.len()) > MAX_FACT_EXPANSION
                        {
                            return Err(Error {
                                diagnostics: vec![err(
                                    program,
                                    r.pos,
                                    format!(
                                        "the intervals of this fact stand for more than {MAX_FACT_EXPANSION} atoms: {r}"
                                    ),
                                )],
                            });
                        }
                        tuples = tuples
                            .into_iter()
                            .flat_map(|tu| buf.iter().map(move |v| [tu.clone(), vec![*v]].concat()))
                            .collect();
                    }
                    let p = pt.id(&h.name, h.args.len());
                    for tu in tuples {
                        rels[p as usize].insert(&tu);
                    }
                }
                _ => {
                    let comp = r
                        .head
                        .as_ref()
                        .map(|h| comp_of[pt.id(&h.name, h.args.len()) as usize]);
                    let recursive: HashSet<u32> = match comp {
                        Some(c) => comps[c].iter().copied().collect(),
                        None => HashSet::new(),
                    };
                    let mut planner = Planner {
                        symbols: &mut symbols,
                        preds: &pt,
                        recursive: &recursive,
                    };
                    let once = planner.plan(r, None);
                    let variants = planner
                        .recursive_atoms(r)
                        .into_iter()
                        .map(|d| planner.plan(r, Some(d)))
                        .collect();
                    let cr = CompiledRule {
                        text: r.to_string(),
                        once,
                        variants,
                    };
                    match comp {
                        Some(c) => by_comp[c].push(cr),
                        None => {
                            let dyn_c = r.body.iter().any(|l| match l {
                                Literal::Pos(a) | Literal::Neg(a) => {
                                    dynamic[comp_of[pt.id(&a.name, a.args.len()) as usize]]
                                }
                                Literal::Cmp { .. } => false,
                            });
                            if dyn_c {
                                constraints.push(cr)
                            } else {
                                static_constraints.push(cr)
                            }
                        }
                    }
                }
            }
        }
        let mut static_strata = Vec::new();
        let mut strata = Vec::new();
        for (c, rules) in by_comp.into_iter().enumerate() {
            if rules.is_empty() {
                continue;
            }
            let preds = comps[c].clone();
            let recursive = rules.iter().any(|r| !r.variants.is_empty());
            let s = Stratum {
                preds,
                rules,
                recursive,
            };
            if dynamic[c] {
                strata.push(s)
            } else {
                static_strata.push(s)
            }
        }
        for rel in &mut rels {
            rel.base_len = rel.len();
            rel.input_len = rel.len();
        }
        let mut pred_index: HashMap<String, Vec<(usize, u32)>> = HashMap::new();
        for (i, p) in pt.info.iter().enumerate() {
            pred_index
                .entry(p.name.clone())
                .or_default()
                .push((p.arity, i as u32));
        }
        let mut reasoner = Reasoner {
            symbols,
            preds: pt.info,
            pred_index,
            rels,
            strata: static_strata,
            static_strata: Vec::new(),
            constraints: static_constraints,
            always_unsat: false,
            infos,
            vars: Vec::new(),
            stack: Vec::new(),
            outcome: None,
        };
        let nvars = (reasoner.strata.iter().chain(&strata))
            .flat_map(|s| &s.rules)
            .chain(reasoner.constraints.iter().chain(&constraints))
            .flat_map(|r| std::iter::once(&r.once).chain(&r.variants))
            .map(|p| p.nslots)
            .max()
            .unwrap_or(0);
        reasoner.vars = vec![Sym(0); nvars];
        // Evaluate the input-independent part once; it becomes part of the base.
        reasoner.always_unsat = reasoner.solve() == Outcome::Unsatisfiable;
        for rel in &mut reasoner.rels {
            rel.base_len = rel.len();
            rel.input_len = rel.len();
        }
        reasoner.static_strata = std::mem::replace(&mut reasoner.strata, strata);
        reasoner.constraints = constraints;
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
                crate::plan::explain(&r.once, &self.symbols, &name, &mut out);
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

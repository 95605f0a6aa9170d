//! Compilation: from a parsed program to the parts of a [`Reasoner`](crate::Reasoner):
//! checked rules, predicates, facts, strata (dependencies first) and join plans.

use crate::ast::{Literal, Rule, Statement, Term};
use crate::error::{Diagnostic, Error, Severity};
use crate::facts::{contains_interval, fact_tuples};
use crate::plan::{Plan, Planner, Preds};
use crate::program::Program;
use crate::relation::Relation;
use crate::symbol::Symbols;
use std::collections::{HashMap, HashSet};

#[derive(Clone, Debug)]
pub(crate) struct PredInfo {
    pub name: String,
    pub arity: usize,
    pub input: bool,
    pub shown: bool,
}

/// One rule: its source text, a plan for the first round and one delta variant per
/// recursive body atom.
#[derive(Clone, Debug)]
pub(crate) struct CompiledRule {
    /// The rule as written (after `#const` substitution).
    pub text: String,
    /// Where the rule is written.
    pub pos: crate::Pos,
    pub once: Plan,
    pub variants: Vec<Plan>,
}

/// A strongly connected set of predicates and the rules defining them.
#[derive(Clone, Debug)]
pub(crate) struct Stratum {
    pub preds: Vec<u32>,
    pub rules: Vec<CompiledRule>,
    pub recursive: bool,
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

/// Everything a [`Reasoner`](crate::Reasoner) is built from.
pub(crate) struct Compiled {
    pub symbols: Symbols,
    pub preds: Vec<PredInfo>,
    /// One relation per predicate, holding the program's facts.
    pub rels: Vec<Relation>,
    /// Strata that do not depend on per-query inputs, dependencies first.
    pub static_strata: Vec<Stratum>,
    /// Strata that do, dependencies first.
    pub strata: Vec<Stratum>,
    pub static_constraints: Vec<CompiledRule>,
    pub constraints: Vec<CompiledRule>,
    pub infos: Vec<Diagnostic>,
}

pub(crate) fn err(program: &Program, pos: crate::pos::Pos, message: String) -> Diagnostic {
    program.diag(Severity::Error, pos, message)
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

/// Checks and compiles `program` with the per-query input predicates `inputs`.
pub(crate) fn compile(program: &Program, inputs: &[(&str, usize)]) -> Result<Compiled, Error> {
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
    let mut rules: Vec<&Rule> = Vec::new();
    let mut shows = Vec::new();
    let mut show_pos = Vec::new();
    let mut defined = HashSet::new();
    for s in &ast.statements {
        match s {
            Statement::Rule(r) => rules.push(r),
            Statement::Show { sig, pos } => {
                shows.push(sig.clone());
                show_pos.push(*pos);
            }
            Statement::Defined { sig, .. } => {
                defined.insert(sig.clone());
            }
            Statement::Const { .. } => {}
        }
    }
    check_rules(program, &rules)?;
    let pt = predicates(&rules, inputs, &shows, &defined);
    let graph = Graph::new(&rules, &pt);
    graph.check_stratified(program, &rules, &pt)?;
    let mut infos = undefined_atoms(program, &rules, &pt, &graph, &defined);
    for (sig, pos) in shows.iter().zip(&show_pos) {
        let Some((n, a)) = sig else { continue };
        let p = pt.id(n, *a) as usize;
        if !graph.has_head[p] && !pt.info[p].input {
            infos.push(program.diag(
                Severity::Info,
                *pos,
                format!("no atoms over signature occur in program: {n}/{a}"),
            ));
        }
    }
    let dynamic = graph.dynamic(&pt);

    let mut symbols = Symbols::new();
    let mut rels: Vec<Relation> = pt.info.iter().map(|p| Relation::new(p.arity)).collect();
    let mut by_comp: Vec<Vec<CompiledRule>> = vec![Vec::new(); graph.comps.len()];
    let (mut constraints, mut static_constraints) = (Vec::new(), Vec::new());
    let mut indexes = Vec::new();
    for r in &rules {
        match &r.head {
            Some(h) if r.body.is_empty() => {
                let p = pt.id(&h.name, h.args.len());
                for tu in fact_tuples(program, r, &mut symbols)? {
                    rels[p as usize].insert(&tu);
                }
            }
            _ => {
                let comp = r
                    .head
                    .as_ref()
                    .map(|h| graph.comp_of[pt.id(&h.name, h.args.len()) as usize]);
                let recursive: HashSet<u32> =
                    comp.map_or_else(HashSet::new, |c| graph.comps[c].iter().copied().collect());
                let mut planner = Planner {
                    symbols: &mut symbols,
                    preds: &pt,
                    recursive: &recursive,
                    indexes: &mut indexes,
                };
                let once = planner.plan(r, None);
                let variants = planner
                    .recursive_atoms(r)
                    .into_iter()
                    .map(|d| planner.plan(r, Some(d)))
                    .collect();
                let cr = CompiledRule {
                    text: r.to_string(),
                    pos: r.pos,
                    once,
                    variants,
                };
                match comp {
                    Some(c) => by_comp[c].push(cr),
                    None => {
                        let per_query = r.body.iter().any(|l| match l {
                            Literal::Pos(a) | Literal::Neg(a) => {
                                dynamic[graph.comp_of[pt.id(&a.name, a.args.len()) as usize]]
                            }
                            Literal::Cmp { .. } => false,
                        });
                        if per_query {
                            constraints.push(cr)
                        } else {
                            static_constraints.push(cr)
                        }
                    }
                }
            }
        }
    }
    for (pred, cols) in &indexes {
        rels[*pred as usize].add_index(cols);
    }
    let (mut static_strata, mut strata) = (Vec::new(), Vec::new());
    for (c, rules) in by_comp.into_iter().enumerate() {
        if rules.is_empty() {
            continue;
        }
        let recursive = rules.iter().any(|r| !r.variants.is_empty());
        let s = Stratum {
            preds: graph.comps[c].clone(),
            rules,
            recursive,
        };
        if dynamic[c] {
            strata.push(s)
        } else {
            static_strata.push(s)
        }
    }
    Ok(Compiled {
        symbols,
        preds: pt.info,
        rels,
        static_strata,
        strata,
        static_constraints,
        constraints,
        infos,
    })
}

/// Intervals only in facts; every rule safe.
fn check_rules(program: &Program, rules: &[&Rule]) -> Result<(), Error> {
    let mut errors = Vec::new();
    for r in rules {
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
    if errors.is_empty() {
        Ok(())
    } else {
        Err(Error {
            diagnostics: errors,
        })
    }
}

/// Every predicate the inputs, rules and directives mention, with its flags.
fn predicates(
    rules: &[&Rule],
    inputs: &[(&str, usize)],
    shows: &[Option<(String, usize)>],
    defined: &HashSet<(String, usize)>,
) -> PredTable {
    let mut pt = PredTable::default();
    for (n, a) in inputs {
        let id = pt.add(n, *a);
        pt.info[id as usize].input = true;
    }
    for r in rules {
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
    // No #show: everything is shown; otherwise only the listed signatures.
    if shows.is_empty() {
        pt.info.iter_mut().for_each(|p| p.shown = true);
    }
    for (n, a) in shows.iter().flatten() {
        let id = pt.id(n, *a);
        pt.info[id as usize].shown = true;
    }
    pt
}

/// The predicate dependency graph (head depends on each body predicate) and its SCCs.
struct Graph {
    edges: Vec<Vec<u32>>,
    has_head: Vec<bool>,
    /// Strongly connected components, dependencies first.
    comps: Vec<Vec<u32>>,
    comp_of: Vec<usize>,
}

impl Graph {
    fn new(rules: &[&Rule], pt: &PredTable) -> Graph {
        let n = pt.info.len();
        let mut edges: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut has_head = vec![false; n];
        for r in rules {
            let Some(h) = &r.head else { continue };
            let hp = pt.id(&h.name, h.args.len()) as usize;
            has_head[hp] = true;
            for l in &r.body {
                if let Literal::Pos(a) | Literal::Neg(a) = l {
                    edges[hp].push(pt.id(&a.name, a.args.len()));
                }
            }
        }
        let comps = crate::strata::components(&edges);
        let mut comp_of = vec![0usize; n];
        for (c, comp) in comps.iter().enumerate() {
            comp.iter().for_each(|&p| comp_of[p as usize] = c);
        }
        Graph {
            edges,
            has_head,
            comps,
            comp_of,
        }
    }

    /// A negated atom in the same component as the rule's head is negation through recursion.
    fn check_stratified(
        &self,
        program: &Program,
        rules: &[&Rule],
        pt: &PredTable,
    ) -> Result<(), Error> {
        let mut errors = Vec::new();
        for r in rules {
            let Some(h) = &r.head else { continue };
            let hc = self.comp_of[pt.id(&h.name, h.args.len()) as usize];
            for l in &r.body {
                let Literal::Neg(a) = l else { continue };
                if self.comp_of[pt.id(&a.name, a.args.len()) as usize] != hc {
                    continue;
                }
                let cycle: Vec<String> = self.comps[hc]
                    .iter()
                    .map(|&p| format!("{}/{}", pt.info[p as usize].name, pt.info[p as usize].arity))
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
        if errors.is_empty() {
            Ok(())
        } else {
            Err(Error {
                diagnostics: errors,
            })
        }
    }

    /// For each component: does it depend (transitively) on a per-query input?
    fn dynamic(&self, pt: &PredTable) -> Vec<bool> {
        let mut dynamic = vec![false; self.comps.len()];
        for (c, comp) in self.comps.iter().enumerate() {
            dynamic[c] = comp.iter().any(|&p| {
                pt.info[p as usize].input
                    || self.edges[p as usize]
                        .iter()
                        .any(|&q| dynamic[self.comp_of[q as usize]])
            });
        }
        dynamic
    }
}

/// Infos for body atoms whose predicate nothing defines (clingo's "atom does not occur in
/// any rule head"), except inputs and `#defined` predicates.
fn undefined_atoms(
    program: &Program,
    rules: &[&Rule],
    pt: &PredTable,
    graph: &Graph,
    defined: &HashSet<(String, usize)>,
) -> Vec<Diagnostic> {
    let mut infos = Vec::new();
    for r in rules {
        for l in &r.body {
            if let Literal::Pos(a) | Literal::Neg(a) = l {
                let p = pt.id(&a.name, a.args.len()) as usize;
                if !graph.has_head[p]
                    && !pt.info[p].input
                    && !defined.contains(&(a.name.clone(), a.args.len()))
                {
                    infos.push(program.diag(
                        Severity::Info,
                        a.pos,
                        format!("atom does not occur in any rule head: {a}"),
                    ));
                }
            }
        }
    }
    infos
}

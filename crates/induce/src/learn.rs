//! Greedy covering over the mode bias, each candidate scored by the reasoner.
//!
//! A *prediction* of a rule (with the action map, when the heads are high-level actions) is a
//! pair (state, action) such that the rule makes the program derive `do(action)` in that
//! state; it is right when that action was taken there. Counted over the steps of the
//! examples: a state where action `a` was taken `h[a]` times out of `n` gives, for a predicted
//! `b`, `h[b]` right predictions and `n − h[b]` wrong ones. A rule's **precision** is its right
//! predictions over all its predictions; its **coverage**, the steps it predicts rightly that no
//! accepted rule predicted yet, over all steps.
//!
//! Rule after rule, for every head the bias allows, the body grows one literal at a time, the
//! literal of highest FOIL gain (new right predictions × the gain in log-precision, Laplace
//! corrected) among the refinements, evaluated on the states where the rule fired before
//! (adding a literal only removes predictions). Along that path, the rule of highest value —
//! precision × coverage − `penalty` per literal — that meets `min_precision` and
//! `min_coverage` is the head's candidate; the best candidate over the heads is accepted, its
//! predictions marked covered, and the search goes on until no head gives one.

use std::collections::{HashMap, HashSet};

use srdqn_asp::ast::{Literal as AstLiteral, Statement};
use srdqn_asp::{Outcome, PredId, Program, Reasoner, Sym};

use crate::bias::Bias;
use crate::rule::Rule;
use crate::trace::{Arg, Examples};

/// Why learning could not run.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The action map or a candidate program was rejected by the reasoner (a bias naming a
    /// predicate with two arities, say).
    #[error("{0}")]
    Rules(#[from] srdqn_asp::Error),
    /// The traces name more actions than the advisor can (64).
    #[error("{0} actions: at most 64")]
    TooManyActions(usize),
}

/// An accepted rule and its figures on the training examples.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedRule {
    /// The rule.
    pub rule: Rule,
    /// Right predictions over predictions.
    pub precision: f64,
    /// New right predictions over all steps, when it was accepted.
    pub coverage: f64,
    /// Right predictions.
    pub right: u64,
    /// Wrong predictions.
    pub wrong: u64,
}

/// What [`learn`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Learned {
    /// The rules, in the order accepted.
    pub rules: Vec<LearnedRule>,
    /// Candidates scored.
    pub candidates: u64,
    /// The steps (positive examples) learned from.
    pub steps: u64,
    /// The distinct states.
    pub states: usize,
}

impl Learned {
    /// The rules as a file clingo reads, each after a comment with its figures.
    pub fn text(&self, header: &str) -> String {
        let mut out = String::new();
        for line in header.lines() {
            out.push_str("% ");
            out.push_str(line);
            out.push('\n');
        }
        for (i, r) in self.rules.iter().enumerate() {
            out.push_str(&format!(
                "% rule {}: precision {:.3} ({} of {} predictions), coverage {:.3}\n{}\n",
                i + 1,
                r.precision,
                r.right,
                r.right + r.wrong,
                r.coverage,
                r.rule.text()
            ));
        }
        out
    }
}

/// Scores rules on examples: each round of candidates is one program, candidate `k`'s
/// derived predicates suffixed `__k`, with its own copy of the action map.
pub struct Scorer<'a> {
    examples: &'a Examples,
    /// The action map's rules (`#show` and the like left out).
    map: Vec<srdqn_asp::ast::Rule>,
    /// What each candidate gets its own copy of: `do`, the heads of the bias and of the map.
    renamed: HashSet<String>,
    /// The input predicates: the bias's body and what the map reads.
    inputs: Vec<(String, usize)>,
    /// Candidates scored so far.
    pub candidates: u64,
}

impl<'a> Scorer<'a> {
    /// A scorer of rules of `bias` on `examples`, with the action map's text when the heads
    /// are high-level actions.
    pub fn new(
        examples: &'a Examples,
        bias: &Bias,
        action_map: Option<(&str, &str)>,
    ) -> Result<Scorer<'a>, LearnError> {
        if examples.actions.len() > 64 {
            return Err(LearnError::TooManyActions(examples.actions.len()));
        }
        let mut map = Vec::new();
        if let Some((name, text)) = action_map {
            for s in Program::parse_str(name, text)?.ast().statements.iter() {
                if let Statement::Rule(r) = s {
                    map.push(r.clone());
                }
            }
        }
        let mut renamed: HashSet<String> = HashSet::from(["do".to_string()]);
        renamed.extend(bias.heads.iter().map(|h| h.pred.clone()));
        renamed.extend(
            map.iter()
                .filter_map(|r| r.head.as_ref().map(|h| h.name.clone())),
        );
        let mut inputs: Vec<(String, usize)> = bias
            .body
            .iter()
            .map(|m| (m.pred.clone(), m.types.len()))
            .collect();
        for r in &map {
            for l in &r.body {
                if let AstLiteral::Pos(a) | AstLiteral::Neg(a) = l {
                    let sig = (a.name.clone(), a.args.len());
                    if !renamed.contains(&a.name) && !inputs.contains(&sig) {
                        inputs.push(sig);
                    }
                }
            }
        }
        Ok(Scorer {
            examples,
            map,
            renamed,
            inputs,
            candidates: 0,
        })
    }

    /// The program of `rules`, candidate `k` suffixed `__k`.
    fn program(&self, rules: &[&Rule]) -> String {
        let mut text = String::new();
        for (k, rule) in rules.iter().enumerate() {
            let name = |p: &str| {
                if self.renamed.contains(p) {
                    format!("{p}__{k}")
                } else {
                    p.to_string()
                }
            };
            text.push_str(&rule.text_with(&name));
            text.push('\n');
            for r in &self.map {
                let mut r = r.clone();
                if let Some(h) = &mut r.head {
                    h.name = name(&h.name);
                }
                for l in &mut r.body {
                    if let AstLiteral::Pos(a) | AstLiteral::Neg(a) = l {
                        a.name = name(&a.name);
                    }
                }
                text.push_str(&r.to_string());
                text.push('\n');
            }
        }
        text
    }

    /// For each rule, the actions (a bit set) it makes the program derive in each of
    /// `states` (indices into the examples), in that order.
    pub fn predictions(
        &mut self,
        rules: &[&Rule],
        states: &[usize],
    ) -> Result<Vec<Vec<u64>>, LearnError> {
        self.candidates += rules.len() as u64;
        let mut out = vec![vec![0u64; states.len()]; rules.len()];
        if rules.is_empty() {
            return Ok(out);
        }
        let program = Program::parse_str("<candidates>", &self.program(rules))?;
        let inputs: Vec<(&str, usize)> =
            self.inputs.iter().map(|(n, a)| (n.as_str(), *a)).collect();
        let mut r = Reasoner::new(&program, &inputs)?;
        let preds: HashMap<(String, usize), Option<PredId>> = self
            .inputs
            .iter()
            .map(|(n, a)| ((n.clone(), *a), r.predicate(n, *a)))
            .collect();
        let do_preds: Vec<Option<PredId>> = (0..rules.len())
            .map(|k| r.predicate(&format!("do__{k}"), 1))
            .collect();
        let action_of: HashMap<Sym, usize> = self
            .examples
            .actions
            .iter()
            .enumerate()
            .map(|(a, name)| (r.constant(name), a))
            .collect();
        let mut syms: HashMap<String, Sym> = HashMap::new();
        let mut args: Vec<Sym> = Vec::new();
        for (i, &s) in states.iter().enumerate() {
            r.clear_inputs();
            for atom in &self.examples.states[s].facts {
                let Some(Some(p)) = preds.get(&(atom.pred.clone(), atom.args.len())) else {
                    continue;
                };
                args.clear();
                for a in &atom.args {
                    args.push(match a {
                        Arg::Int(v) => r.symbols_mut().int(*v),
                        Arg::Const(c) => match syms.get(c) {
                            Some(&s) => s,
                            None => {
                                let sym = r.constant(c);
                                syms.insert(c.clone(), sym);
                                sym
                            }
                        },
                    });
                }
                // An input declared with this arity: the reasoner takes it.
                let _ = r.add_fact(*p, &args);
            }
            if r.solve() != Outcome::Satisfiable {
                continue;
            }
            for (k, p) in do_preds.iter().enumerate() {
                let Some(p) = p else { continue };
                for atom in r.atoms(*p) {
                    if let Some(&a) = action_of.get(&atom[0]) {
                        out[k][i] |= 1 << a;
                    }
                }
            }
        }
        Ok(out)
    }
}

/// A rule's figures from its predictions on `states`.
#[derive(Clone, Copy, Debug, Default)]
struct Figures {
    right: u64,
    wrong: u64,
    new_right: u64,
}

impl Figures {
    fn of(examples: &Examples, states: &[usize], predicted: &[u64], covered: &[u64]) -> Figures {
        let mut f = Figures::default();
        for (i, &s) in states.iter().enumerate() {
            let mut bits = predicted[i];
            let counts = &examples.states[s].counts;
            let n: u64 = counts.iter().map(|&c| c as u64).sum();
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let h = counts[b] as u64;
                f.right += h;
                f.wrong += n - h;
                if covered[s] & (1 << b) == 0 {
                    f.new_right += h;
                }
            }
        }
        f
    }

    fn precision(&self) -> f64 {
        let all = self.right + self.wrong;
        if all == 0 {
            0.0
        } else {
            self.right as f64 / all as f64
        }
    }

    /// Laplace-corrected precision, for FOIL gain.
    fn laplace(&self) -> f64 {
        (self.right as f64 + 1.0) / ((self.right + self.wrong) as f64 + 2.0)
    }
}

/// Learns rules of `bias` from `examples` (see the module documentation); `action_map` is the
/// map's (name, text) when the heads are high-level actions.
pub fn learn(
    examples: &Examples,
    bias: &Bias,
    action_map: Option<(&str, &str)>,
) -> Result<Learned, LearnError> {
    let mut scorer = Scorer::new(examples, bias, action_map)?;
    let total = examples.positives().max(1);
    let all: Vec<usize> = (0..examples.states.len()).collect();
    let mut covered = vec![0u64; examples.states.len()];
    let heads: Vec<Rule> = bias
        .heads
        .iter()
        .flat_map(|m| Rule::heads(m, bias))
        .collect();
    let value = |f: &Figures, r: &Rule| {
        f.precision() * (f.new_right as f64 / total as f64)
            - bias.search.penalty * r.body.len() as f64
    };
    let accepts = |f: &Figures| {
        f.precision() >= bias.search.min_precision
            && f.new_right as f64 / total as f64 >= bias.search.min_coverage
    };
    let mut rules: Vec<LearnedRule> = Vec::new();
    while rules.len() < bias.search.max_rules {
        let mut best: Option<(f64, LearnedRule, Vec<u64>)> = None;
        for head in &heads {
            // Grow the head's rule.
            let mut current = head.clone();
            let (mut states, mut parent) = if current.is_safe() {
                let p = scorer.predictions(&[&current], &all)?.remove(0);
                let f = Figures::of(examples, &all, &p, &covered);
                (
                    all.iter()
                        .copied()
                        .zip(p)
                        .filter(|(_, b)| *b != 0)
                        .map(|(s, _)| s)
                        .collect::<Vec<_>>(),
                    f.laplace(),
                )
            } else {
                (all.clone(), 1.0 / examples.actions.len() as f64)
            };
            loop {
                let children: Vec<Rule> = current
                    .refinements(bias)
                    .into_iter()
                    .filter(Rule::is_safe)
                    .collect();
                if children.is_empty() || states.is_empty() {
                    break;
                }
                let refs: Vec<&Rule> = children.iter().collect();
                let predicted = scorer.predictions(&refs, &states)?;
                let mut chosen: Option<(f64, usize, Figures)> = None;
                for (k, p) in predicted.iter().enumerate() {
                    let f = Figures::of(examples, &states, p, &covered);
                    if f.new_right == 0 {
                        continue;
                    }
                    let gain = f.new_right as f64 * (f.laplace().log2() - parent.log2());
                    if gain > 0.0 && chosen.as_ref().is_none_or(|(g, _, _)| gain > *g) {
                        chosen = Some((gain, k, f));
                    }
                }
                let Some((_, k, f)) = chosen else { break };
                let p = &predicted[k];
                current = children[k].clone();
                parent = f.laplace();
                if accepts(&f) {
                    let v = value(&f, &current);
                    if best.as_ref().is_none_or(|(b, _, _)| v > *b) {
                        // Its predictions on every state, to mark them covered if accepted.
                        let mut on_all = vec![0u64; examples.states.len()];
                        for (i, &s) in states.iter().enumerate() {
                            on_all[s] = p[i];
                        }
                        best = Some((
                            v,
                            LearnedRule {
                                rule: current.clone(),
                                precision: f.precision(),
                                coverage: f.new_right as f64 / total as f64,
                                right: f.right,
                                wrong: f.wrong,
                            },
                            on_all,
                        ));
                    }
                }
                states = states
                    .iter()
                    .zip(p)
                    .filter(|(_, b)| **b != 0)
                    .map(|(s, _)| *s)
                    .collect();
                if f.wrong == 0 {
                    break;
                }
            }
        }
        let Some((_, rule, on_all)) = best else { break };
        for (c, p) in covered.iter_mut().zip(&on_all) {
            *c |= p;
        }
        rules.push(rule);
    }
    Ok(Learned {
        rules,
        candidates: scorer.candidates,
        steps: examples.positives(),
        states: examples.states.len(),
    })
}

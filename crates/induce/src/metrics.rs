//! A policy's precision and recall per action on examples (held-out steps, larger instances):
//! of the steps where it suggests action `a`, the share where `a` was taken (precision); of
//! the steps where `a` was taken, the share where it suggests `a` (recall).

use std::collections::{HashMap, HashSet};

use srdqn_asp::ast::{Literal, Statement};
use srdqn_asp::{Outcome, Program, Reasoner, Sym};

use crate::learn::LearnError;
use crate::trace::{Arg, Examples};

/// Precision and recall of one action.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionScore {
    /// The action.
    pub action: String,
    /// Steps where the policy suggests it.
    pub suggested: u64,
    /// Steps where it was taken.
    pub taken: u64,
    /// Steps where both hold.
    pub right: u64,
}

impl ActionScore {
    /// `right / suggested` (`None` when never suggested).
    pub fn precision(&self) -> Option<f64> {
        (self.suggested > 0).then(|| self.right as f64 / self.suggested as f64)
    }
    /// `right / taken` (`None` when never taken).
    pub fn recall(&self) -> Option<f64> {
        (self.taken > 0).then(|| self.right as f64 / self.taken as f64)
    }
}

/// The predicates `program` reads and no rule defines, with their arities.
pub fn read_predicates(program: &Program) -> Vec<(String, usize)> {
    let defined: HashSet<(&str, usize)> = program
        .ast()
        .statements
        .iter()
        .filter_map(|s| match s {
            Statement::Rule(r) => r.head.as_ref().map(|h| (h.name.as_str(), h.args.len())),
            _ => None,
        })
        .collect();
    let mut out: Vec<(String, usize)> = Vec::new();
    for s in &program.ast().statements {
        let Statement::Rule(r) = s else { continue };
        for l in &r.body {
            if let Literal::Pos(a) | Literal::Neg(a) = l {
                let sig = (a.name.clone(), a.args.len());
                if !defined.contains(&(a.name.as_str(), a.args.len())) && !out.contains(&sig) {
                    out.push(sig);
                }
            }
        }
    }
    out
}

/// The actions (bit sets) the program of `sources` suggests (`do(A)`) in each state.
pub fn suggestions(sources: &[(&str, &str)], examples: &Examples) -> Result<Vec<u64>, LearnError> {
    let program = Program::parse(sources)?;
    let inputs = read_predicates(&program);
    let refs: Vec<(&str, usize)> = inputs.iter().map(|(n, a)| (n.as_str(), *a)).collect();
    let mut r = Reasoner::new(&program, &refs)?;
    let do_pred = r.predicate("do", 1);
    let action_of: HashMap<Sym, usize> = examples
        .actions
        .iter()
        .enumerate()
        .map(|(a, n)| (r.constant(n), a))
        .collect();
    let mut out = Vec::with_capacity(examples.states.len());
    let mut args = Vec::new();
    for state in &examples.states {
        r.clear_inputs();
        for atom in &state.facts {
            let Some(p) = inputs
                .iter()
                .any(|(n, a)| *n == atom.pred && *a == atom.args.len())
                .then(|| r.predicate(&atom.pred, atom.args.len()))
                .flatten()
            else {
                continue;
            };
            args.clear();
            for a in &atom.args {
                args.push(match a {
                    Arg::Int(v) => r.symbols_mut().int(*v),
                    Arg::Const(c) => r.constant(c),
                });
            }
            let _ = r.add_fact(p, &args);
        }
        let mut bits = 0u64;
        if r.solve() == Outcome::Satisfiable
            && let Some(p) = do_pred
        {
            for atom in r.atoms(p) {
                if let Some(&a) = action_of.get(&atom[0]) {
                    bits |= 1 << a;
                }
            }
        }
        out.push(bits);
    }
    Ok(out)
}

/// Precision and recall per action of the program of `sources` on `examples`.
pub fn evaluate(
    sources: &[(&str, &str)],
    examples: &Examples,
) -> Result<Vec<ActionScore>, LearnError> {
    let predicted = suggestions(sources, examples)?;
    let mut scores: Vec<ActionScore> = examples
        .actions
        .iter()
        .map(|a| ActionScore {
            action: a.clone(),
            suggested: 0,
            taken: 0,
            right: 0,
        })
        .collect();
    for (state, bits) in examples.states.iter().zip(predicted) {
        let n: u64 = state.counts.iter().map(|&c| c as u64).sum();
        for (a, score) in scores.iter_mut().enumerate() {
            let taken = state.counts[a] as u64;
            score.taken += taken;
            if bits & (1 << a) != 0 {
                score.suggested += n;
                score.right += taken;
            }
        }
    }
    Ok(scores)
}

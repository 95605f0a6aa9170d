//! [`Advisor`]: the feature map, the reasoner over π_ASP ∪ F_A, the mapping of `do(a)` atoms
//! to action ids, and exact answer reuse. Its [`Guidance`](srdqn_dqn::Guidance) implementation
//! is in `guidance.rs`.

use srdqn_asp::{Diagnostic, Outcome, PredId, Program, QueryError, Reasoner, Sym};
use srdqn_dqn::GuidanceStats;

use crate::diagnostics::action_notes;
use crate::memo::{Memo, memo_key_words};
use crate::timing::SampledClock;
use crate::{AdvisorError, Facts, FeatureMap, Mode, Signature};

/// The SR-DQN advisor: feature map, reasoner over π_ASP ∪ F_A, and the weights of Eq. 3.
pub struct Advisor<F: FeatureMap> {
    pub(crate) features: F,
    pub(crate) reasoner: Reasoner,
    pub(crate) do_pred: Option<PredId>,
    /// The feature map's per-action atom, when the rules read it: then one query per action
    /// (see [`FeatureMap`]'s "Per-action atoms").
    pub(crate) per_action: Option<PredId>,
    /// `do(c)` constant → action id.
    pub(crate) action_of: Vec<(Sym, usize)>,
    pub(crate) rho: f64,
    pub(crate) mode: Mode,
    pub(crate) rescale: crate::Rescale,
    /// A_π of the state last advised, as a bit set over action ids.
    pub(crate) suggested: u64,
    pub(crate) stats: GuidanceStats,
    /// The sampled clock of `advise` (see [`SampledClock`]).
    pub(crate) clock: SampledClock,
    /// The facts of the state last reasoned about.
    pub(crate) facts: Facts,
    /// The signature of the state last advised, when the feature map gives signatures.
    pub(crate) signature: Signature,
    /// Answers by signature or facts; `None` when memoisation is off.
    pub(crate) memo: Option<Memo>,
    /// The observation last advised in this episode, if `last_valid` (false after a reset):
    /// an unchanged observation — a bump into a wall, a toggle of nothing, about half of all
    /// steps — gets the same answer, found with one comparison.
    pub(crate) last_obs: Vec<u8>,
    pub(crate) last_valid: bool,
    /// What the rules do that is likely a mistake (see [`Advisor::diagnostics`]).
    pub(crate) notes: Vec<Diagnostic>,
}

/// `a == b`, in 8-byte words: inline, where a call to `memcmp` would touch one more page of
/// code per step.
fn same_bytes(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let (x, y) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail = x.remainder().iter().zip(y.remainder()).all(|(p, q)| p == q);
    let word = |c: &[u8]| u64::from_le_bytes(c.try_into().expect("8 bytes"));
    tail && x.zip(y).all(|(p, q)| word(p) == word(q))
}

impl<F: FeatureMap> Advisor<F> {
    /// Builds an advisor from rule `sources` (name, text), read as one program, for an
    /// environment with `spec`; `do(name)` suggests the action called `name`.
    pub fn new(
        mut features: F,
        sources: &[(&str, &str)],
        spec: &srdqn_env::EnvSpec,
        rho: f64,
        mode: Mode,
    ) -> Result<Advisor<F>, AdvisorError> {
        features.check(spec)?;
        let max_key = memo_key_words(&features);
        let action_names = &spec.action_names;
        if !(0.0..1.0).contains(&rho) {
            return Err(AdvisorError::Config(format!(
                "rho = {rho}: must be in [0, 1) (the weight of suggested actions)"
            )));
        }
        if action_names.len() > 64 {
            return Err(AdvisorError::Config("at most 64 actions".into()));
        }
        let static_facts = features.static_facts();
        let mut all: Vec<(&str, &str)> = sources.to_vec();
        if !static_facts.is_empty() {
            all.push(("<feature map: static facts>", &static_facts));
        }
        let program = Program::parse(&all)?;
        let mut reasoner = Reasoner::new(&program, features.inputs())?;
        features.bind(&mut reasoner)?;
        let do_pred = reasoner.predicate("do", 1);
        let per_action = features
            .per_action_atom()
            .filter(|name| reads_atom(&program, name))
            .and_then(|name| reasoner.predicate(name, 0));
        let notes = action_notes(&program, spec, sources.len().saturating_sub(1) as u32);
        let action_of = action_names
            .iter()
            .enumerate()
            .map(|(a, name)| (reasoner.constant(name), a))
            .collect();
        Ok(Advisor {
            features,
            reasoner,
            do_pred,
            per_action,
            action_of,
            rho,
            mode,
            rescale: crate::Rescale::Paper,
            suggested: 0,
            stats: GuidanceStats::default(),
            clock: SampledClock::default(),
            facts: Facts::default(),
            signature: Signature::default(),
            memo: Some(Memo::new(max_key)),
            last_obs: vec![0; spec.obs_len()],
            last_valid: false,
            notes,
        })
    }

    /// Chooses SR-Exploitation's rescaling ([`crate::Rescale`]; the paper's by default).
    pub fn set_rescale(&mut self, rescale: crate::Rescale) {
        self.rescale = rescale;
    }

    /// Turns answer reuse on (the default) or off: the memo by signature or facts and the
    /// reuse of the previous answer for an unchanged observation. Off, every step runs the
    /// reasoner, so [`Advisor::reasoner`] always shows the last state's facts and answer.
    pub fn set_memo(&mut self, on: bool) {
        let max_key = memo_key_words(&self.features);
        self.memo = on.then(|| Memo::new(max_key));
    }

    /// Memo hits and misses so far.
    pub fn memo_stats(&self) -> (u64, u64) {
        self.memo.as_ref().map_or((0, 0), |m| (m.hits, m.misses))
    }

    /// A_π of the state last advised: the suggested action ids, ascending.
    pub fn suggested(&self) -> impl Iterator<Item = usize> + '_ {
        (0..64).filter(|a| self.suggested & (1 << a) != 0)
    }

    /// The ground rules that fired for the state last reasoned over, with their bindings
    /// (the reasoner's own record: [`srdqn_asp::Reasoner::fired`]). With the memo on, that
    /// may be an earlier state (see [`Advisor::set_memo`]). Allocates: for explanations.
    pub fn fired_rules(&mut self) -> Vec<srdqn_asp::FiredRule> {
        self.reasoner.fired()
    }

    /// Infos on the rules, as clingo gives them: body atoms that nothing defines (neither a
    /// rule nor the feature map: often a typo), `do(c)` heads that name no action, and a
    /// program that derives no `do/1` at all. None of them stops the advisor.
    pub fn diagnostics(&self) -> impl Iterator<Item = &Diagnostic> + '_ {
        self.reasoner.infos().iter().chain(&self.notes)
    }

    /// The feature map.
    pub fn features(&self) -> &F {
        &self.features
    }

    /// The facts of the state last reasoned about: with the memo off, the state last advised;
    /// with it on, possibly an earlier one (a memoised state's facts need not be written).
    pub fn facts(&self) -> &Facts {
        &self.facts
    }

    /// The reasoner, after the last query (its facts and answer set, for explanations).
    pub fn reasoner(&self) -> &Reasoner {
        &self.reasoner
    }

    /// The weight w_a of Eq. 3.
    pub(crate) fn weight(&self, a: usize) -> f64 {
        if self.suggested & (1 << a) != 0 {
            self.rho
        } else {
            1.0 - self.rho
        }
    }

    /// Whether `obs` is the observation advised just before in this episode (its answer is
    /// then the current one). Only with answer reuse on.
    pub(crate) fn unchanged(&self, obs: &[u8]) -> bool {
        self.memo.is_some()
            && self.last_valid
            && self.features.facts_follow_obs()
            && same_bytes(&self.last_obs, obs)
    }

    /// Remembers `obs` as the observation last advised, with its answer.
    pub(crate) fn remember(&mut self, obs: &[u8], answer: u64) {
        self.suggested = answer;
        self.last_obs.copy_from_slice(obs);
        self.last_valid = true;
    }

    /// A_π of `obs`, as a bit set: from the memo when its key is there, else by the reasoner
    /// (and then memoised). The feature map's calls follow [`FeatureMap`]'s documented order.
    pub(crate) fn answer(&mut self, obs: &[u8]) -> u64 {
        let Some(memo) = self.memo.as_mut() else {
            self.write_facts(obs);
            return self.reason();
        };
        self.signature.clear();
        if self.features.signature(obs, &mut self.signature) {
            let slot = Memo::slot(self.signature.hash);
            if let Some(answer) = memo.get(slot, &self.signature.words) {
                return answer;
            }
            self.write_facts(obs);
            let answer = self.reason();
            if let Some(memo) = &mut self.memo {
                memo.put(slot, &self.signature.words, answer);
            }
            answer
        } else {
            self.write_facts(obs);
            let slot = Memo::slot(self.facts.hash);
            let memo = self.memo.as_mut().expect("memo on");
            if let Some(answer) = memo.get(slot, &self.facts.words) {
                return answer;
            }
            let answer = self.reason();
            if let Some(memo) = &mut self.memo {
                memo.put(slot, &self.facts.words, answer);
            }
            answer
        }
    }

    fn write_facts(&mut self, obs: &[u8]) {
        self.facts.clear();
        self.features
            .write_interning(obs, &mut self.facts, self.reasoner.symbols_mut());
    }

    /// A_π of the facts written last, by the reasoner. An unsatisfiable program suggests
    /// nothing, and so does a refused query (more facts than the reasoner's limits).
    fn reason(&mut self) -> u64 {
        self.query().unwrap_or(0)
    }

    fn query(&mut self) -> Result<u64, QueryError> {
        if let Some(atom) = self.per_action {
            return self.query_per_action(atom);
        }
        let mut suggested = 0u64;
        self.reasoner.clear_inputs();
        for (pred, args) in self.facts.iter() {
            self.reasoner.add_fact(pred, args)?;
        }
        if self.reasoner.solve() == Outcome::Satisfiable
            && let Some(do_pred) = self.do_pred
        {
            for atom in self.reasoner.atoms(do_pred) {
                if let Some(&(_, a)) = self.action_of.iter().find(|(s, _)| *s == atom[0]) {
                    suggested |= 1 << a;
                }
            }
        }
        Ok(suggested)
    }

    /// A_π with a per-action atom: one query per action `a`, the facts plus `atom` when it
    /// holds for `a`; `a` is suggested when its query derives `do(a)`.
    fn query_per_action(&mut self, atom: PredId) -> Result<u64, QueryError> {
        let mut suggested = 0u64;
        let Some(do_pred) = self.do_pred else {
            return Ok(0);
        };
        for &(sym, a) in &self.action_of {
            self.reasoner.clear_inputs();
            for (pred, args) in self.facts.iter() {
                self.reasoner.add_fact(pred, args)?;
            }
            if self.features.per_action_holds(a) {
                self.reasoner.add_fact(atom, &[])?;
            }
            if self.reasoner.solve() == Outcome::Satisfiable
                && self.reasoner.atoms(do_pred).any(|args| args[0] == sym)
            {
                suggested |= 1 << a;
            }
        }
        Ok(suggested)
    }
}

/// Whether a rule body of `program` reads the 0-ary atom `name`.
fn reads_atom(program: &Program, name: &str) -> bool {
    use srdqn_asp::ast::{Literal, Statement};
    program.ast().statements.iter().any(|s| match s {
        Statement::Rule(rule) => rule.body.iter().any(|l| match l {
            Literal::Pos(a) | Literal::Neg(a) => a.name == name && a.args.is_empty(),
            Literal::Cmp { .. } => false,
        }),
        _ => false,
    })
}

//! SR-DQN's symbolic advisor: the state's facts, a partial policy in ASP, and the actions it
//! entails, turned into guidance for DQN (paper §4, Algorithms 2 and 3, Eq. 3).
//!
//! **What it is for.** An [`Advisor`] joins three parts:
//! * a feature map F_F ([`FeatureMap`]; [`DoorKeyFeatures`], [`OfficeFeatures`]) that writes the
//!   ground facts of the current observation into the reasoner as symbol ids — no strings per
//!   step;
//! * rule files read by [`srdqn_asp`]: the partial policy π_ASP (high-level actions such as
//!   `pickup(X)`, `open(X)`, `goto(X)`) and the action map F_A (`do(Action)` atoms naming
//!   primitive actions, shipped under `rules/`);
//! * the mapping F_A⁻¹ from `do(a)` atoms to the environment's action ids, giving A_π.
//!
//! It implements [`srdqn_dqn::Guidance`]: SR-Exploration draws with weights w_a = ρ for a ∈ A_π
//! and 1 − ρ otherwise (normalised; uniform when A_π is empty); SR-Exploitation rescales
//! Q'(a) = Q(a)·(1 + ε·w_a) with the same, unnormalised, w_a before the argmax.
//!
//! **What it is not for.** It does not learn and does not parse configuration; the DQN loop
//! and the command line own those. Rules are plain ASP that clingo also accepts.
//!
//! **Answer reuse (exact).** Asked every env step, the advisor must cost little next to a DQN
//! step (~15 µs). An unchanged observation (about half of all steps) reuses the previous
//! answer; otherwise a direct-mapped memo answers by a key that determines the facts — the
//! feature map's [`FeatureMap::signature`] (DoorKey: one word per object in view) or the
//! [`Facts`] themselves — and the reasoner runs only for keys not in it (about 1 step in 60
//! on DoorKey-8x8 with 2 keys). [`Advisor::set_memo`] turns this off.
//!
//! **Choice and caveat (Eq. 3).** w_a is not normalised in exploitation, so with an empty A_π
//! every Q-value is scaled by the same 1 + ε(1 − ρ) and the greedy action is unchanged. The
//! rescaling multiplies: for a negative Q(a), a factor above 1 *lowers* the value, so advice
//! favours suggested actions only where Q is positive (as in the paper's formula).
//!
//! # Example
//!
//! ```
//! use srdqn_advisor::{Advisor, DoorKeyFeatures, Mode};
//! use srdqn_dqn::Guidance;
//! use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment};
//!
//! let env = DoorKey::new(DoorKeyConfig { size: 5, actions: ActionSet::Paper, ..Default::default() }).unwrap();
//! let rules = [
//!     ("policy.lp", srdqn_advisor::rules::DOORKEY_POLICY),
//!     ("action_map.lp", srdqn_advisor::rules::DOORKEY_ACTION_MAP),
//! ];
//! let mut advisor = Advisor::new(DoorKeyFeatures::new(), &rules, env.spec(), 0.8, Mode::Both).unwrap();
//! let mut obs = vec![0u8; env.spec().obs_len()];
//! let mut env = env;
//! env.reset(Some(1), &mut obs);
//! advisor.on_reset(&obs);
//! advisor.advise(&obs);
//! let names: Vec<_> = advisor.suggested().map(|a| env.spec().action_names[a]).collect();
//! // Seed 1: the agent faces a wall; the matching key lies level with it, to its right.
//! assert_eq!(names, ["right"]);
//! ```

#![forbid(unsafe_code)]

mod doorkey;
mod officeworld;
pub mod rules;

use std::time::Instant;

pub use doorkey::DoorKeyFeatures;
pub use officeworld::OfficeFeatures;
use srdqn_asp::ast::{Statement, Term};
use srdqn_asp::{Diagnostic, Outcome, Pos, PredId, Program, QueryError, Reasoner, Severity, Sym};
use srdqn_dqn::{Guidance, GuidanceStats};

/// Which of SR-DQN's two mechanisms are on (the paper's ablation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// SR-Exploration and SR-Exploitation: SR-DQN.
    #[default]
    Both,
    /// SR-Exploration only.
    Exploration,
    /// SR-Exploitation only.
    Exploitation,
    /// Neither: plain DQN (the advisor is not consulted).
    None,
    /// Consulted and logged (advised and followed shares, time) but never acted on: the agent
    /// is plain DQN, step for step, so this measures the symbolic overhead alone and how often
    /// DQN's own choices agree with the rules.
    Observe,
}

impl Mode {
    /// Every mode, in the order configuration errors list them.
    pub const ALL: [Mode; 5] = [
        Mode::Both,
        Mode::Exploration,
        Mode::Exploitation,
        Mode::None,
        Mode::Observe,
    ];

    /// The mode's name in configuration files: `both`, `exploration`, `exploitation`, `none`
    /// or `observe` (the one place these names are written).
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Both => "both",
            Mode::Exploration => "exploration",
            Mode::Exploitation => "exploitation",
            Mode::None => "none",
            Mode::Observe => "observe",
        }
    }

    /// The mode called `name` ([`Mode::name`]).
    pub fn from_name(name: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.name() == name)
    }

    fn explores(self) -> bool {
        matches!(self, Mode::Both | Mode::Exploration)
    }

    fn exploits(self) -> bool {
        matches!(self, Mode::Both | Mode::Exploitation)
    }
}

impl serde::Serialize for Mode {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Mode {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Mode, D::Error> {
        const NAMES: [&str; 5] = [
            Mode::ALL[0].name(),
            Mode::ALL[1].name(),
            Mode::ALL[2].name(),
            Mode::ALL[3].name(),
            Mode::ALL[4].name(),
        ];
        let name = String::deserialize(d)?;
        Mode::from_name(&name).ok_or_else(|| serde::de::Error::unknown_variant(&name, &NAMES))
    }
}

/// Why an advisor could not be built or consulted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AdvisorError {
    /// A rule file is invalid (the message names file, line and column).
    #[error("{0}")]
    Rules(#[from] srdqn_asp::Error),
    /// A query was refused.
    #[error("query: {0}")]
    Query(#[from] QueryError),
    /// A setting is out of range or does not fit the environment.
    #[error("{0}")]
    Config(String),
}

/// The feature map F_F of one domain: observation → ground facts, as symbol ids.
pub trait FeatureMap {
    /// The per-query input predicates it writes (name, arity).
    fn inputs(&self) -> &'static [(&'static str, usize)];
    /// Facts that hold in every state (for example, the objects of a fixed map), added to the
    /// program once.
    fn static_facts(&self) -> String {
        String::new()
    }
    /// Checks that the environment's observations are what this map reads.
    fn check(&self, spec: &srdqn_env::EnvSpec) -> Result<(), AdvisorError>;
    /// Looks up its predicates and interns its constants in the built reasoner.
    fn bind(&mut self, reasoner: &mut Reasoner) -> Result<(), AdvisorError>;
    /// A new episode starts (forget episode memory).
    fn reset(&mut self);
    /// The most words the facts of one state take (a fact is one word plus one per
    /// argument), or a bound that covers the usual states: the answer memo keeps the answers
    /// of states up to this size, and reasons afresh for larger ones.
    fn max_facts_words(&self) -> usize {
        61
    }
    /// Writes the facts of `obs` into `facts` (cleared before), updating any episode memory
    /// (DoorKey: whether a door has been seen open). The answer is a function of these facts
    /// alone. Seeing the same observation twice in a row must leave the memory as seeing it
    /// once did: the advisor reuses the previous answer for an unchanged observation without
    /// calling `write`.
    fn write(&mut self, obs: &[u8], facts: &mut Facts);
    /// Optionally, a short key that determines exactly the facts `write` would give for `obs`
    /// (with the episode memory), written into `key` (cleared before) with the same update of
    /// the memory as `write`. The answer memo is then keyed by it, and `write` runs only for
    /// states not in the memo, right after `signature` on the same observation (so the memory
    /// update must be idempotent). `false` (the default): no signature, the facts are the key.
    fn signature(&mut self, _obs: &[u8], _key: &mut Signature) -> bool {
        false
    }
    /// The most words a [`FeatureMap::signature`] takes (0: no signatures); with signatures
    /// the memo keeps keys up to this size (as `max_facts_words` without).
    fn max_signature_words(&self) -> usize {
        0
    }
}

/// A feature map's short key of a state (see [`FeatureMap::signature`]).
#[derive(Clone, Debug, Default)]
pub struct Signature {
    words: Vec<u32>,
    hash: u64,
}

impl Signature {
    /// Appends a word.
    pub fn push(&mut self, word: u32) {
        self.words.push(word);
        self.hash = mix(self.hash, word as u64);
    }

    /// Removes every word.
    pub fn clear(&mut self) {
        self.words.clear();
        self.hash = 0;
    }

    /// The words, in order.
    pub fn words(&self) -> &[u32] {
        &self.words
    }
}

/// The longest memo key kept: signatures when the feature map gives them, else facts.
fn memo_key_words(features: &impl FeatureMap) -> usize {
    match features.max_signature_words() {
        0 => features.max_facts_words(),
        n => n,
    }
}

/// One step of the memo keys' FxHash-style hash.
fn mix(hash: u64, word: u64) -> u64 {
    (hash.rotate_left(5) ^ word).wrapping_mul(0x517c_c1b7_2722_0a95)
}

/// The finished hash of a key: its top bits pick the memo slot.
fn finish(hash: u64) -> u64 {
    (hash ^ hash >> 32).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

/// A word of a memo key.
trait KeyWord: Copy {
    fn word(self) -> u32;
}

impl KeyWord for u32 {
    fn word(self) -> u32 {
        self
    }
}

impl KeyWord for Sym {
    fn word(self) -> u32 {
        self.0
    }
}

/// The ground facts of one state, as a feature map writes them: one flat list of words, per
/// fact a header (predicate id and arity) and then its arguments. It is what the answer memo
/// is keyed by: the reasoner's answer depends on these facts and nothing else.
#[derive(Clone, Debug, Default)]
pub struct Facts {
    words: Vec<Sym>,
    /// A hash of `words`, kept as they are added (its chain of multiplications then overlaps
    /// the feature map's own work).
    hash: u64,
}

/// Arity bits of a fact header (the predicate id takes the bits above).
const ARITY_BITS: u32 = 8;

impl Facts {
    /// Adds `pred(args)`; nothing when `pred` is `None` (a predicate no rule mentions).
    pub fn add(&mut self, pred: Option<PredId>, args: &[Sym]) {
        if let Some(p) = pred {
            debug_assert!(args.len() < 1 << ARITY_BITS);
            let header = p.0 << ARITY_BITS | args.len() as u32;
            self.words.push(Sym(header));
            self.words.extend_from_slice(args);
            self.hash = mix(self.hash, header as u64);
            for a in args {
                self.hash = mix(self.hash, a.0 as u64);
            }
        }
    }

    /// Removes every fact.
    pub fn clear(&mut self) {
        self.words.clear();
        self.hash = 0;
    }

    /// The number of facts.
    pub fn len(&self) -> usize {
        self.iter().count()
    }

    /// Whether there are no facts.
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// The facts, in the order added: (predicate, arguments).
    pub fn iter(&self) -> impl Iterator<Item = (PredId, &[Sym])> + '_ {
        let mut at = 0;
        std::iter::from_fn(move || {
            let header = self.words.get(at)?.0;
            let arity = (header & ((1 << ARITY_BITS) - 1)) as usize;
            let args = &self.words[at + 1..at + 1 + arity];
            at += 1 + arity;
            Some((PredId(header >> ARITY_BITS), args))
        })
    }
}

/// Slots of the answer memo (a direct-mapped cache: a new answer evicts the slot's old one).
const MEMO_SLOTS: usize = 1 << MEMO_BITS;
const MEMO_BITS: u32 = 12;
/// Words before the key in a memo record: `[key length + 1 (0: empty)][answer: 2 words]`.
const RECORD_HEADER: usize = 3;

/// A direct-mapped cache of A_π by a key that determines the state's facts: the feature map's
/// [`Signature`], or the [`Facts`] themselves. Each slot keeps the full key, so a hit is exact;
/// nothing is allocated after construction. Far fewer fact sets than
/// observations occur (objects out of reach and walls do not show in the facts), so a small
/// table that stays in cache answers almost every step.
struct Memo {
    /// Words per record, a multiple of 16 (64 bytes): the header and the longest key kept
    /// (`memo_key_words`). A lookup reads only the lines its key covers.
    record: usize,
    records: Vec<u32>,
    /// Where the records start in `records`: the first 64-byte boundary, so that a key of
    /// up to 13 words lies in one cache line and one of up to 29 in two.
    base: usize,
    hits: u64,
    misses: u64,
}

impl Memo {
    fn new(max_key: usize) -> Memo {
        let record = (RECORD_HEADER + max_key).next_multiple_of(16);
        let records = vec![0u32; record * MEMO_SLOTS + 16];
        let base = (records.as_ptr() as usize).next_multiple_of(64) - records.as_ptr() as usize;
        Memo {
            record,
            records,
            base: base / 4,
            hits: 0,
            misses: 0,
        }
    }

    fn slot(hash: u64) -> usize {
        // The top bits: a multiplicative hash mixes upwards.
        (finish(hash) >> (64 - MEMO_BITS)) as usize
    }

    /// The answer recorded for `key`, if any.
    fn get<W: KeyWord>(&mut self, slot: usize, key: &[W]) -> Option<u64> {
        let r = &self.records[self.base + slot * self.record..][..self.record];
        let found = r[0] as usize == key.len() + 1
            && key.len() <= self.record - RECORD_HEADER
            && r[RECORD_HEADER..RECORD_HEADER + key.len()]
                .iter()
                .zip(key)
                .all(|(a, b)| *a == b.word());
        if found {
            self.hits += 1;
            Some(r[1] as u64 | (r[2] as u64) << 32)
        } else {
            self.misses += 1;
            None
        }
    }

    fn put<W: KeyWord>(&mut self, slot: usize, key: &[W], answer: u64) {
        if key.len() > self.record - RECORD_HEADER {
            return; // too long to keep: such states are reasoned afresh
        }
        let r = &mut self.records[self.base + slot * self.record..][..self.record];
        r[0] = key.len() as u32 + 1;
        r[1] = answer as u32;
        r[2] = (answer >> 32) as u32;
        for (a, b) in r[RECORD_HEADER..].iter_mut().zip(key) {
            *a = b.word();
        }
    }
}

/// The SR-DQN advisor: feature map, reasoner over π_ASP ∪ F_A, and the weights of Eq. 3.
pub struct Advisor<F: FeatureMap> {
    features: F,
    reasoner: Reasoner,
    do_pred: Option<PredId>,
    /// `do(c)` constant → action id.
    action_of: Vec<(Sym, usize)>,
    rho: f64,
    mode: Mode,
    /// A_π of the state last advised, as a bit set over action ids.
    suggested: u64,
    stats: GuidanceStats,
    /// The advising time estimate not yet handed out by `take_stats` (see `advise`).
    nanos: i64,
    /// The facts of the state last reasoned about.
    facts: Facts,
    /// The signature of the state last advised, when the feature map gives signatures.
    signature: Signature,
    /// Answers by signature or facts; `None` when memoisation is off.
    memo: Option<Memo>,
    /// Steps advised so far (for the sampled timing).
    calls: u64,
    /// The observation last advised in this episode, if `last_valid` (false after a reset):
    /// an unchanged observation — a bump into a wall, a toggle of nothing, about half of all
    /// steps — gets the same answer, found with one comparison.
    last_obs: Vec<u8>,
    last_valid: bool,
    /// What the rules do that is likely a mistake (see [`Advisor::diagnostics`]).
    notes: Vec<Diagnostic>,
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

/// Infos for `do(c)` heads whose `c` names no action of the environment, and for a program
/// without any `do/1` head (reported at the start of source `last`, the action map).
fn action_notes(program: &Program, spec: &srdqn_env::EnvSpec, last: u32) -> Vec<Diagnostic> {
    let mut notes = Vec::new();
    let mut any = false;
    for statement in &program.ast().statements {
        let Statement::Rule(rule) = statement else {
            continue;
        };
        let Some(head) = rule
            .head
            .as_ref()
            .filter(|h| h.name == "do" && h.args.len() == 1)
        else {
            continue;
        };
        any = true;
        let named = match &head.args[0] {
            Term::Func(c, args) if args.is_empty() => Some(c.clone()),
            Term::Int(v) => Some(v.to_string()),
            Term::Str(v) => Some(format!("{v:?}")),
            _ => None, // a variable or term: its values show only at run time
        };
        if let Some(c) = named.filter(|c| !spec.action_names.iter().any(|a| a == c)) {
            notes.push(program.diag(
                Severity::Info,
                head.pos,
                format!(
                    "do({c}) names no action of {} ({}): it is never suggested",
                    spec.name,
                    spec.action_names.join(", ")
                ),
            ));
        }
    }
    if !any {
        let pos = Pos {
            file: last,
            line: 1,
            col: 1,
        };
        notes.push(program.diag(
            Severity::Info,
            pos,
            "no rule derives do/1: the advisor never suggests an action".into(),
        ));
    }
    notes
}

/// One advised step in this many is timed (see [`Guidance::advise`] for `Advisor`).
const TIME_EVERY: u64 = 64;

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
            action_of,
            rho,
            mode,
            suggested: 0,
            stats: GuidanceStats::default(),
            nanos: 0,
            facts: Facts::default(),
            signature: Signature::default(),
            memo: Some(Memo::new(max_key)),
            calls: 0,
            last_obs: vec![0; spec.obs_len()],
            last_valid: false,
            notes,
        })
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
    fn weight(&self, a: usize) -> f64 {
        if self.suggested & (1 << a) != 0 {
            self.rho
        } else {
            1.0 - self.rho
        }
    }

    /// Computes A_π from the facts; an unsatisfiable program suggests nothing.
    fn query(&mut self) -> Result<(), QueryError> {
        self.suggested = 0;
        self.reasoner.clear_inputs();
        for (pred, args) in self.facts.iter() {
            self.reasoner.add_fact(pred, args)?;
        }
        if self.reasoner.solve() == Outcome::Satisfiable
            && let Some(do_pred) = self.do_pred
        {
            for atom in self.reasoner.atoms(do_pred) {
                if let Some(&(_, a)) = self.action_of.iter().find(|(s, _)| *s == atom[0]) {
                    self.suggested |= 1 << a;
                }
            }
        }
        Ok(())
    }
}

impl<F: FeatureMap> Guidance for Advisor<F> {
    fn active(&self) -> bool {
        self.mode != Mode::None
    }

    fn on_reset(&mut self, _obs: &[u8]) {
        self.features.reset();
        self.last_valid = false;
    }

    fn advise(&mut self, obs: &[u8]) {
        // The clock costs tens of nanoseconds, a large part of a memoised step: time one step
        // in TIME_EVERY and count it TIME_EVERY times. A timed interval also holds part of
        // the two clock reads (~40 ns in training, where the clock's data are out of cache),
        // so another step in TIME_EVERY times an empty interval at the same place of the
        // loop, and that is subtracted: an unbiased estimate of the total.
        self.calls = self.calls.wrapping_add(1);
        if self.calls % TIME_EVERY == TIME_EVERY / 2 {
            let empty = Instant::now().elapsed().as_nanos() as i64;
            self.nanos -= empty * TIME_EVERY as i64;
        }
        let started = self.calls.is_multiple_of(TIME_EVERY).then(Instant::now);
        if !(self.memo.is_some() && self.last_valid && same_bytes(&self.last_obs, obs)) {
            self.signature.clear();
            let signed = self.memo.is_some() && self.features.signature(obs, &mut self.signature);
            if !signed {
                self.facts.clear();
                self.features.write(obs, &mut self.facts);
            }
            let cached = match &mut self.memo {
                Some(memo) if signed => {
                    let slot = Memo::slot(self.signature.hash);
                    memo.get(slot, &self.signature.words).ok_or(slot)
                }
                Some(memo) => {
                    let slot = Memo::slot(self.facts.hash);
                    memo.get(slot, &self.facts.words).ok_or(slot)
                }
                None => Err(usize::MAX),
            };
            match cached {
                Ok(answer) => self.suggested = answer,
                Err(slot) => {
                    if signed {
                        self.facts.clear();
                        self.features.write(obs, &mut self.facts);
                    }
                    // A refused query (more facts than the reasoner's limits) suggests nothing.
                    if self.query().is_err() {
                        self.suggested = 0;
                    }
                    if let Some(memo) = &mut self.memo {
                        if signed {
                            memo.put(slot, &self.signature.words, self.suggested);
                        } else {
                            memo.put(slot, &self.facts.words, self.suggested);
                        }
                    }
                }
            }
            self.last_obs.copy_from_slice(obs);
            self.last_valid = true;
        }
        if let Some(started) = started {
            self.nanos += started.elapsed().as_nanos() as i64 * TIME_EVERY as i64;
        }
        self.stats.advised_steps += (self.suggested != 0) as u64;
    }

    fn exploration_weights(&mut self, weights: &mut [f64]) -> bool {
        if !self.mode.explores() || self.suggested == 0 {
            return false;
        }
        for (a, w) in weights.iter_mut().enumerate() {
            *w = self.weight(a);
        }
        true
    }

    fn rescale_q(&mut self, epsilon: f64, q: &mut [f32]) {
        // With A_π empty every factor is the same: the argmax cannot change.
        if !self.mode.exploits() || self.suggested == 0 {
            return;
        }
        for (a, v) in q.iter_mut().enumerate() {
            *v *= (1.0 + epsilon * self.weight(a)) as f32;
        }
    }

    fn on_action(&mut self, action: usize, _explored: bool) {
        self.stats.followed_steps += (self.suggested & (1 << action) != 0) as u64;
    }

    fn take_stats(&mut self) -> GuidanceStats {
        // A negative balance (more clock subtracted than timed so far) is carried over.
        let nanos = self.nanos.max(0);
        self.nanos -= nanos;
        GuidanceStats {
            nanos: nanos as u64,
            ..std::mem::take(&mut self.stats)
        }
    }
}

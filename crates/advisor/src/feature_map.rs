//! The feature map F_F: observation → ground facts, and the contract the advisor relies on.

use srdqn_asp::{Reasoner, Symbols};

use crate::{AdvisorError, Facts, Signature};

/// The feature map F_F of one domain: observation → ground facts, as symbol ids.
///
/// # Call order
///
/// [`Advisor::new`](crate::Advisor::new) calls, once and in this order: [`check`] (refuse an
/// environment whose observations this map cannot read), [`max_signature_words`] and
/// [`max_facts_words`] (they size the memo; [`Advisor::set_memo`](crate::Advisor::set_memo)
/// reads them again, so they must not change), [`static_facts`] (added to the program text),
/// [`inputs`] (the reasoner is compiled with them), then [`bind`] (on the compiled reasoner).
///
/// Then, per episode: [`reset`] at the episode's start, and per advised step (each
/// [`Guidance::advise`](srdqn_dqn::Guidance::advise)) on the step's observation `obs`:
/// * nothing at all when `obs` is the observation advised just before in this episode (and
///   answer reuse is on): the previous answer is kept;
/// * else, with answer reuse on, [`signature`]; if it returns `true` and the memo has the
///   key, nothing more; on a memo miss, [`write`] on the same `obs` right after;
/// * else ([`signature`] returned `false`, or answer reuse off) [`write`] alone.
///
/// # Contract
///
/// * The answer must be a function of the facts [`write`] gives (nothing else enters the
///   reasoner), and a signature must determine those facts exactly: two states with the same
///   signature words must get the same facts. The memo's exactness rests on these two.
/// * Episode memory (DoorKey: whether a door has been seen open) may change in [`signature`]
///   and [`write`], the same way in both, and idempotently: `write` after `signature` on the
///   same `obs`, or the same `obs` seen twice in a row, must leave the memory as one call did.
/// * [`signature`] and [`write`] allocate nothing once their buffers have grown (the
///   advisor's step allocates nothing).
/// * A per-action atom ([`per_action_atom`]) must be a function of the facts [`write`] gave
///   last (OfficeWorld: `hittingDecoration` for move D holds exactly when `decoration(D)` is
///   among them), so the signature determines it too.
///
/// # Per-action atoms
///
/// A rule such as the paper's `goto(X) :- office(X), hasCoffee, not hittingDecoration.` reads
/// a property of *the move being considered* through an atom without a move argument. A
/// feature map may name one such 0-ary input ([`per_action_atom`]). When the program's rules
/// read it, the advisor answers a state with one query per action `a`: the state's facts,
/// plus the atom when [`per_action_holds`] says it holds for `a`; `a` is suggested when that
/// query derives `do(a)`. A program that never reads the atom is answered by one query, as
/// before.
///
/// [`inputs`]: FeatureMap::inputs
/// [`check`]: FeatureMap::check
/// [`static_facts`]: FeatureMap::static_facts
/// [`bind`]: FeatureMap::bind
/// [`reset`]: FeatureMap::reset
/// [`write`]: FeatureMap::write
/// [`signature`]: FeatureMap::signature
/// [`max_facts_words`]: FeatureMap::max_facts_words
/// [`max_signature_words`]: FeatureMap::max_signature_words
/// [`per_action_atom`]: FeatureMap::per_action_atom
/// [`per_action_holds`]: FeatureMap::per_action_holds
pub trait FeatureMap {
    /// The per-query input predicates it writes (name, arity); the reasoner is compiled with
    /// them.
    fn inputs(&self) -> &'static [(&'static str, usize)];
    /// Facts that hold in every state (for example, the objects of a fixed map), added to the
    /// program once, as ASP text.
    fn static_facts(&self) -> String {
        String::new()
    }
    /// Checks that the environment's observations are what this map reads.
    fn check(&self, spec: &srdqn_env::EnvSpec) -> Result<(), AdvisorError>;
    /// Looks up its predicates and interns its constants in the built reasoner (the ids
    /// [`FeatureMap::write`] then uses).
    fn bind(&mut self, reasoner: &mut Reasoner) -> Result<(), AdvisorError>;
    /// A new episode starts: forget episode memory.
    fn reset(&mut self);
    /// The most words the facts of one state take (a fact is one word plus one per
    /// argument), or a bound that covers the usual states: the answer memo keeps the answers
    /// of states up to this size, and reasons afresh for larger ones. Used only without
    /// signatures.
    fn max_facts_words(&self) -> usize {
        61
    }
    /// Writes the facts of `obs` into `facts` (cleared before), updating any episode memory.
    /// The answer is a function of these facts alone (see the trait's contract).
    fn write(&mut self, obs: &[u8], facts: &mut Facts);
    /// As [`FeatureMap::write`], with the reasoner's symbol table: for a map whose facts name
    /// constants first met at run time (a user's map, from Python), which it interns there.
    /// The advisor calls this one; the default is `write`.
    fn write_interning(&mut self, obs: &[u8], facts: &mut Facts, _symbols: &mut Symbols) {
        self.write(obs, facts);
    }
    /// Whether the facts are a function of the observation's bytes (and the episode memory)
    /// alone, so that an unchanged observation keeps its answer (the default). A map that
    /// reads more — Gymnasium's `info`, a part of the observation the bytes leave out —
    /// says `false`; the memo by facts stays exact either way.
    fn facts_follow_obs(&self) -> bool {
        true
    }
    /// Optionally, a short key that determines exactly the facts [`FeatureMap::write`] would
    /// give for `obs` (with the episode memory), written into `key` (cleared before), with
    /// the same update of the memory as `write`. The answer memo is then keyed by it.
    /// `false` (the default): no signature, the facts are the key.
    fn signature(&mut self, _obs: &[u8], _key: &mut Signature) -> bool {
        false
    }
    /// The most words a [`FeatureMap::signature`] takes (0: no signatures); with signatures
    /// the memo keeps keys up to this size (as `max_facts_words` without).
    fn max_signature_words(&self) -> usize {
        0
    }
    /// The name of a 0-ary input predicate whose truth depends on the action considered
    /// (see the trait's "Per-action atoms"); `None` (the default): there is none. It must be
    /// one of [`FeatureMap::inputs`], with arity 0.
    fn per_action_atom(&self) -> Option<&'static str> {
        None
    }
    /// Whether the per-action atom holds when action `action` is considered, in the state
    /// whose facts [`FeatureMap::write`] wrote last. Allocates nothing.
    fn per_action_holds(&self, _action: usize) -> bool {
        false
    }
}

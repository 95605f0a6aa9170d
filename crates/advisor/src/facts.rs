//! What a feature map writes: the [`Facts`] of a state, and optionally its short [`Signature`].
//! Both are flat word lists hashed as they grow; either one is the answer memo's key.

use srdqn_asp::{PredId, Reasoner, Sym};

/// A feature map's short key of a state (see [`FeatureMap::signature`](crate::FeatureMap::signature)).
#[derive(Clone, Debug, Default)]
pub struct Signature {
    pub(crate) words: Vec<u32>,
    pub(crate) hash: u64,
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

/// The ground facts of one state, as a feature map writes them: one flat list of words, per
/// fact a header (predicate id and arity) and then its arguments. It is what the answer memo
/// is keyed by: the reasoner's answer depends on these facts and nothing else.
#[derive(Clone, Debug, Default)]
pub struct Facts {
    pub(crate) words: Vec<Sym>,
    /// A hash of `words`, kept as they are added (its chain of multiplications then overlaps
    /// the feature map's own work).
    pub(crate) hash: u64,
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

    /// The facts as ASP atoms (`key(key_red)`), named by the symbols of `reasoner` (the one
    /// the feature map was bound to). Allocates: for traces and Python, not the step path.
    pub fn texts<'a>(&'a self, reasoner: &'a Reasoner) -> impl Iterator<Item = String> + 'a {
        self.iter().map(move |(pred, args)| {
            let (name, _) = reasoner.signature(pred);
            if args.is_empty() {
                name.to_string()
            } else {
                let args: Vec<String> = args
                    .iter()
                    .map(|&s| reasoner.symbols().display(s).to_string())
                    .collect();
                format!("{name}({})", args.join(","))
            }
        })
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

/// One step of the memo keys' FxHash-style hash.
pub(crate) fn mix(hash: u64, word: u64) -> u64 {
    (hash.rotate_left(5) ^ word).wrapping_mul(0x517c_c1b7_2722_0a95)
}

/// The finished hash of a key: its top bits pick the memo slot.
pub(crate) fn finish(hash: u64) -> u64 {
    (hash ^ hash >> 32).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

/// A word of a memo key.
pub(crate) trait KeyWord: Copy {
    /// The word.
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

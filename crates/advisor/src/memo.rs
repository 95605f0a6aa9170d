//! Exact answer reuse: a direct-mapped memo of A_π keyed by a [`Signature`](crate::Signature) or the
//! [`Facts`](crate::Facts).

use crate::facts::{KeyWord, finish};
use crate::feature_map::FeatureMap;

/// The longest memo key kept: signatures when the feature map gives them, else facts.
pub(crate) fn memo_key_words(features: &impl FeatureMap) -> usize {
    match features.max_signature_words() {
        0 => features.max_facts_words(),
        n => n,
    }
}

/// Slots of the answer memo (a direct-mapped cache: a new answer evicts the slot's old one).
const MEMO_SLOTS: usize = 1 << MEMO_BITS;
const MEMO_BITS: u32 = 12;
/// Words before the key in a memo record: `[key length + 1 (0: empty)][answer: 2 words]`.
const RECORD_HEADER: usize = 3;

/// A direct-mapped cache of A_π by a key that determines the state's facts: the feature map's
/// [`Signature`](crate::Signature), or the [`Facts`](crate::Facts) themselves. Each slot keeps the full key, so a hit is exact;
/// nothing is allocated after construction. Far fewer fact sets than
/// observations occur (objects out of reach and walls do not show in the facts), so a small
/// table that stays in cache answers almost every step.
pub(crate) struct Memo {
    /// Words per record, a multiple of 16 (64 bytes): the header and the longest key kept
    /// (`memo_key_words`). A lookup reads only the lines its key covers.
    record: usize,
    records: Vec<u32>,
    /// Where the records start in `records`: the first 64-byte boundary, so that a key of
    /// up to 13 words lies in one cache line and one of up to 29 in two.
    base: usize,
    pub(crate) hits: u64,
    pub(crate) misses: u64,
}

impl Memo {
    pub(crate) fn new(max_key: usize) -> Memo {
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

    pub(crate) fn slot(hash: u64) -> usize {
        // The top bits: a multiplicative hash mixes upwards.
        (finish(hash) >> (64 - MEMO_BITS)) as usize
    }

    /// The answer recorded for `key`, if any.
    pub(crate) fn get<W: KeyWord>(&mut self, slot: usize, key: &[W]) -> Option<u64> {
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

    pub(crate) fn put<W: KeyWord>(&mut self, slot: usize, key: &[W], answer: u64) {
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

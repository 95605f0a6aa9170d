//! The tuples of one predicate, stored flat, with the three regions of semi-naive evaluation.

use crate::symbol::Sym;

/// Tuples of one predicate, in insertion order, without duplicates.
///
/// # Semi-naive lifecycle
///
/// Rows are only ever appended, so the regions of semi-naive evaluation are index ranges:
///
/// ```text
///   0 ........ stable ........ recent ........ len
///   | stable: seen by  | recent: new in  | to add: derived
///   | earlier rounds   | the last round  | in this round
/// ```
///
/// 1. Before a stratum, everything already present is *recent* (`stable = 0, recent = len`).
/// 2. During a round, rules read `stable`, `recent` or both (`full = 0..recent`) and append
///    derived tuples past `recent`; duplicates are refused on insertion.
/// 3. After the round, [`Relation::advance`] makes recent tuples stable and the new ones recent.
///    The stratum is complete when no relation has recent tuples.
///
/// Per query the relation is truncated back to its program facts plus the inputs.
/// Small relations are searched linearly; from [`LINEAR`] rows on a hash table over the rows
/// answers membership, and each column index (see [`ColIndex`]) that a join plan asked for
/// lists the rows with given values in some columns.
#[derive(Clone, Debug)]
pub(crate) struct Relation {
    pub arity: usize,
    rows: Vec<Sym>,
    len: usize,
    /// Rows that are program facts (kept across queries).
    pub base_len: usize,
    /// Rows that are program facts or per-query inputs.
    pub input_len: usize,
    pub stable: usize,
    pub recent: usize,
    /// Open-addressing table of row index + 1 (0 empty); used when `indexed`.
    table: Vec<u32>,
    indexed: bool,
    /// Indexes on column subsets, maintained while `indexed`.
    indexes: Vec<ColIndex>,
}

/// Rows by the values of some columns: a hash table of chains through the rows.
///
/// `heads[h]` is the last row (+1, 0 for none) whose key hashes to bucket `h`, and `next[r]`
/// the row before `r` in the same bucket, so a lookup walks one bucket, newest row first.
/// Rows appended while a walk is under way are not met; a rebuild keeps every walk complete,
/// as a row's chain always goes on through all earlier rows of its bucket.
#[derive(Clone, Debug)]
struct ColIndex {
    cols: Box<[usize]>,
    heads: Vec<u32>,
    next: Vec<u32>,
}

/// Up to this many rows, membership is a linear scan.
pub(crate) const LINEAR: usize = 16;

/// Which rows of a relation a scan reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Range {
    /// `0..recent`: everything known at the start of the round.
    Full,
    /// `0..stable`: known before the last round.
    Stable,
    /// `stable..recent`: new in the last round (the delta).
    Recent,
}

fn hash(t: &[Sym]) -> u64 {
    hash_iter(t.iter().copied())
}

/// The hash of a tuple or key, value by value.
pub(crate) fn hash_iter(t: impl Iterator<Item = Sym>) -> u64 {
    t.fold(0x9e37_79b9_7f4a_7c15u64, |h, s| {
        (h.rotate_left(5) ^ s.0 as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95)
    })
}

impl Relation {
    pub fn new(arity: usize) -> Self {
        Relation {
            arity,
            rows: Vec::new(),
            len: 0,
            base_len: 0,
            input_len: 0,
            stable: 0,
            recent: 0,
            table: Vec::new(),
            indexed: false,
            indexes: Vec::new(),
        }
    }

    /// Adds an index on `cols` and returns its number.
    pub fn add_index(&mut self, cols: &[usize]) -> u32 {
        self.indexes.push(ColIndex {
            cols: cols.into(),
            heads: Vec::new(),
            next: Vec::new(),
        });
        self.indexed = false;
        if self.len > LINEAR {
            self.rebuild();
        }
        (self.indexes.len() - 1) as u32
    }

    /// Whether lookups through indexes are available (the relation is large enough).
    pub fn indexed(&self) -> bool {
        self.indexed
    }

    /// The last row (+1, 0 for none) of index `ix`'s bucket for a key hashing to `h`.
    pub fn chain_head(&self, ix: u32, h: u64) -> u32 {
        let x = &self.indexes[ix as usize];
        x.heads[h as usize & (x.heads.len() - 1)]
    }

    /// The row before `row` (+1, 0 for none) in its bucket of index `ix`.
    pub fn chain_next(&self, ix: u32, row: usize) -> u32 {
        self.indexes[ix as usize].next[row]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn row(&self, i: usize) -> &[Sym] {
        &self.rows[i * self.arity..(i + 1) * self.arity]
    }

    /// The row indices a scan over `r` reads.
    pub fn range(&self, r: Range) -> (usize, usize) {
        match r {
            Range::Full => (0, self.recent),
            Range::Stable => (0, self.stable),
            Range::Recent => (self.stable, self.recent),
        }
    }

    pub fn contains(&self, t: &[Sym]) -> bool {
        if self.arity == 0 {
            return self.len > 0;
        }
        if !self.indexed {
            // Element-wise loops: cheaper than a slice comparison (memcmp) per row.
            return match *t {
                [a] => self.rows.contains(&a),
                [a, b] => self.rows.chunks_exact(2).any(|r| r[0] == a && r[1] == b),
                _ => self
                    .rows
                    .chunks_exact(self.arity)
                    .any(|r| r.iter().zip(t).all(|(x, y)| x == y)),
            };
        }
        let mask = self.table.len() - 1;
        let mut i = hash(t) as usize & mask;
        loop {
            match self.table[i] {
                0 => return false,
                k if self.row(k as usize - 1) == t => return true,
                _ => i = (i + 1) & mask,
            }
        }
    }

    /// Appends `t` unless present; returns whether it was new.
    pub fn insert(&mut self, t: &[Sym]) -> bool {
        debug_assert_eq!(t.len(), self.arity);
        if self.contains(t) {
            return false;
        }
        match *t {
            [a] => self.rows.push(a),
            _ => self.rows.extend_from_slice(t),
        }
        self.len += 1;
        if self.indexed {
            if self.len * 2 > self.table.len() {
                self.rebuild();
            } else {
                self.place(self.len - 1);
            }
        } else if self.len > LINEAR && self.arity > 0 {
            self.rebuild();
        }
        true
    }

    fn place(&mut self, row: usize) {
        let mask = self.table.len() - 1;
        let mut i = hash(self.row(row)) as usize & mask;
        while self.table[i] != 0 {
            i = (i + 1) & mask;
        }
        self.table[i] = row as u32 + 1;
        let (rows, arity) = (&self.rows, self.arity);
        for x in &mut self.indexes {
            let tuple = &rows[row * arity..(row + 1) * arity];
            let b = hash_iter(x.cols.iter().map(|&c| tuple[c])) as usize & (x.heads.len() - 1);
            if x.next.len() <= row {
                x.next.resize(row + 1, 0);
            }
            x.next[row] = x.heads[b];
            x.heads[b] = row as u32 + 1;
        }
    }

    fn rebuild(&mut self) {
        let cap = (self.len * 2).next_power_of_two().max(64);
        if self.table.len() < cap {
            self.table.resize(cap, 0);
        }
        self.table.iter_mut().for_each(|s| *s = 0);
        for x in &mut self.indexes {
            if x.heads.len() < cap {
                x.heads.resize(cap, 0);
            }
            x.heads.iter_mut().for_each(|s| *s = 0);
        }
        self.indexed = true;
        for r in 0..self.len {
            self.place(r);
        }
    }

    /// Keeps the first `n` rows.
    pub fn truncate(&mut self, n: usize) {
        if n >= self.len {
            return;
        }
        self.rows.truncate(n * self.arity);
        self.len = n;
        if self.indexed {
            if n > LINEAR {
                self.rebuild();
            } else {
                self.indexed = false;
            }
        }
        self.stable = self.stable.min(n);
        self.recent = self.recent.min(n);
    }

    /// Ends a round: recent rows become stable, rows added in the round become recent.
    /// Returns whether there are recent rows (the stratum must go on).
    pub fn advance(&mut self) -> bool {
        self.stable = self.recent;
        self.recent = self.len;
        self.stable < self.recent
    }

    /// Marks every row stable and recent-complete (a finished relation: `full` is all rows).
    pub fn settle(&mut self) {
        self.stable = self.len;
        self.recent = self.len;
    }

    /// Marks every row recent (start of a stratum).
    pub fn start(&mut self) {
        self.stable = 0;
        self.recent = self.len;
    }
}

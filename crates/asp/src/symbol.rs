//! Interned ground terms ("symbols"): each distinct ground term gets one `u32` id, so equal
//! terms have equal ids, and [`Symbols::cmp`] implements clingo's total order of terms.

use std::cmp::Ordering;
use std::fmt;

/// An interned ground term. Two `Sym`s from the same [`Symbols`] are equal iff the terms are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Sym(pub u32);

/// What a symbol is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Entry {
    Int(i32),
    /// A constant: name id, negative sign (`-a`).
    Id(u32, bool),
    /// A quoted string: text id.
    Str(u32),
    /// A function term or tuple (name "" ): name id, sign, start and length of args in `args`.
    Func(u32, bool, u32, u32),
}

/// The view of a symbol handed out to callers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymbolRef<'a> {
    /// An integer.
    Int(i32),
    /// A constant `c` (or `-c` when `negative`).
    Id {
        /// Name.
        name: &'a str,
        /// Printed with a leading `-`.
        negative: bool,
    },
    /// A quoted string's content.
    Str(&'a str),
    /// A function term `f(args)`, a tuple when `name` is empty.
    Func {
        /// Name (empty for tuples).
        name: &'a str,
        /// Printed with a leading `-`.
        negative: bool,
        /// Arguments.
        args: &'a [Sym],
    },
}

/// The symbol table: strings and ground terms, each stored once.
///
/// Lookups never allocate: ids are found through an open-addressing table over `entries`.
/// Interning a term that is new allocates (amortised), so in steady state, when the same terms
/// recur, no allocation happens.
#[derive(Clone, Debug, Default)]
pub struct Symbols {
    names: Vec<Box<str>>,
    name_slots: Vec<u32>,
    entries: Vec<Entry>,
    args: Vec<Sym>,
    slots: Vec<u32>,
}

const EMPTY: u32 = u32::MAX;

fn mix(h: u64, v: u64) -> u64 {
    (h.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95)
}

fn hash_str(s: &str) -> u64 {
    s.bytes()
        .fold(0xcbf2_9ce4_8422_2325, |h, b| mix(h, b as u64))
}

impl Symbols {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of distinct symbols.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when no symbol was interned.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Interns a name (of a constant, function or string) and returns its id.
    pub(crate) fn name(&mut self, s: &str) -> u32 {
        if let Some(id) = self.find_name(s) {
            return id;
        }
        if (self.names.len() + 1) * 2 > self.name_slots.len() {
            let cap = (self.name_slots.len() * 2).max(16);
            self.name_slots = vec![EMPTY; cap];
            for i in 0..self.names.len() {
                let h = hash_str(&self.names[i]);
                Self::place(&mut self.name_slots, h, i as u32);
            }
        }
        let id = self.names.len() as u32;
        self.names.push(s.into());
        Self::place(&mut self.name_slots, hash_str(s), id);
        id
    }

    /// The text of an interned name.
    pub(crate) fn name_str(&self, id: u32) -> &str {
        self.names.get(id as usize).map_or("", |s| s)
    }

    /// The id of a name if it was interned.
    pub(crate) fn find_name(&self, s: &str) -> Option<u32> {
        if self.name_slots.is_empty() {
            return None;
        }
        let mask = self.name_slots.len() - 1;
        let mut i = hash_str(s) as usize & mask;
        loop {
            match self.name_slots[i] {
                EMPTY => return None,
                id if &*self.names[id as usize] == s => return Some(id),
                _ => i = (i + 1) & mask,
            }
        }
    }

    fn place(slots: &mut [u32], h: u64, id: u32) {
        let mask = slots.len() - 1;
        let mut i = h as usize & mask;
        while slots[i] != EMPTY {
            i = (i + 1) & mask;
        }
        slots[i] = id;
    }

    fn hash_entry(e: &Entry, args: &[Sym]) -> u64 {
        match *e {
            Entry::Int(v) => mix(1, v as u32 as u64),
            Entry::Id(n, s) => mix(mix(2, n as u64), s as u64),
            Entry::Str(n) => mix(3, n as u64),
            Entry::Func(n, s, _, _) => args
                .iter()
                .fold(mix(mix(4, n as u64), s as u64), |h, a| mix(h, a.0 as u64)),
        }
    }

    fn same(&self, id: u32, e: &Entry, args: &[Sym]) -> bool {
        let have = self.entries[id as usize];
        match (have, *e) {
            (Entry::Func(n1, s1, st, len), Entry::Func(n2, s2, _, _)) => {
                n1 == n2 && s1 == s2 && &self.args[st as usize..(st + len) as usize] == args
            }
            (a, b) => a == b,
        }
    }

    fn intern(&mut self, e: Entry, args: &[Sym]) -> Sym {
        let h = Self::hash_entry(&e, args);
        if !self.slots.is_empty() {
            let mask = self.slots.len() - 1;
            let mut i = h as usize & mask;
            loop {
                match self.slots[i] {
                    EMPTY => break,
                    id if self.same(id, &e, args) => return Sym(id),
                    _ => i = (i + 1) & mask,
                }
            }
        }
        if (self.entries.len() + 1) * 2 > self.slots.len() {
            let cap = (self.slots.len() * 2).max(64);
            self.slots = vec![EMPTY; cap];
            for id in 0..self.entries.len() {
                let e = self.entries[id];
                let h = match e {
                    Entry::Func(_, _, st, len) => {
                        Self::hash_entry(&e, &self.args[st as usize..(st + len) as usize])
                    }
                    _ => Self::hash_entry(&e, &[]),
                };
                Self::place(&mut self.slots, h, id as u32);
            }
        }
        let e = match e {
            Entry::Func(n, s, _, _) => {
                let st = self.args.len() as u32;
                self.args.extend_from_slice(args);
                Entry::Func(n, s, st, args.len() as u32)
            }
            e => e,
        };
        let id = self.entries.len() as u32;
        self.entries.push(e);
        Self::place(&mut self.slots, h, id);
        Sym(id)
    }

    /// The symbol of an integer.
    pub fn int(&mut self, v: i32) -> Sym {
        self.intern(Entry::Int(v), &[])
    }

    /// The symbol of a constant (`name` must be an identifier for clingo to print it back).
    pub fn constant(&mut self, name: &str) -> Sym {
        let n = self.name(name);
        self.intern(Entry::Id(n, false), &[])
    }

    /// The symbol of a quoted string with content `s`.
    pub fn string(&mut self, s: &str) -> Sym {
        let n = self.name(s);
        self.intern(Entry::Str(n), &[])
    }

    /// The symbol of the function term `name(args)` (a constant when `args` is empty, a tuple
    /// when `name` is empty).
    pub fn function(&mut self, name: &str, args: &[Sym]) -> Sym {
        let n = self.name(name);
        self.function_id(n, false, args)
    }

    pub(crate) fn function_id(&mut self, name: u32, negative: bool, args: &[Sym]) -> Sym {
        if args.is_empty() && !self.names[name as usize].is_empty() {
            self.intern(Entry::Id(name, negative), &[])
        } else {
            self.intern(Entry::Func(name, negative, 0, 0), args)
        }
    }

    /// Looks up the symbol of an integer without interning it.
    pub fn find_int(&self, v: i32) -> Option<Sym> {
        self.find(Entry::Int(v), &[])
    }

    /// Looks up a constant without interning it.
    pub fn find_constant(&self, name: &str) -> Option<Sym> {
        let n = self.find_name(name)?;
        self.find(Entry::Id(n, false), &[])
    }

    fn find(&self, e: Entry, args: &[Sym]) -> Option<Sym> {
        if self.slots.is_empty() {
            return None;
        }
        let mask = self.slots.len() - 1;
        let mut i = Self::hash_entry(&e, args) as usize & mask;
        loop {
            match self.slots[i] {
                EMPTY => return None,
                id if self.same(id, &e, args) => return Some(Sym(id)),
                _ => i = (i + 1) & mask,
            }
        }
    }

    /// What a symbol is. Panics-free for symbols of this table; others read as integer 0.
    pub fn get(&self, s: Sym) -> SymbolRef<'_> {
        match self
            .entries
            .get(s.0 as usize)
            .copied()
            .unwrap_or(Entry::Int(0))
        {
            Entry::Int(v) => SymbolRef::Int(v),
            Entry::Id(n, negative) => SymbolRef::Id {
                name: &self.names[n as usize],
                negative,
            },
            Entry::Str(n) => SymbolRef::Str(&self.names[n as usize]),
            Entry::Func(n, negative, st, len) => SymbolRef::Func {
                name: &self.names[n as usize],
                negative,
                args: &self.args[st as usize..(st + len) as usize],
            },
        }
    }

    /// Whether `s` is the function term `name(..)` with this sign and `arity` arguments.
    pub(crate) fn is_func(&self, s: Sym, name: u32, negative: bool, arity: usize) -> bool {
        matches!(self.entries.get(s.0 as usize), Some(Entry::Func(n, neg, _, len)) if *n == name && *neg == negative && *len as usize == arity)
    }

    /// Argument `i` of the function term `s` (which [`Self::is_func`] checked).
    pub(crate) fn arg(&self, s: Sym, i: usize) -> Sym {
        match self.entries.get(s.0 as usize) {
            Some(Entry::Func(_, _, st, _)) => self.args[*st as usize + i],
            _ => Sym(0),
        }
    }

    /// The integer value of a symbol, if it is one.
    pub fn as_int(&self, s: Sym) -> Option<i32> {
        match self.entries.get(s.0 as usize) {
            Some(Entry::Int(v)) => Some(*v),
            _ => None,
        }
    }

    /// The same symbol with the opposite sign (`-t`): integers negate, constants, functions and
    /// tuples flip their sign; strings have none (`None`, clingo's "undefined").
    pub(crate) fn negate(&mut self, s: Sym) -> Option<Sym> {
        match self.entries.get(s.0 as usize).copied()? {
            Entry::Int(v) => Some(self.int(v.wrapping_neg())),
            Entry::Id(n, neg) => Some(self.intern(Entry::Id(n, !neg), &[])),
            Entry::Str(_) => None,
            Entry::Func(n, neg, st, len) => {
                // Copy the arguments out of the arena before interning into it.
                let mut buf = [Sym(0); 8];
                if len as usize <= buf.len() {
                    buf[..len as usize]
                        .copy_from_slice(&self.args[st as usize..(st + len) as usize]);
                    Some(self.intern(Entry::Func(n, !neg, 0, 0), &buf[..len as usize]))
                } else {
                    let v: Vec<Sym> = self.args[st as usize..(st + len) as usize].to_vec();
                    Some(self.intern(Entry::Func(n, !neg, 0, 0), &v))
                }
            }
        }
    }

    fn rank(e: &Entry) -> u8 {
        match e {
            Entry::Int(_) => 0,
            Entry::Id(..) => 1,
            Entry::Str(_) => 2,
            Entry::Func(..) => 3,
        }
    }

    /// clingo's total order of terms: integers < constants < strings < function terms;
    /// integers numerically, constants by sign (positive first) then name, strings
    /// lexicographically, functions by sign, arity, name, then arguments left to right.
    pub fn cmp(&self, a: Sym, b: Sym) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (ea, eb) = (self.entries[a.0 as usize], self.entries[b.0 as usize]);
        match (ea, eb) {
            (Entry::Int(x), Entry::Int(y)) => x.cmp(&y),
            (Entry::Id(n1, s1), Entry::Id(n2, s2)) => s1
                .cmp(&s2)
                .then_with(|| self.names[n1 as usize].cmp(&self.names[n2 as usize])),
            (Entry::Str(n1), Entry::Str(n2)) => {
                self.names[n1 as usize].cmp(&self.names[n2 as usize])
            }
            (Entry::Func(n1, s1, st1, l1), Entry::Func(n2, s2, st2, l2)) => s1
                .cmp(&s2)
                .then(l1.cmp(&l2))
                .then_with(|| self.names[n1 as usize].cmp(&self.names[n2 as usize]))
                .then_with(|| {
                    for k in 0..l1 {
                        let o =
                            self.cmp(self.args[(st1 + k) as usize], self.args[(st2 + k) as usize]);
                        if o != Ordering::Equal {
                            return o;
                        }
                    }
                    Ordering::Equal
                }),
            (x, y) => Self::rank(&x).cmp(&Self::rank(&y)),
        }
    }

    /// A value that prints the symbol in clingo's syntax.
    pub fn display(&self, s: Sym) -> DisplaySym<'_> {
        DisplaySym {
            symbols: self,
            sym: s,
        }
    }
}

/// Prints a symbol as clingo does (see [`Symbols::display`]).
pub struct DisplaySym<'a> {
    symbols: &'a Symbols,
    sym: Sym,
}

pub(crate) fn write_escaped(f: &mut fmt::Formatter<'_>, s: &str) -> fmt::Result {
    f.write_str("\"")?;
    for c in s.chars() {
        match c {
            '"' => f.write_str("\\\"")?,
            '\\' => f.write_str("\\\\")?,
            '\n' => f.write_str("\\n")?,
            c => write!(f, "{c}")?,
        }
    }
    f.write_str("\"")
}

impl fmt::Display for DisplaySym<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.symbols.get(self.sym) {
            SymbolRef::Int(v) => write!(f, "{v}"),
            SymbolRef::Id { name, negative } => {
                write!(f, "{}{name}", if negative { "-" } else { "" })
            }
            SymbolRef::Str(s) => write_escaped(f, s),
            SymbolRef::Func {
                name,
                negative,
                args,
            } => {
                write!(f, "{}{name}(", if negative { "-" } else { "" })?;
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{}", self.symbols.display(*a))?;
                }
                if name.is_empty() && args.len() == 1 {
                    f.write_str(",")?;
                }
                f.write_str(")")
            }
        }
    }
}

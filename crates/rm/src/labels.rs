//! Label sets: which propositions hold after an environment step, as a bit set.

use std::fmt;
use std::ops::{BitAnd, BitOr};

/// The propositions that hold after one environment step, as a bit set over the letters
/// `a..z`: **bit `i` is the letter `'a' + i`** (`a` = bit 0, `z` = bit 25).
///
/// This is the convention of `srdqn-env`'s `Labelled::labels`, which returns the same `u32`
/// without depending on this crate; [`Labels::from_bits`] takes it as it is.
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Labels(u32);

/// The bits that stand for a letter (`a..z`).
const LETTER_BITS: u32 = (1 << 26) - 1;

impl Labels {
    /// No proposition holds.
    pub const EMPTY: Labels = Labels(0);

    /// The label set with these bits; bits above `z` (26 and up) are dropped, since no
    /// proposition stands for them.
    pub const fn from_bits(bits: u32) -> Labels {
        Labels(bits & LETTER_BITS)
    }

    /// The bit set.
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// The bit of one proposition letter, if `letter` is in `a..z`.
    pub const fn bit(letter: char) -> Option<u32> {
        if letter.is_ascii_lowercase() {
            Some(1 << (letter as u32 - 'a' as u32))
        } else {
            None
        }
    }

    /// The set of the letters of `letters` (e.g. `"fg"`), or `None` if one of them is not in
    /// `a..z`. Meant for tests and tools, not for the per-step path.
    pub fn from_letters(letters: &str) -> Option<Labels> {
        letters
            .chars()
            .try_fold(0, |bits, c| Some(bits | Labels::bit(c)?))
            .map(Labels)
    }

    /// Whether `letter` holds.
    pub const fn contains(self, letter: char) -> bool {
        match Labels::bit(letter) {
            Some(bit) => self.0 & bit != 0,
            None => false,
        }
    }

    /// Whether no proposition holds.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The letters that hold, in alphabetical order.
    pub fn letters(self) -> impl Iterator<Item = char> {
        (0..26u8)
            .filter(move |i| self.0 & (1 << i) != 0)
            .map(|i| (b'a' + i) as char)
    }
}

impl BitOr for Labels {
    type Output = Labels;
    fn bitor(self, rhs: Labels) -> Labels {
        Labels(self.0 | rhs.0)
    }
}

impl BitAnd for Labels {
    type Output = Labels;
    fn bitand(self, rhs: Labels) -> Labels {
        Labels(self.0 & rhs.0)
    }
}

/// The letters, e.g. `{f,g}`; `{}` when empty.
impl fmt::Display for Labels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("{")?;
        for (i, c) in self.letters().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            write!(f, "{c}")?;
        }
        f.write_str("}")
    }
}

impl fmt::Debug for Labels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Labels{self}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_i_is_letter_a_plus_i() {
        assert_eq!(Labels::bit('a'), Some(1));
        assert_eq!(Labels::bit('g'), Some(1 << 6));
        assert_eq!(Labels::bit('z'), Some(1 << 25));
        assert_eq!(Labels::bit('A'), None);
        let fg = Labels::from_letters("gf").unwrap();
        assert_eq!(fg.bits(), (1 << 5) | (1 << 6));
        assert!(fg.contains('f') && fg.contains('g') && !fg.contains('a'));
        assert_eq!(fg.to_string(), "{f,g}");
        assert_eq!(Labels::from_letters("f1"), None);
        assert_eq!(Labels::from_bits(u32::MAX).letters().count(), 26);
    }
}

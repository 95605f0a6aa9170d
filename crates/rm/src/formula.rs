//! Propositional formulas of transition guards: parsed once into postfix code, evaluated on a
//! label bit set with a 64-bit stack of booleans (no allocation, no recursion).
//!
//! Grammar (precedence `!` over `&` over `|`, as the reference's `evaluate_dnf`, which splits on
//! `|` first and then on `&`):
//!
//! ```text
//! or   := and ('|' and)*
//! and  := not ('&' not)*
//! not  := '!'* atom
//! atom := letter | 'True' | 'False' | '(' or ')'
//! ```
//!
//! Parentheses are an extension: the reference has none (it would read `(a` as a proposition
//! that never holds). Whitespace is rejected, not skipped, because the reference reads `a ` as a
//! proposition named `a ` that never holds: a file with spaces would mean one thing here and
//! another there.

use crate::error::ParseErrorKind;

/// One instruction of a compiled formula (postfix order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Op {
    /// Push whether the proposition with this bit holds.
    Prop(u32),
    /// Push a constant.
    Const(bool),
    /// Negate the top.
    Not,
    /// Pop two, push their conjunction.
    And,
    /// Pop two, push their disjunction.
    Or,
}

/// Deepest parenthesis nesting accepted. With at most three pending operands per level the
/// evaluation stack then stays far below its 64 bits.
pub(crate) const MAX_NESTING: usize = 16;

/// Evaluates postfix `ops` on a label bit set. The stack of booleans is the bits of a `u64`,
/// top at bit 0; [`compile`] guarantees it never holds more than 64 values.
#[inline]
pub(crate) fn eval(ops: &[Op], labels: u32) -> bool {
    let mut stack = 0u64;
    for op in ops {
        match *op {
            Op::Prop(bit) => stack = (stack << 1) | (labels & bit != 0) as u64,
            Op::Const(value) => stack = (stack << 1) | value as u64,
            Op::Not => stack ^= 1,
            Op::And => {
                let top = stack & 1;
                stack >>= 1;
                stack &= !1 | top;
            }
            Op::Or => {
                let top = stack & 1;
                stack >>= 1;
                stack |= top;
            }
        }
    }
    stack & 1 != 0
}

/// Compiles the formula `chars` (the characters between the quotes) into `ops`, returning the
/// bits of the propositions it mentions. An error carries the offset of the offending character
/// in `chars` (`chars.len()` when the formula ends too early).
pub(crate) fn compile(chars: &[char], ops: &mut Vec<Op>) -> Result<u32> {
    if let Some(at) = chars.iter().position(|c| c.is_whitespace()) {
        return Err((at, ParseErrorKind::WhitespaceInFormula));
    }
    if chars.is_empty() {
        return Err((0, ParseErrorKind::EmptyFormula));
    }
    let start = ops.len();
    let mut parser = Parser {
        chars,
        at: 0,
        nesting: 0,
        ops,
        props: 0,
    };
    parser.or()?;
    if let Some(&c) = chars.get(parser.at) {
        return Err((parser.at, unexpected_after_operand(c)));
    }
    let props = parser.props;
    // Defensive: the nesting limit keeps the stack shallow; check the actual depth anyway.
    let mut depth = 0usize;
    let mut deepest = 0usize;
    for op in &ops[start..] {
        match op {
            Op::Prop(_) | Op::Const(_) => depth += 1,
            Op::And | Op::Or => depth -= 1,
            Op::Not => {}
        }
        deepest = deepest.max(depth);
    }
    if deepest > 64 {
        return Err((0, ParseErrorKind::TooDeep(MAX_NESTING)));
    }
    Ok(props)
}

/// What is wrong with `c` where an operator, `)` or the end was expected.
fn unexpected_after_operand(c: char) -> ParseErrorKind {
    match c {
        ')' => ParseErrorKind::UnmatchedParen,
        '(' | '!' | '_' => ParseErrorKind::ExpectedOperator(c),
        c if c.is_ascii_alphanumeric() => ParseErrorKind::ExpectedOperator(c),
        c => ParseErrorKind::UnexpectedFormulaChar(c),
    }
}

struct Parser<'a> {
    chars: &'a [char],
    at: usize,
    nesting: usize,
    ops: &'a mut Vec<Op>,
    props: u32,
}

type Result<T> = std::result::Result<T, (usize, ParseErrorKind)>;

impl Parser<'_> {
    fn peek(&self) -> Option<char> {
        self.chars.get(self.at).copied()
    }

    fn or(&mut self) -> Result<()> {
        self.and()?;
        while self.peek() == Some('|') {
            self.at += 1;
            self.and()?;
            self.ops.push(Op::Or);
        }
        Ok(())
    }

    fn and(&mut self) -> Result<()> {
        self.not()?;
        while self.peek() == Some('&') {
            self.at += 1;
            self.not()?;
            self.ops.push(Op::And);
        }
        Ok(())
    }

    fn not(&mut self) -> Result<()> {
        let mut negations = 0usize;
        while self.peek() == Some('!') {
            self.at += 1;
            negations += 1;
        }
        self.atom()?;
        if negations % 2 == 1 {
            self.ops.push(Op::Not);
        }
        Ok(())
    }

    fn atom(&mut self) -> Result<()> {
        let Some(c) = self.peek() else {
            return Err((self.at, ParseErrorKind::FormulaEndsEarly));
        };
        match c {
            '(' => {
                let open = self.at;
                if self.nesting == MAX_NESTING {
                    return Err((open, ParseErrorKind::TooDeep(MAX_NESTING)));
                }
                self.nesting += 1;
                self.at += 1;
                self.or()?;
                match self.peek() {
                    Some(')') => self.at += 1,
                    None => return Err((open, ParseErrorKind::UnclosedParen)),
                    Some(c) => return Err((self.at, unexpected_after_operand(c))),
                }
                self.nesting -= 1;
                Ok(())
            }
            c if c.is_ascii_alphanumeric() || c == '_' => {
                let start = self.at;
                while self
                    .peek()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
                {
                    self.at += 1;
                }
                let word = &self.chars[start..self.at];
                let op = match word {
                    ['T', 'r', 'u', 'e'] => Op::Const(true),
                    ['F', 'a', 'l', 's', 'e'] => Op::Const(false),
                    [letter] if letter.is_ascii_lowercase() => {
                        let bit = 1u32 << (*letter as u32 - 'a' as u32);
                        self.props |= bit;
                        Op::Prop(bit)
                    }
                    _ => {
                        return Err((start, ParseErrorKind::UnknownName(word.iter().collect())));
                    }
                };
                self.ops.push(op);
                Ok(())
            }
            '&' | '|' | ')' => Err((self.at, ParseErrorKind::ExpectedOperand(c))),
            c => Err((self.at, ParseErrorKind::UnexpectedFormulaChar(c))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(formula: &str, truth: &[(&str, bool)]) {
        let chars: Vec<char> = formula.chars().collect();
        let mut ops = Vec::new();
        compile(&chars, &mut ops).unwrap_or_else(|e| panic!("{formula}: {e:?}"));
        for &(labels, expected) in truth {
            let bits = crate::Labels::from_letters(labels).unwrap().bits();
            assert_eq!(eval(&ops, bits), expected, "{formula} on {labels:?}");
        }
    }

    #[test]
    fn precedence_and_parentheses() {
        check(
            "a|b&c",
            &[("a", true), ("b", false), ("bc", true), ("", false)],
        );
        check("(a|b)&c", &[("a", false), ("ac", true), ("bc", true)]);
        check("!a&b", &[("b", true), ("ab", false), ("", false)]);
        check("!(a&b)", &[("ab", false), ("a", true), ("", true)]);
        check("!!a", &[("a", true), ("", false)]);
        check("True", &[("", true), ("xyz", true)]);
        check("False|!False", &[("", true)]);
        check(
            "!f&!n",
            &[("", true), ("f", false), ("n", false), ("g", true)],
        );
        check(
            "((((((((((((((((a))))))))))))))))",
            &[("a", true), ("b", false)],
        );
        check(
            "a|(b&(c|(d&(e|(f&(g|(h&(i|(j&(k|(l&(m|(n&(o|(p&q)))))))))))))))",
            &[("a", true), ("bc", true), ("b", false), ("bdfhjlnpq", true)],
        );
    }

    #[test]
    fn errors_point_at_the_offending_character() {
        let err = |f: &str| {
            let chars: Vec<char> = f.chars().collect();
            compile(&chars, &mut Vec::new()).unwrap_err()
        };
        assert_eq!(err("a&"), (2, ParseErrorKind::FormulaEndsEarly));
        assert_eq!(err("(a"), (0, ParseErrorKind::UnclosedParen));
        assert_eq!(err("a)"), (1, ParseErrorKind::UnmatchedParen));
        assert_eq!(err("ab"), (0, ParseErrorKind::UnknownName("ab".into())));
        assert_eq!(err("a!b"), (1, ParseErrorKind::ExpectedOperator('!')));
        assert_eq!(err("&a"), (0, ParseErrorKind::ExpectedOperand('&')));
        assert_eq!(err("a&$"), (2, ParseErrorKind::UnexpectedFormulaChar('$')));
        assert_eq!(err("a &b"), (1, ParseErrorKind::WhitespaceInFormula));
        assert_eq!(err(""), (0, ParseErrorKind::EmptyFormula));
        let deep = format!("{}a{}", "(".repeat(17), ")".repeat(17));
        assert_eq!(err(&deep), (16, ParseErrorKind::TooDeep(MAX_NESTING)));
    }
}

//! Errors: a malformed machine file (with its position), an unreadable one, a bad discount.

use std::path::PathBuf;

/// A malformed reward-machine file: where, and what is wrong.
///
/// `line` and `column` count from 1; the column counts characters (not bytes) of the line, and
/// inside a formula it is the column in the file, not in the quoted string.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{column}: {kind}")]
pub struct ParseError {
    /// The file name given to the parser (a path, or a label such as `<string>`).
    pub file: String,
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
    /// What is wrong.
    pub kind: ParseErrorKind,
}

/// What is wrong in a malformed reward-machine file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// The file has no line with the initial state.
    #[error("missing the initial state (line 1: a state number such as `0`)")]
    MissingInitialState,
    /// The file ends after the initial state.
    #[error("missing the terminal-state list (line 2: a list such as `[2]` or `[2, 3]`)")]
    MissingTerminalStates,
    /// The file has no transition.
    #[error(
        "the machine has no transition (lines 3 on: `(u1, u2, 'formula', ConstantRewardFunction(r))`)"
    )]
    NoTransitions,
    /// A character that starts no token of the format.
    #[error("unexpected character `{0}`")]
    UnexpectedChar(char),
    /// A token other than the one the format requires here.
    #[error("expected {expected}, found {found}")]
    Expected {
        /// What the format requires.
        expected: &'static str,
        /// What is there (a token, or "end of line").
        found: String,
    },
    /// A state number with a sign.
    #[error("state numbers are non-negative integers, found `{0}`")]
    NegativeState(String),
    /// A state number beyond `u32`.
    #[error("state number `{0}` is out of range (at most 4294967295)")]
    StateOutOfRange(String),
    /// A state number written as a decimal or with an exponent.
    #[error("state numbers are integers, found `{0}`")]
    NonIntegerState(String),
    /// A state listed twice in the terminal list.
    #[error("state {0} is listed twice as terminal")]
    DuplicateTerminal(u32),
    /// The initial state is in the terminal list.
    #[error("the initial state {0} is terminal: the machine would end before its first step")]
    InitialStateTerminal(u32),
    /// The initial state has no outgoing transition.
    #[error(
        "the initial state {0} has no outgoing transition: every step would fall off the machine"
    )]
    InitialStateWithoutTransitions(u32),
    /// A quoted string that does not end on its line.
    #[error("unterminated string: no closing {0}")]
    UnterminatedString(char),
    /// A reward function other than `ConstantRewardFunction`.
    #[error("unsupported reward function `{0}`: only ConstantRewardFunction(r) is supported")]
    UnsupportedRewardFunction(String),
    /// A reward that is not a number literal.
    #[error("the reward must be a number such as `1`, `-0.1` or `1e-3`, found {0}")]
    NonNumericReward(String),
    /// A reward literal that overflows to infinity.
    #[error("the reward `{0}` is not a finite number")]
    NonFiniteReward(String),
    /// A transition leaving a terminal state.
    #[error(
        "transition from terminal state {0}: terminal states have no outgoing transitions (the reference silently ignores such lines)"
    )]
    TransitionFromTerminal(u32),
    /// Two transitions with the same source and target.
    #[error(
        "second transition from {from} to {to} (first on line {first_line}): write one transition with `|` (the reference would keep the last formula at the first one's place)"
    )]
    DuplicateTransition {
        /// Source state number.
        from: u32,
        /// Target state number.
        to: u32,
        /// Line of the first one.
        first_line: usize,
    },
    /// An empty quoted formula.
    #[error("empty formula (the reference reads '' as always true; write 'True')")]
    EmptyFormula,
    /// Whitespace inside a formula.
    #[error(
        "whitespace in a formula: the reference would read `a ` as a proposition that never holds"
    )]
    WhitespaceInFormula,
    /// A word in a formula that is neither a single lowercase letter nor `True`/`False`.
    #[error(
        "unknown name `{0}` in a formula: propositions are single letters a..z, constants True and False"
    )]
    UnknownName(String),
    /// A character that is no formula token.
    #[error("unexpected `{0}` in a formula (operators: `&`, `|`, `!`, parentheses)")]
    UnexpectedFormulaChar(char),
    /// A formula ends where an operand is needed.
    #[error("the formula ends where a proposition, `True`, `False`, `!` or `(` is needed")]
    FormulaEndsEarly,
    /// A formula token where an operand is needed.
    #[error("expected a proposition, `True`, `False`, `!` or `(` in the formula, found `{0}`")]
    ExpectedOperand(char),
    /// An operand where an operator is needed (e.g. `ab`, `a!b`).
    #[error("expected `&`, `|` or `)` in the formula, found `{0}`")]
    ExpectedOperator(char),
    /// A `(` without its `)`.
    #[error("unclosed `(` in the formula")]
    UnclosedParen,
    /// A `)` without its `(`.
    #[error("`)` without a matching `(` in the formula")]
    UnmatchedParen,
    /// A formula nested beyond what is evaluated without allocating.
    #[error("the formula is nested too deeply (at most {0} levels)")]
    TooDeep(usize),
}

/// Why a machine could not be loaded from a file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is malformed.
    #[error(transparent)]
    Parse(#[from] ParseError),
}

/// A discount for value iteration outside `[0, 1]`, or a machine whose values diverge.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ShapingError {
    /// γ outside `[0, 1]` or not a number.
    #[error("the shaping discount rs_gamma must be in [0, 1], got {0}")]
    Gamma(f64),
    /// With γ = 1, a cycle of positive reward makes the values grow without bound.
    #[error(
        "value iteration did not converge in {0} sweeps (a cycle of positive reward with rs_gamma = 1?)"
    )]
    NotConverged(usize),
}

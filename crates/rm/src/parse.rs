//! The reference text format (`reward_machines/reward_machines/reward_machine.py`), read
//! without evaluating Python.
//!
//! ```text
//! 0 # initial state
//! [2] # terminal states
//! (0,0,'!f&!n',ConstantRewardFunction(0))
//! (0,1,'f&!n',ConstantRewardFunction(0))
//! (1,1,'!g&!n',ConstantRewardFunction(0))
//! (1,2,'g&!n',ConstantRewardFunction(1))
//! ```
//!
//! The first line that holds anything but whitespace and a `#` comment is the initial state, the
//! second the terminal-state list, every further one a transition. Whitespace between tokens and
//! trailing commas (`[2, 3,]`, `(…, ConstantRewardFunction(1),)`) are accepted, as Python does;
//! blank and comment-only lines are skipped (the reference's `eval` would reject a blank one).
//! Strings take `'` or `"`. State numbers are non-negative integers (`u32`); a reward is a
//! number literal with an optional sign (`1`, `-0.1`, `1e-3`), not an expression.
//!
//! Rejected although the reference loads them (each would make the two implementations
//! disagree, or hides a mistake): a transition from a terminal state (the reference skips it),
//! two transitions with the same source and target (the reference keeps the later formula and
//! reward at the earlier one's place), an initial state that is terminal or has no outgoing
//! transition, a state listed twice as terminal, whitespace in a formula or an empty one (the
//! reference reads `''` as always true). Guards of one state that overlap
//! are **not** rejected: the first matching transition in file order wins, as in the reference.

use std::collections::{BTreeMap, BTreeSet};

use crate::error::{ParseError, ParseErrorKind};
use crate::formula;
use crate::labels::Labels;
use crate::machine::{Edge, RewardMachine, StateId, Unmatched};

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Minus,
    Plus,
    Number(String),
    Ident(String),
    /// A quoted string: its characters and the column of the first one.
    Str(Vec<char>, usize),
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    column: usize,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::LBracket => "`[`".into(),
            Tok::RBracket => "`]`".into(),
            Tok::Comma => "`,`".into(),
            Tok::Minus => "`-`".into(),
            Tok::Plus => "`+`".into(),
            Tok::Number(n) => format!("`{n}`"),
            Tok::Ident(i) => format!("`{i}`"),
            Tok::Str(s, _) => format!("the string '{}'", s.iter().collect::<String>()),
        }
    }
}

/// A parse failure inside one line: column and kind.
type LineError = (usize, ParseErrorKind);

/// Splits one line into tokens, up to a `#` comment outside strings.
fn lex(line: &[char]) -> Result<Vec<Token>, LineError> {
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < line.len() {
        let c = line[i];
        let column = i + 1;
        let simple = match c {
            '(' => Some(Tok::LParen),
            ')' => Some(Tok::RParen),
            '[' => Some(Tok::LBracket),
            ']' => Some(Tok::RBracket),
            ',' => Some(Tok::Comma),
            '-' => Some(Tok::Minus),
            '+' => Some(Tok::Plus),
            _ => None,
        };
        if let Some(tok) = simple {
            tokens.push(Token { tok, column });
            i += 1;
            continue;
        }
        if c == '#' {
            break;
        }
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c == '\'' || c == '"' {
            let Some(len) = line[i + 1..].iter().position(|&q| q == c) else {
                return Err((column, ParseErrorKind::UnterminatedString(c)));
            };
            let content = line[i + 1..i + 1 + len].to_vec();
            tokens.push(Token {
                tok: Tok::Str(content, column + 1),
                column,
            });
            i += len + 2;
            continue;
        }
        let digit_at = |k: usize| line.get(k).is_some_and(|d| d.is_ascii_digit());
        if c.is_ascii_digit() || (c == '.' && digit_at(i + 1)) {
            let start = i;
            while digit_at(i) {
                i += 1;
            }
            if line.get(i) == Some(&'.') {
                i += 1;
                while digit_at(i) {
                    i += 1;
                }
            }
            if matches!(line.get(i), Some('e' | 'E')) {
                let sign = matches!(line.get(i + 1), Some('+' | '-')) as usize;
                if digit_at(i + 1 + sign) {
                    i += 1 + sign;
                    while digit_at(i) {
                        i += 1;
                    }
                }
            }
            tokens.push(Token {
                tok: Tok::Number(line[start..i].iter().collect()),
                column,
            });
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while line
                .get(i)
                .is_some_and(|c| c.is_ascii_alphanumeric() || *c == '_')
            {
                i += 1;
            }
            tokens.push(Token {
                tok: Tok::Ident(line[start..i].iter().collect()),
                column,
            });
            continue;
        }
        return Err((column, ParseErrorKind::UnexpectedChar(c)));
    }
    Ok(tokens)
}

/// A cursor over one line's tokens.
struct Cursor<'a> {
    tokens: &'a [Token],
    at: usize,
    /// Column just past the line's last character: where "end of line" is reported.
    end: usize,
}

impl<'a> Cursor<'a> {
    fn peek(&self) -> Option<&'a Token> {
        self.tokens.get(self.at)
    }

    fn column(&self) -> usize {
        self.peek().map_or(self.end, |t| t.column)
    }

    fn found(&self) -> String {
        self.peek()
            .map_or_else(|| "end of line".into(), |t| t.tok.describe())
    }

    fn expected(&self, expected: &'static str) -> LineError {
        (
            self.column(),
            ParseErrorKind::Expected {
                expected,
                found: self.found(),
            },
        )
    }

    fn eat(&mut self, tok: &Tok) -> bool {
        if self.peek().is_some_and(|t| &t.tok == tok) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, tok: &Tok, expected: &'static str) -> Result<(), LineError> {
        if self.eat(tok) {
            Ok(())
        } else {
            Err(self.expected(expected))
        }
    }

    fn end_of_line(&self) -> Result<(), LineError> {
        match self.peek() {
            None => Ok(()),
            Some(_) => Err(self.expected("end of line")),
        }
    }

    /// A state number, and its column.
    fn state(&mut self) -> Result<(u32, usize), LineError> {
        let column = self.column();
        match self.peek().map(|t| &t.tok) {
            Some(Tok::Minus) => {
                let text = match self.tokens.get(self.at + 1).map(|t| &t.tok) {
                    Some(Tok::Number(n)) => format!("-{n}"),
                    _ => "-".into(),
                };
                Err((column, ParseErrorKind::NegativeState(text)))
            }
            Some(Tok::Number(n)) => {
                if !n.bytes().all(|b| b.is_ascii_digit()) {
                    return Err((column, ParseErrorKind::NonIntegerState(n.clone())));
                }
                let value = n
                    .parse::<u32>()
                    .map_err(|_| (column, ParseErrorKind::StateOutOfRange(n.clone())))?;
                self.at += 1;
                Ok((value, column))
            }
            _ => Err(self.expected("a state number")),
        }
    }

    /// `ConstantRewardFunction(r)`: the reward.
    fn reward(&mut self) -> Result<f64, LineError> {
        let column = self.column();
        match self.peek().map(|t| &t.tok) {
            Some(Tok::Ident(name)) if name == "ConstantRewardFunction" => self.at += 1,
            Some(Tok::Ident(name)) => {
                return Err((
                    column,
                    ParseErrorKind::UnsupportedRewardFunction(name.clone()),
                ));
            }
            _ => return Err(self.expected("the reward `ConstantRewardFunction(r)`")),
        }
        self.expect(&Tok::LParen, "`(` after ConstantRewardFunction")?;
        let column = self.column();
        let mut text = String::new();
        if self.eat(&Tok::Minus) {
            text.push('-');
        } else {
            self.eat(&Tok::Plus);
        }
        let Some(Tok::Number(n)) = self.peek().map(|t| &t.tok) else {
            return Err((column, ParseErrorKind::NonNumericReward(self.found())));
        };
        self.at += 1;
        text.push_str(n);
        let value: f64 = text.parse().map_err(|_| {
            (
                column,
                ParseErrorKind::NonNumericReward(format!("`{text}`")),
            )
        })?;
        if !value.is_finite() {
            return Err((column, ParseErrorKind::NonFiniteReward(text)));
        }
        self.expect(&Tok::RParen, "`)` after the reward")?;
        Ok(value)
    }
}

/// A transition as read, before states get ids.
struct RawEdge {
    line: usize,
    from: (u32, usize),
    to: u32,
    formula: String,
    code: (u32, u32),
    reward: f64,
}

/// Parses a machine file's text; `file` names it in errors.
pub(crate) fn parse(file: &str, text: &str) -> Result<RewardMachine, ParseError> {
    let error = |line: usize, (column, kind): LineError| ParseError {
        file: file.to_string(),
        line,
        column,
        kind,
    };
    let lines: Vec<&str> = text.split('\n').collect();
    let eof_line = lines.len();
    let eof_column = lines.last().map_or(0, |l| l.chars().count()) + 1;
    let eof = |kind: ParseErrorKind| error(eof_line, (eof_column, kind));

    let mut initial: Option<(u32, usize, usize)> = None; // number, line, column
    let mut terminals: Option<BTreeSet<u32>> = None;
    let mut ops = Vec::new();
    let mut props = 0u32;
    let mut raw: Vec<RawEdge> = Vec::new();
    let mut pairs: BTreeMap<(u32, u32), usize> = BTreeMap::new();

    for (index, line) in lines.iter().enumerate() {
        let number = index + 1;
        let chars: Vec<char> = line.strip_suffix('\r').unwrap_or(line).chars().collect();
        let tokens = lex(&chars).map_err(|e| error(number, e))?;
        if tokens.is_empty() {
            continue;
        }
        let mut cur = Cursor {
            tokens: &tokens,
            at: 0,
            end: chars.len() + 1,
        };
        let Some((initial_number, _, _)) = initial else {
            let (state, column) = cur.state().map_err(|e| error(number, e))?;
            cur.end_of_line().map_err(|e| error(number, e))?;
            initial = Some((state, number, column));
            continue;
        };
        let Some(terminal) = &terminals else {
            let list = terminal_list(&mut cur, initial_number).map_err(|e| error(number, e))?;
            terminals = Some(list);
            continue;
        };
        let edge = (|| {
            cur.expect(&Tok::LParen, "`(` starting a transition")?;
            let from = cur.state()?;
            if terminal.contains(&from.0) {
                return Err((from.1, ParseErrorKind::TransitionFromTerminal(from.0)));
            }
            cur.expect(&Tok::Comma, "`,` after the source state")?;
            let (to, _) = cur.state()?;
            if let Some(&first_line) = pairs.get(&(from.0, to)) {
                return Err((
                    from.1,
                    ParseErrorKind::DuplicateTransition {
                        from: from.0,
                        to,
                        first_line,
                    },
                ));
            }
            cur.expect(&Tok::Comma, "`,` after the target state")?;
            let (content, content_column) = match cur.peek().map(|t| &t.tok) {
                Some(Tok::Str(content, column)) => (content, *column),
                _ => return Err(cur.expected("a quoted formula such as 'f&!n'")),
            };
            cur.at += 1;
            let start = ops.len() as u32;
            let mentioned = formula::compile(content, &mut ops)
                .map_err(|(offset, kind)| (content_column + offset, kind))?;
            props |= mentioned;
            let code = (start, ops.len() as u32);
            cur.expect(&Tok::Comma, "`,` after the formula")?;
            let reward = cur.reward()?;
            cur.eat(&Tok::Comma);
            cur.expect(&Tok::RParen, "`)` closing the transition")?;
            cur.end_of_line()?;
            Ok(RawEdge {
                line: number,
                from,
                to,
                formula: content.iter().collect(),
                code,
                reward,
            })
        })()
        .map_err(|e| error(number, e))?;
        pairs.insert((edge.from.0, edge.to), number);
        raw.push(edge);
    }

    let Some((initial, initial_line, initial_column)) = initial else {
        return Err(eof(ParseErrorKind::MissingInitialState));
    };
    let Some(terminals) = terminals else {
        return Err(eof(ParseErrorKind::MissingTerminalStates));
    };
    if raw.is_empty() {
        return Err(eof(ParseErrorKind::NoTransitions));
    }
    if !raw.iter().any(|e| e.from.0 == initial) {
        return Err(error(
            initial_line,
            (
                initial_column,
                ParseErrorKind::InitialStateWithoutTransitions(initial),
            ),
        ));
    }

    // Ids: non-terminal states ascending, then terminal states ascending.
    let mut live: BTreeSet<u32> = BTreeSet::from([initial]);
    for e in &raw {
        live.insert(e.from.0);
        if !terminals.contains(&e.to) {
            live.insert(e.to);
        }
    }
    let numbers: Vec<u32> = live.iter().chain(terminals.iter()).copied().collect();
    let id = |n: u32| StateId(numbers.iter().position(|&m| m == n).unwrap_or(0) as u32);
    let mut edges: Vec<(usize, Edge)> = raw
        .into_iter()
        .map(|e| {
            (
                e.line,
                Edge {
                    from: id(e.from.0),
                    to: id(e.to),
                    reward: e.reward,
                    code: e.code,
                    formula: e.formula,
                },
            )
        })
        .collect();
    edges.sort_by_key(|(line, e)| (e.from, *line));
    let edges: Vec<Edge> = edges.into_iter().map(|(_, e)| e).collect();
    let mut first = vec![0u32; numbers.len() + 1];
    for e in &edges {
        first[e.from.index() + 1] += 1;
    }
    for u in 0..numbers.len() {
        first[u + 1] += first[u];
    }
    Ok(RewardMachine {
        name: file.to_string(),
        live: live.len() as u32,
        initial: id(initial),
        numbers,
        edges,
        first,
        ops,
        props: Labels::from_bits(props),
        unmatched: Unmatched::FallOff,
    })
}

/// `[u, …]`, possibly empty, with an optional trailing comma.
fn terminal_list(cur: &mut Cursor<'_>, initial: u32) -> Result<BTreeSet<u32>, LineError> {
    cur.expect(
        &Tok::LBracket,
        "the terminal-state list, such as `[2]` or `[2, 3]`",
    )?;
    let mut list = BTreeSet::new();
    while !cur.eat(&Tok::RBracket) {
        let (state, column) = cur.state()?;
        if state == initial {
            return Err((column, ParseErrorKind::InitialStateTerminal(state)));
        }
        if !list.insert(state) {
            return Err((column, ParseErrorKind::DuplicateTerminal(state)));
        }
        if !cur.eat(&Tok::Comma) && cur.peek().is_none_or(|t| t.tok != Tok::RBracket) {
            return Err(cur.expected("`,` or `]` in the terminal-state list"));
        }
    }
    cur.end_of_line()?;
    Ok(list)
}

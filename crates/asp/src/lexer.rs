//! Lexer: source text to tokens with exact positions, as clingo's lexer splits them.

use crate::pos::Pos;

/// One token kind.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Tok {
    Ident(String),
    Var(String),
    Anon,
    Int(i32),
    Str(String),
    /// `#name` (without the `#`).
    Directive(String),
    Not,
    LParen,
    RParen,
    LBrace,
    RBrace,
    LBracket,
    RBracket,
    Comma,
    Semi,
    Dot,
    DotDot,
    Colon,
    If,
    WeakIf,
    Bar,
    Plus,
    Minus,
    Star,
    Pow,
    Slash,
    Backslash,
    Amp,
    Question,
    Caret,
    Tilde,
    At,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Eof,
}

impl Tok {
    /// How clingo names the token in "unexpected ..." messages.
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Ident(_) => "<IDENTIFIER>".into(),
            Tok::Var(_) => "<VARIABLE>".into(),
            Tok::Anon => "_".into(),
            Tok::Int(_) => "<NUMBER>".into(),
            Tok::Str(_) => "<STRING>".into(),
            Tok::Directive(d) => format!("#{d}"),
            Tok::Not => "not".into(),
            Tok::Eof => "<EOF>".into(),
            t => t.punct().into(),
        }
    }

    fn punct(&self) -> &'static str {
        match self {
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBrace => "{",
            Tok::RBrace => "}",
            Tok::LBracket => "[",
            Tok::RBracket => "]",
            Tok::Comma => ",",
            Tok::Semi => ";",
            Tok::Dot => ".",
            Tok::DotDot => "..",
            Tok::Colon => ":",
            Tok::If => ":-",
            Tok::WeakIf => ":~",
            Tok::Bar => "|",
            Tok::Plus => "+",
            Tok::Minus => "-",
            Tok::Star => "*",
            Tok::Pow => "**",
            Tok::Slash => "/",
            Tok::Backslash => "\\",
            Tok::Amp => "&",
            Tok::Question => "?",
            Tok::Caret => "^",
            Tok::Tilde => "~",
            Tok::At => "@",
            Tok::Eq => "=",
            Tok::Ne => "!=",
            Tok::Lt => "<",
            Tok::Le => "<=",
            Tok::Gt => ">",
            Tok::Ge => ">=",
            _ => "?",
        }
    }
}

/// A token and where it starts.
#[derive(Clone, Debug)]
pub(crate) struct Token {
    pub tok: Tok,
    pub pos: Pos,
}

/// A lexer error: message and position.
#[derive(Debug)]
pub(crate) struct LexError {
    pub pos: Pos,
    pub message: String,
}

/// Splits `src` (file number `file`) into tokens, ending with [`Tok::Eof`].
pub(crate) fn lex(src: &str, file: u32) -> Result<Vec<Token>, LexError> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut line, mut line_start) = (0usize, 1u32, 0usize);
    let pos_at = |i: usize, line: u32, line_start: usize| Pos {
        file,
        line,
        col: (i - line_start + 1) as u32,
    };
    while i < b.len() {
        let c = b[i];
        let start = pos_at(i, line, line_start);
        match c {
            b'\n' => {
                i += 1;
                line += 1;
                line_start = i;
                continue;
            }
            b' ' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'%' if b.get(i + 1) == Some(&b'*') => {
                // Block comments nest, as in clingo.
                i += 2;
                let mut depth = 1;
                loop {
                    if i >= b.len() {
                        return Err(LexError {
                            pos: pos_at(i, line, line_start),
                            message: "lexer error, unexpected <EOF> (unterminated block comment %* ... *%)".into(),
                        });
                    }
                    if b[i] == b'*' && b.get(i + 1) == Some(&b'%') {
                        i += 2;
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                        continue;
                    }
                    if b[i] == b'%' && b.get(i + 1) == Some(&b'*') {
                        i += 2;
                        depth += 1;
                        continue;
                    }
                    if b[i] == b'\n' {
                        line += 1;
                        line_start = i + 1;
                    }
                    i += 1;
                }
                continue;
            }
            b'%' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            _ => {}
        }
        let (tok, len) = match c {
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                let mut j = i;
                while j < b.len() && b[j] == b'_' {
                    j += 1;
                }
                let first = b.get(j).copied();
                let word_end = |mut k: usize| {
                    while k < b.len()
                        && (b[k].is_ascii_alphanumeric() || b[k] == b'_' || b[k] == b'\'')
                    {
                        k += 1;
                    }
                    k
                };
                match first {
                    Some(f) if f.is_ascii_lowercase() => {
                        let e = word_end(j);
                        let w = &src[i..e];
                        (
                            if w == "not" {
                                Tok::Not
                            } else {
                                Tok::Ident(w.to_string())
                            },
                            e - i,
                        )
                    }
                    Some(f) if f.is_ascii_uppercase() => {
                        let e = word_end(j);
                        (Tok::Var(src[i..e].to_string()), e - i)
                    }
                    _ if j - i == 1 => (Tok::Anon, 1),
                    _ => {
                        return Err(LexError {
                            pos: start,
                            message: format!("lexer error, unexpected {}", &src[i..j]),
                        });
                    }
                }
            }
            b'0'..=b'9' => {
                let (radix, skip) = match (c, b.get(i + 1)) {
                    (b'0', Some(b'x')) => (16, 2),
                    (b'0', Some(b'o')) => (8, 2),
                    (b'0', Some(b'b')) => (2, 2),
                    _ => (10, 0),
                };
                if radix == 10 && c == b'0' {
                    // Decimal numbers have no leading zero: `007` is three numbers.
                    out.push(Token {
                        tok: Tok::Int(0),
                        pos: start,
                    });
                    i += 1;
                    continue;
                }
                let mut j = i + skip;
                let mut v: i32 = 0;
                while j < b.len() && (b[j] as char).is_digit(radix) {
                    let d = (b[j] as char).to_digit(radix).unwrap_or(0) as i32;
                    v = v.wrapping_mul(radix as i32).wrapping_add(d);
                    j += 1;
                }
                if j == i + skip {
                    // "0x" with no digits: the number is 0, the rest an identifier.
                    (Tok::Int(0), 1)
                } else {
                    (Tok::Int(v), j - i)
                }
            }
            b'"' => {
                let mut j = i + 1;
                let mut s = String::new();
                loop {
                    match b.get(j) {
                        None | Some(b'\n') => {
                            return Err(LexError {
                                pos: start,
                                message: "lexer error, unexpected \"".into(),
                            });
                        }
                        Some(b'"') => {
                            j += 1;
                            break;
                        }
                        Some(b'\\') => {
                            match b.get(j + 1) {
                                Some(b'n') => s.push('\n'),
                                Some(b'\\') => s.push('\\'),
                                Some(b'"') => s.push('"'),
                                _ => {
                                    return Err(LexError {
                                        pos: start,
                                        message: "lexer error, unexpected \"".into(),
                                    });
                                }
                            }
                            j += 2;
                        }
                        Some(_) => {
                            // Copy one UTF-8 character.
                            let ch = src[j..].chars().next().unwrap_or('?');
                            s.push(ch);
                            j += ch.len_utf8();
                        }
                    }
                }
                (Tok::Str(s), j - i)
            }
            b'#' => {
                let mut j = i + 1;
                while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == b'_') {
                    j += 1;
                }
                if j == i + 1 {
                    return Err(LexError {
                        pos: start,
                        message: "lexer error, unexpected #".into(),
                    });
                }
                let mut name = src[i + 1..j].to_string();
                if name == "sum" && b.get(j) == Some(&b'+') {
                    name.push('+');
                    j += 1;
                }
                (Tok::Directive(name), j - i)
            }
            _ => {
                let two = b.get(i + 1).copied();
                match (c, two) {
                    (b':', Some(b'-')) => (Tok::If, 2),
                    (b':', Some(b'~')) => (Tok::WeakIf, 2),
                    (b':', _) => (Tok::Colon, 1),
                    (b'.', Some(b'.')) => (Tok::DotDot, 2),
                    (b'.', _) => (Tok::Dot, 1),
                    (b'*', Some(b'*')) => (Tok::Pow, 2),
                    (b'*', _) => (Tok::Star, 1),
                    (b'!', Some(b'=')) => (Tok::Ne, 2),
                    (b'<', Some(b'=')) => (Tok::Le, 2),
                    (b'<', _) => (Tok::Lt, 1),
                    (b'>', Some(b'=')) => (Tok::Ge, 2),
                    (b'>', _) => (Tok::Gt, 1),
                    (b'=', Some(b'=')) => (Tok::Eq, 2),
                    (b'=', _) => (Tok::Eq, 1),
                    (b'(', _) => (Tok::LParen, 1),
                    (b')', _) => (Tok::RParen, 1),
                    (b'{', _) => (Tok::LBrace, 1),
                    (b'}', _) => (Tok::RBrace, 1),
                    (b'[', _) => (Tok::LBracket, 1),
                    (b']', _) => (Tok::RBracket, 1),
                    (b',', _) => (Tok::Comma, 1),
                    (b';', _) => (Tok::Semi, 1),
                    (b'|', _) => (Tok::Bar, 1),
                    (b'+', _) => (Tok::Plus, 1),
                    (b'-', _) => (Tok::Minus, 1),
                    (b'/', _) => (Tok::Slash, 1),
                    (b'\\', _) => (Tok::Backslash, 1),
                    (b'&', _) => (Tok::Amp, 1),
                    (b'?', _) => (Tok::Question, 1),
                    (b'^', _) => (Tok::Caret, 1),
                    (b'~', _) => (Tok::Tilde, 1),
                    (b'@', _) => (Tok::At, 1),
                    _ => {
                        let ch = src[i..].chars().next().unwrap_or('?');
                        return Err(LexError {
                            pos: start,
                            message: format!("lexer error, unexpected {ch}"),
                        });
                    }
                }
            }
        };
        out.push(Token { tok, pos: start });
        i += len;
    }
    out.push(Token {
        tok: Tok::Eof,
        pos: pos_at(i, line, line_start),
    });
    Ok(out)
}

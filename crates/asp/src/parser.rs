//! Recursive-descent parser: tokens to [`ast`](crate::ast), rejecting constructs outside the
//! fragment with an error that names them.

use crate::ast::{Atom, BinOp, CmpOp, Literal, Program, Rule, Statement, Term, UnOp};
use crate::lexer::{Tok, Token, lex};
use crate::pos::Pos;

/// What the fragment is, appended to every "outside the fragment" error.
pub(crate) const FRAGMENT: &str = "srdqn-asp accepts stratified normal programs: facts, rules, \
integrity constraints, default negation, comparisons, integer arithmetic, intervals in facts, \
#const, #show, #defined";

/// A parse error: position and message.
#[derive(Debug)]
pub(crate) struct ParseError {
    pub pos: Pos,
    pub message: String,
    /// A well-formed construct outside the fragment (parsing goes on after it), as opposed to
    /// a syntax error (parsing stops).
    pub outside: bool,
}

type PResult<T> = Result<T, ParseError>;

/// Parses one file's text. On failure returns every construct outside the fragment met before
/// the first syntax error, with the syntax error (if any) first.
pub(crate) fn parse(src: &str, file: u32) -> Result<Program, Vec<ParseError>> {
    let toks = lex(src, file).map_err(|e| {
        vec![ParseError {
            outside: false,
            pos: e.pos,
            message: e.message,
        }]
    })?;
    let mut p = Parser {
        toks,
        i: 0,
        depth: 0,
    };
    let mut statements = Vec::new();
    let mut outside = Vec::new();
    while p.peek() != &Tok::Eof {
        match p.statement(&mut statements) {
            Ok(()) => {}
            Err(e) if e.outside => {
                outside.push(e);
                p.skip_statement();
            }
            Err(e) => {
                outside.insert(0, e);
                return Err(outside);
            }
        }
    }
    if outside.is_empty() {
        Ok(Program { statements })
    } else {
        Err(outside)
    }
}

/// Deepest nesting of terms accepted (keeps recursion far from the stack's end).
const MAX_DEPTH: usize = 300;

struct Parser {
    toks: Vec<Token>,
    i: usize,
    depth: usize,
}

fn outside(pos: Pos, what: &str) -> ParseError {
    ParseError {
        outside: true,
        pos,
        message: format!("{what} is outside the supported fragment; {FRAGMENT}"),
    }
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.i.min(self.toks.len() - 1)].tok
    }
    fn peek2(&self) -> &Tok {
        &self.toks[(self.i + 1).min(self.toks.len() - 1)].tok
    }
    fn pos(&self) -> Pos {
        self.toks[self.i.min(self.toks.len() - 1)].pos
    }
    fn bump(&mut self) -> Tok {
        let t = self.peek().clone();
        if self.i < self.toks.len() - 1 {
            self.i += 1;
        }
        t
    }
    /// Skips to the end of the current statement (its `.` outside brackets, and a weak
    /// constraint's `[...]`).
    fn skip_statement(&mut self) {
        let mut depth = 0i32;
        loop {
            match self.bump() {
                Tok::Eof => return,
                Tok::LParen | Tok::LBrace | Tok::LBracket => depth += 1,
                Tok::RParen | Tok::RBrace | Tok::RBracket => depth -= 1,
                Tok::Dot if depth <= 0 => break,
                _ => {}
            }
        }
        if *self.peek() == Tok::LBracket {
            while !matches!(self.bump(), Tok::RBracket | Tok::Eof) {}
        }
    }

    fn unexpected(&self, expecting: &str) -> ParseError {
        ParseError {
            outside: false,
            pos: self.pos(),
            message: format!(
                "syntax error, unexpected {}, expecting {expecting}",
                self.peek().describe()
            ),
        }
    }
    fn expect(&mut self, t: Tok, expecting: &str) -> PResult<()> {
        if *self.peek() == t {
            self.bump();
            Ok(())
        } else {
            Err(self.unexpected(expecting))
        }
    }

    fn statement(&mut self, out: &mut Vec<Statement>) -> PResult<()> {
        let pos = self.pos();
        match self.peek().clone() {
            Tok::Directive(d) => self.directive(&d, pos, out),
            Tok::If => {
                self.bump();
                let body = self.body()?;
                out.push(Statement::Rule(Rule {
                    head: None,
                    body,
                    pos,
                }));
                Ok(())
            }
            Tok::WeakIf => Err(outside(pos, "a weak constraint (:~)")),
            Tok::LBrace => Err(outside(pos, "a choice rule ({...})")),
            Tok::Not => {
                self.bump();
                let _ = self.term()?;
                Err(outside(pos, "default negation in a rule head"))
            }
            _ => {
                let head_pos = self.pos();
                let paren = *self.peek() == Tok::LParen;
                let t = self.term()?;
                match self.peek() {
                    Tok::LBrace => return Err(outside(self.pos(), "a choice rule ({...})")),
                    Tok::Semi | Tok::Bar => {
                        return Err(outside(self.pos(), "a disjunctive head (; or |)"));
                    }
                    Tok::Colon => return Err(outside(self.pos(), "a conditional literal (:)")),
                    Tok::Eq | Tok::Ne | Tok::Lt | Tok::Le | Tok::Gt | Tok::Ge => {
                        return Err(outside(
                            self.pos(),
                            "a comparison or aggregate in a rule head",
                        ));
                    }
                    _ => {}
                }
                let head = self.term_to_atom(t, head_pos, paren, true)?;
                match self.peek() {
                    Tok::Dot => {
                        self.bump();
                        out.push(Statement::Rule(Rule {
                            head: Some(head),
                            body: vec![],
                            pos,
                        }));
                        Ok(())
                    }
                    Tok::If => {
                        self.bump();
                        let body = self.body()?;
                        out.push(Statement::Rule(Rule {
                            head: Some(head),
                            body,
                            pos,
                        }));
                        Ok(())
                    }
                    _ => Err(self.unexpected(". or :-")),
                }
            }
        }
    }

    fn signature(&mut self) -> PResult<(String, usize)> {
        let name = match self.peek() {
            Tok::Ident(n) => n.clone(),
            _ => return Err(self.unexpected("<IDENTIFIER>")),
        };
        self.bump();
        self.expect(Tok::Slash, "/")?;
        let arity = match self.peek() {
            Tok::Int(a) if *a >= 0 => *a as usize,
            _ => return Err(self.unexpected("<NUMBER>")),
        };
        self.bump();
        self.expect(Tok::Dot, ".")?;
        Ok((name, arity))
    }

    fn directive(&mut self, d: &str, pos: Pos, out: &mut Vec<Statement>) -> PResult<()> {
        self.bump();
        match d {
            "const" => {
                let name = match self.peek() {
                    Tok::Ident(n) => n.clone(),
                    _ => return Err(self.unexpected("<IDENTIFIER>")),
                };
                self.bump();
                self.expect(Tok::Eq, "=")?;
                let value = self.term()?;
                self.expect(Tok::Dot, ".")?;
                if *self.peek() == Tok::LBracket {
                    return Err(outside(
                        self.pos(),
                        "a #const modifier ([default] or [override])",
                    ));
                }
                out.push(Statement::Const { name, value, pos });
                Ok(())
            }
            "show" => {
                match (self.peek(), self.peek2()) {
                    (Tok::Dot, _) => {
                        self.bump();
                        out.push(Statement::Show { sig: None, pos });
                    }
                    (Tok::Ident(_), Tok::Slash) => {
                        let sig = self.signature()?;
                        out.push(Statement::Show {
                            sig: Some(sig),
                            pos,
                        });
                    }
                    (Tok::Minus, _) => {
                        return Err(outside(pos, "#show of a classically negated signature"));
                    }
                    _ => return Err(outside(pos, "#show of a term (#show t : body.)")),
                }
                Ok(())
            }
            "defined" => {
                let sig = self.signature()?;
                out.push(Statement::Defined { sig, pos });
                Ok(())
            }
            "minimize" | "minimise" | "maximize" | "maximise" => Err(outside(
                pos,
                "an optimisation statement (#minimize/#maximize)",
            )),
            "external" => Err(outside(pos, "an #external declaration")),
            "count" | "sum" | "sum+" | "min" | "max" => {
                Err(outside(pos, &format!("an aggregate (#{d})")))
            }
            "program" | "include" | "script" | "heuristic" | "project" | "edge" | "theory"
            | "true" | "false" | "inf" | "sup" | "infimum" | "supremum" | "base" => {
                Err(outside(pos, &format!("the #{d} directive")))
            }
            _ => Err(ParseError {
                outside: false,
                pos,
                message: format!("syntax error, unexpected #{d}"),
            }),
        }
    }

    fn body(&mut self) -> PResult<Vec<Literal>> {
        let mut body = Vec::new();
        if *self.peek() == Tok::Dot {
            self.bump();
            return Ok(body);
        }
        loop {
            self.literal(&mut body)?;
            match self.peek() {
                Tok::Comma | Tok::Semi => {
                    self.bump();
                }
                Tok::Dot => {
                    self.bump();
                    return Ok(body);
                }
                Tok::Colon => return Err(outside(self.pos(), "a conditional literal (:)")),
                Tok::LBrace => return Err(outside(self.pos(), "an aggregate or choice ({...})")),
                _ => return Err(self.unexpected(", or ; or .")),
            }
        }
    }

    fn literal(&mut self, out: &mut Vec<Literal>) -> PResult<()> {
        let pos = self.pos();
        match self.peek() {
            Tok::Not => {
                self.bump();
                if *self.peek() == Tok::Not {
                    return Err(outside(pos, "double negation (not not)"));
                }
                if let Tok::Directive(_) | Tok::LBrace = self.peek() {
                    return Err(outside(self.pos(), "a negated aggregate"));
                }
                let apos = self.pos();
                let paren = *self.peek() == Tok::LParen;
                let t = self.term()?;
                if let Tok::Eq | Tok::Ne | Tok::Lt | Tok::Le | Tok::Gt | Tok::Ge = self.peek() {
                    return Err(outside(pos, "a negated comparison"));
                }
                out.push(Literal::Neg(self.term_to_atom(t, apos, paren, false)?));
                Ok(())
            }
            Tok::LBrace => Err(outside(pos, "an aggregate ({...})")),
            _ => {
                let paren = *self.peek() == Tok::LParen;
                let t = self.term()?;
                if let Some(op) = self.cmp_op() {
                    if *self.peek() == Tok::LBrace {
                        return Err(outside(self.pos(), "an aggregate ({...})"));
                    }
                    let mut lhs = t;
                    let mut op = op;
                    loop {
                        let rhs = self.term()?;
                        out.push(Literal::Cmp {
                            lhs,
                            op,
                            rhs: rhs.clone(),
                            pos,
                        });
                        match self.cmp_op() {
                            Some(o) => {
                                op = o;
                                lhs = rhs;
                            }
                            None => return Ok(()),
                        }
                    }
                }
                if *self.peek() == Tok::LBrace {
                    return Err(outside(self.pos(), "an aggregate ({...})"));
                }
                out.push(Literal::Pos(self.term_to_atom(t, pos, paren, false)?));
                Ok(())
            }
        }
    }

    fn cmp_op(&mut self) -> Option<CmpOp> {
        let op = match self.peek() {
            Tok::Eq => CmpOp::Eq,
            Tok::Ne => CmpOp::Ne,
            Tok::Lt => CmpOp::Lt,
            Tok::Le => CmpOp::Le,
            Tok::Gt => CmpOp::Gt,
            Tok::Ge => CmpOp::Ge,
            _ => return None,
        };
        self.bump();
        Some(op)
    }

    /// A parsed term used as an atom: a constant or function term, not parenthesised.
    fn term_to_atom(&self, t: Term, pos: Pos, paren: bool, head: bool) -> PResult<Atom> {
        match t {
            Term::Func(name, args) if !paren => Ok(Atom { name, args, pos }),
            Term::Unary(UnOp::Neg, inner) if !paren && matches!(*inner, Term::Func(..)) => {
                Err(outside(pos, "classical negation (-p)"))
            }
            // Not an atom: as clingo, fail at the next token (a comparison could have followed).
            t => Err(ParseError {
                outside: false,
                pos: self.pos(),
                message: format!(
                    "syntax error, unexpected {}, expecting a comparison ({t} {} is not an atom)",
                    self.peek().describe(),
                    if head { "as rule head" } else { "in rule body" }
                ),
            }),
        }
    }

    // Terms, by increasing precedence (clingo's): `..`, `^`, `?`, `&`, `+ -`, `* / \`, `**`, unary.
    fn term(&mut self) -> PResult<Term> {
        self.guard(|p| p.term_inner())
    }

    fn term_inner(&mut self) -> PResult<Term> {
        let lo = self.binary(0)?;
        if *self.peek() == Tok::DotDot {
            self.bump();
            let hi = self.binary(0)?;
            return Ok(Term::Interval(Box::new(lo), Box::new(hi)));
        }
        Ok(lo)
    }

    fn binop(&self, level: usize) -> Option<BinOp> {
        let t = self.peek();
        let op = match (level, t) {
            (0, Tok::Caret) => BinOp::Xor,
            (1, Tok::Question) => BinOp::Or,
            (2, Tok::Amp) => BinOp::And,
            (3, Tok::Plus) => BinOp::Add,
            (3, Tok::Minus) => BinOp::Sub,
            (4, Tok::Star) => BinOp::Mul,
            (4, Tok::Slash) => BinOp::Div,
            (4, Tok::Backslash) => BinOp::Mod,
            _ => return None,
        };
        Some(op)
    }

    fn binary(&mut self, level: usize) -> PResult<Term> {
        if level == 5 {
            return self.power();
        }
        let mut lhs = self.binary(level + 1)?;
        while let Some(op) = self.binop(level) {
            self.bump();
            let rhs = self.binary(level + 1)?;
            lhs = Term::Binary(op, Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn power(&mut self) -> PResult<Term> {
        self.guard(|p| p.power_inner())
    }

    fn guard(&mut self, f: impl FnOnce(&mut Self) -> PResult<Term>) -> PResult<Term> {
        if self.depth >= MAX_DEPTH {
            return Err(ParseError {
                outside: false,
                pos: self.pos(),
                message: format!("term nested deeper than {MAX_DEPTH} levels"),
            });
        }
        self.depth += 1;
        let r = f(self);
        self.depth -= 1;
        r
    }

    fn power_inner(&mut self) -> PResult<Term> {
        let base = self.unary()?;
        if *self.peek() == Tok::Pow {
            self.bump();
            let exp = self.power()?;
            return Ok(Term::Binary(BinOp::Pow, Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }

    fn unary(&mut self) -> PResult<Term> {
        self.guard(|p| p.unary_inner())
    }

    fn unary_inner(&mut self) -> PResult<Term> {
        match self.peek() {
            Tok::Minus => {
                self.bump();
                if let Tok::Int(i) = *self.peek() {
                    self.bump();
                    return Ok(Term::Int(i.wrapping_neg()));
                }
                Ok(Term::Unary(UnOp::Neg, Box::new(self.unary()?)))
            }
            Tok::Tilde => {
                self.bump();
                Ok(Term::Unary(UnOp::Not, Box::new(self.unary()?)))
            }
            _ => self.primary(),
        }
    }

    /// Arguments up to `)`; returns them and whether a trailing comma was seen (allowed only
    /// in tuples, as `(t,)`, `(a,b,)` and `(,)`).
    fn args(&mut self, tuple: bool) -> PResult<(Vec<Term>, bool)> {
        let (close, close_str) = (Tok::RParen, ")");
        let mut args = Vec::new();
        if *self.peek() == close {
            self.bump();
            return Ok((args, false));
        }
        if tuple && *self.peek() == Tok::Comma && *self.peek2() == close {
            self.bump();
            self.bump();
            return Ok((args, true));
        }
        loop {
            args.push(self.term()?);
            match self.peek() {
                Tok::Comma => {
                    self.bump();
                    if tuple && *self.peek() == close {
                        self.bump();
                        return Ok((args, true));
                    }
                }
                t if *t == close => {
                    self.bump();
                    return Ok((args, false));
                }
                Tok::Semi => return Err(outside(self.pos(), "pooling (;) in arguments")),
                Tok::Colon => return Err(outside(self.pos(), "a conditional literal (:)")),
                _ => return Err(self.unexpected(&format!(", or {close_str}"))),
            }
        }
    }

    fn primary(&mut self) -> PResult<Term> {
        let pos = self.pos();
        if matches!(self.peek(), Tok::Eof) {
            return Err(self.unexpected("a term"));
        }
        match self.bump() {
            Tok::Int(i) => Ok(Term::Int(i)),
            Tok::Str(s) => Ok(Term::Str(s)),
            Tok::Var(v) => Ok(Term::Var(v, pos)),
            Tok::Anon => Ok(Term::Anon(pos)),
            Tok::Ident(name) => {
                if *self.peek() == Tok::LParen {
                    self.bump();
                    let (args, _) = self.args(false)?;
                    Ok(Term::Func(name, args))
                } else {
                    Ok(Term::Func(name, vec![]))
                }
            }
            Tok::LParen => {
                let (mut args, trailing) = self.args(true)?;
                if args.len() == 1 && !trailing {
                    Ok(args.pop().unwrap_or(Term::Int(0)))
                } else {
                    Ok(Term::Tuple(args))
                }
            }
            Tok::Bar => {
                let t = self.term()?;
                self.expect(Tok::Bar, "|")?;
                Ok(Term::Unary(UnOp::Abs, Box::new(t)))
            }
            Tok::At => Err(outside(pos, "an external function call (@f)")),
            Tok::Directive(d) => match d.as_str() {
                "count" | "sum" | "sum+" | "min" | "max" => {
                    Err(outside(pos, &format!("an aggregate (#{d})")))
                }
                "inf" | "sup" | "infimum" | "supremum" => {
                    Err(outside(pos, &format!("the special term #{d}")))
                }
                "true" | "false" => Err(outside(pos, &format!("the literal #{d}"))),
                _ => Err(ParseError {
                    outside: false,
                    pos,
                    message: format!("syntax error, unexpected #{d}"),
                }),
            },
            _ => {
                self.i -= 1;
                Err(self.unexpected("a term"))
            }
        }
    }
}

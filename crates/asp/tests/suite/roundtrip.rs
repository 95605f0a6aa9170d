//! Property tests: the parser never panics; printing a parsed program and parsing it again
//! gives the same program.

use proptest::prelude::*;
use srdqn_asp::Program;
use srdqn_asp::ast::{Atom, BinOp, CmpOp, Literal, Rule, Statement, Term, UnOp};

const VOCAB: &[&str] = &[
    "p",
    "q(",
    "X",
    "_",
    "Y",
    "1",
    "-",
    "+",
    "*",
    "/",
    "\\",
    "**",
    "(",
    ")",
    ",",
    ";",
    ".",
    ":-",
    "not",
    "<",
    "<=",
    "=",
    "!=",
    "\"s\"",
    "..",
    "#const",
    "#show",
    "/",
    "{",
    "}",
    "|",
    ":",
    "%",
    "%*",
    "*%",
    "\n",
    " ",
    "#count",
    "f(",
    "~",
    "&",
    "?",
    "^",
    "0x1f",
    "@",
    "$",
    "\"",
    "2147483648",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn parser_never_panics_on_arbitrary_text(s in "\\PC*") {
        let _ = Program::parse_str("x.lp", &s).map(|p| srdqn_asp::Reasoner::new(&p, &[]));
    }

    #[test]
    fn parser_never_panics_on_token_soup(toks in prop::collection::vec(prop::sample::select(VOCAB), 0..40)) {
        let s = toks.concat();
        if let Ok(p) = Program::parse_str("x.lp", &s)
            && let Ok(mut r) = srdqn_asp::Reasoner::new(&p, &[])
        {
            let _ = r.solve();
        }
    }

    #[test]
    fn printing_then_parsing_gives_the_same_program(stmts in prop::collection::vec(statement(), 0..8)) {
        let program = srdqn_asp::ast::Program { statements: stmts };
        let printed = program.to_string();
        let parsed = Program::parse_str("x.lp", &printed).map_err(|e| TestCaseError::fail(format!("{e}\n{printed}")))?;
        prop_assert_eq!(strip(parsed.ast().clone()), strip(program), "{}", printed);
    }
}

fn p0() -> srdqn_asp::Pos {
    srdqn_asp::Pos::default()
}

/// The program with every position reset, to compare structure.
fn strip(mut p: srdqn_asp::ast::Program) -> srdqn_asp::ast::Program {
    fn term(t: &mut Term) {
        match t {
            Term::Var(_, pos) | Term::Anon(pos) => *pos = p0(),
            Term::Func(_, a) | Term::Tuple(a) => a.iter_mut().for_each(term),
            Term::Unary(_, x) => term(x),
            Term::Binary(_, a, b) | Term::Interval(a, b) => {
                term(a);
                term(b);
            }
            Term::Int(_) | Term::Str(_) => {}
        }
    }
    fn atom(a: &mut Atom) {
        a.pos = p0();
        a.args.iter_mut().for_each(term);
    }
    for s in &mut p.statements {
        match s {
            Statement::Rule(r) => {
                r.pos = p0();
                if let Some(h) = &mut r.head {
                    atom(h);
                }
                for l in &mut r.body {
                    match l {
                        Literal::Pos(a) | Literal::Neg(a) => atom(a),
                        Literal::Cmp { lhs, rhs, pos, .. } => {
                            *pos = p0();
                            term(lhs);
                            term(rhs);
                        }
                    }
                }
            }
            Statement::Const { value, pos, .. } => {
                *pos = p0();
                term(value);
            }
            Statement::Show { pos, .. } | Statement::Defined { pos, .. } => *pos = p0(),
        }
    }
    p
}

fn ident() -> impl Strategy<Value = String> {
    prop::sample::select(vec!["a", "b", "key_red", "f", "g", "notx", "_c", "x'"])
        .prop_map(String::from)
}

fn term() -> impl Strategy<Value = Term> {
    let leaf = prop_oneof![
        any::<i32>().prop_map(Term::Int),
        "[a-z \"\\\\\n]{0,4}".prop_map(Term::Str),
        prop::sample::select(vec!["X", "Y", "_Z", "W'"]).prop_map(|v| Term::Var(v.into(), p0())),
        Just(Term::Anon(p0())),
        ident().prop_map(|n| Term::Func(n, vec![])),
    ];
    leaf.prop_recursive(3, 16, 3, |inner| {
        prop_oneof![
            (ident(), prop::collection::vec(inner.clone(), 1..3))
                .prop_map(|(n, a)| Term::Func(n, a)),
            prop::collection::vec(inner.clone(), 0..3).prop_map(Term::Tuple),
            (
                prop::sample::select(vec![UnOp::Neg, UnOp::Abs, UnOp::Not]),
                inner.clone()
            )
                .prop_map(|(o, t)| Term::Unary(o, Box::new(t))),
            (
                prop::sample::select(vec![
                    BinOp::Add,
                    BinOp::Sub,
                    BinOp::Mul,
                    BinOp::Div,
                    BinOp::Mod,
                    BinOp::Pow,
                    BinOp::And,
                    BinOp::Or,
                    BinOp::Xor
                ]),
                inner.clone(),
                inner
            )
                .prop_map(|(o, a, b)| Term::Binary(o, Box::new(a), Box::new(b))),
        ]
    })
}

fn atom() -> impl Strategy<Value = Atom> {
    (ident(), prop::collection::vec(term(), 0..3)).prop_map(|(name, args)| Atom {
        name,
        args,
        pos: p0(),
    })
}

fn literal() -> impl Strategy<Value = Literal> {
    prop_oneof![
        atom().prop_map(Literal::Pos),
        atom().prop_map(Literal::Neg),
        (
            term(),
            prop::sample::select(vec![
                CmpOp::Eq,
                CmpOp::Ne,
                CmpOp::Lt,
                CmpOp::Le,
                CmpOp::Gt,
                CmpOp::Ge
            ]),
            term()
        )
            .prop_map(|(lhs, op, rhs)| Literal::Cmp {
                lhs,
                op,
                rhs,
                pos: p0()
            }),
    ]
}

fn statement() -> impl Strategy<Value = Statement> {
    prop_oneof![
        4 => (prop::option::of(atom()), prop::collection::vec(literal(), 0..4))
            .prop_map(|(head, body)| Statement::Rule(Rule { head, body, pos: p0() })),
        1 => (ident(), term()).prop_map(|(name, value)| Statement::Const { name, value, pos: p0() }),
        1 => prop::option::of((ident(), 0usize..4)).prop_map(|sig| Statement::Show { sig, pos: p0() }),
        1 => (ident(), 0usize..4).prop_map(|sig| Statement::Defined { sig, pos: p0() }),
    ]
}

#[test]
fn printing_parsed_fixture_programs_then_parsing_gives_the_same_program() {
    for c in crate::differential::cases("random_programs.txt")
        .iter()
        .chain(&crate::differential::cases("malformed.txt"))
    {
        let Ok(p) = Program::parse_str("x.lp", &c.program) else {
            continue;
        };
        let printed = p.ast().to_string();
        let again = Program::parse_str("x.lp", &printed)
            .unwrap_or_else(|e| panic!("{}: {e}\n{printed}", c.name));
        assert_eq!(
            strip(again.ast().clone()),
            strip(p.ast().clone()),
            "{}:\n{printed}",
            c.name
        );
    }
}

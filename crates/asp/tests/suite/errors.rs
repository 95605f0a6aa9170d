//! Rejected programs: the error names the construct, the place and the fragment.

use crate::error;
use srdqn_asp::{Program, Reasoner, Severity};

#[test]
fn syntax_error_is_reported_at_the_unexpected_token() {
    let e = error("a.\nb :- a\nc.\n");
    assert_eq!((e.line, e.col), (3, 1));
    assert!(
        e.message
            .starts_with("syntax error, unexpected <IDENTIFIER>"),
        "{}",
        e.message
    );
    assert_eq!(
        e.to_string().lines().next().unwrap(),
        format!("test.lp:3:1: error: {}", e.message)
    );
}

#[test]
fn unsafe_variables_are_named_with_their_positions() {
    let e = error("q(1).\np(X, Y) :- q(X), not r(Y), Z < 3.");
    assert_eq!((e.line, e.col), (2, 1));
    assert!(
        e.message.starts_with("unsafe variables in:"),
        "{}",
        e.message
    );
    let notes: Vec<String> = e
        .notes
        .iter()
        .map(|(_, l, c, t)| format!("{l}:{c} {t}"))
        .collect();
    assert_eq!(notes, ["2:6 'Y' is unsafe", "2:28 'Z' is unsafe"]);
}

#[test]
fn constructs_outside_the_fragment_are_named() {
    for (src, what, line) in [
        ("a.\n{ b } :- a.", "choice rule", 2),
        ("a ; b.", "disjunctive head", 1),
        ("a | b.", "disjunctive head", 1),
        (
            "p(1).\nn(N) :- N = #count { X : p(X) }.",
            "aggregate (#count)",
            2,
        ),
        ("#minimize { 1 : a }.", "optimisation", 1),
        ("#external a.", "#external", 1),
        ("a :- not not b.", "double negation", 1),
        ("-a.", "classical negation", 1),
        ("a :- b : c.", "conditional literal", 1),
        ("p(1;2).", "pooling", 1),
        (":~ a. [1]", "weak constraint", 1),
        ("p(X) :- q(X), X = 1..3.\nq(1).", "interval", 1),
    ] {
        let e = error(src);
        assert!(e.message.contains(what), "{src}: {}", e.message);
        assert!(
            e.message.contains("stratified normal programs"),
            "{src}: {}",
            e.message
        );
        assert_eq!(e.line, line, "{src}");
    }
}

#[test]
fn negation_through_recursion_names_the_cycle() {
    let e = error("p :- not q.\nq :- r.\nr :- p.");
    assert!(
        e.message.contains("negation through recursion"),
        "{}",
        e.message
    );
    assert!(e.message.contains("p/0, q/0, r/0"), "{}", e.message);
    assert_eq!((e.line, e.col), (1, 10));
}

#[test]
fn constant_problems_are_errors() {
    assert!(
        error("#const n = 1.\n#const n = 2.")
            .message
            .contains("redefinition of constant")
    );
    assert!(
        error("#const a = b.\n#const b = a.\np(a).")
            .message
            .contains("cyclic constant definition")
    );
}

#[test]
fn undefined_atoms_are_infos_except_inputs() {
    let p = Program::parse_str("i.lp", "a :- b.\nc :- not d, e.").unwrap();
    let r = Reasoner::new(&p, &[("e", 0)]).unwrap();
    let infos: Vec<String> = r.infos().iter().map(|d| d.to_string()).collect();
    assert_eq!(
        infos,
        [
            "i.lp:1:6: info: atom does not occur in any rule head: b",
            "i.lp:2:10: info: atom does not occur in any rule head: d"
        ]
    );
    assert!(r.infos().iter().all(|d| d.severity == Severity::Info));
    let p = Program::parse_str("s.lp", "a.\n#show a/0.\n#show b/1.\n#show c/0.").unwrap();
    let r = Reasoner::new(&p, &[("c", 0)]).unwrap();
    let infos: Vec<String> = r.infos().iter().map(|d| d.to_string()).collect();
    assert_eq!(
        infos,
        ["s.lp:3:1: info: no atoms over signature occur in program: b/1"]
    );
}

#[test]
fn errors_in_later_files_name_that_file() {
    let e = Program::parse(&[("one.lp", "a.\n"), ("two.lp", "b :- .\nc :- a,.\n")]).unwrap_err();
    let first = e.first().expect("an error has diagnostics");
    assert_eq!((first.file.as_str(), first.line), ("two.lp", 2));
}

#[test]
fn lexer_errors_are_reported() {
    let e = error("p(1).\np($).");
    assert_eq!((e.line, e.col), (2, 3));
    assert!(e.message.contains("lexer error"));
    assert!(error("p(\"abc").message.contains("lexer error"));
    assert!(error("%* never closed").message.contains("unterminated"));
}

#[test]
fn huge_intervals_are_refused_not_expanded() {
    assert!(
        error("p(-2147483648..2147483647).")
            .message
            .contains("stand for more than")
    );
    assert!(
        error("p(1..3000, 1..3000).")
            .message
            .contains("stand for more than")
    );
}

#[test]
fn a_later_syntax_error_comes_first_then_the_constructs_outside_the_fragment() {
    let e = Program::parse_str("s.lp", "{ a }.\nb :- not a.\nc :- b d.\n").unwrap_err();
    assert_eq!(e.diagnostics.len(), 2);
    assert!(e.diagnostics[0].message.starts_with("syntax error"), "{e}");
    assert_eq!(e.diagnostics[0].line, 3);
    assert!(e.diagnostics[1].message.contains("choice rule"), "{e}");
    // Without the syntax error, every such construct is reported.
    let e = Program::parse_str("s.lp", "{ a }.\nb ; c.\nd.\n").unwrap_err();
    let lines: Vec<u32> = e.diagnostics.iter().map(|d| d.line).collect();
    assert_eq!(lines, [1, 2]);
}

#[test]
fn intervals_under_arithmetic_are_refused() {
    assert!(error("p((1..3)+1).").message.contains("under arithmetic"));
}

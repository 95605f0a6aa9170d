//! Provenance: the ground rules that fired, from the reasoner's own evaluation — comparisons,
//! arithmetic and negation included (a rule whose comparison fails did not fire).

use srdqn_asp::{Program, Reasoner};

fn fired(text: &str) -> Vec<(String, Vec<(String, String)>)> {
    let program = Program::parse_str("p.lp", text).unwrap();
    let mut r = Reasoner::new(&program, &[]).unwrap();
    r.solve();
    let mut out: Vec<_> = r
        .fired()
        .into_iter()
        .filter(|f| !f.rule.starts_with("p("))
        .map(|f| (f.head, f.bindings))
        .collect();
    out.sort();
    out
}

fn b(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[test]
fn comparisons_arithmetic_and_negation_decide_what_fired() {
    let got = fired(
        "p(1). p(2). p(3).
         q(X) :- p(X), X != 2.
         r(X, Y) :- p(X), Y = X + 1, not q(Y).",
    );
    let expected = vec![
        ("q(1)".to_string(), b(&[("X", "1")])),
        ("q(3)".to_string(), b(&[("X", "3")])),
        ("r(1,2)".to_string(), b(&[("X", "1"), ("Y", "2")])),
        ("r(3,4)".to_string(), b(&[("X", "3"), ("Y", "4")])),
    ];
    assert_eq!(got, expected);
}

#[test]
fn every_grounding_of_a_rule_is_listed_once_with_its_position() {
    let program = Program::parse_str(
        "p.lp",
        "e(a, b). e(b, c).\nreach(X, Y) :- e(X, Y).\nreach(X, Z) :- reach(X, Y), e(Y, Z).",
    )
    .unwrap();
    let mut r = Reasoner::new(&program, &[]).unwrap();
    r.solve();
    let fired = r.fired();
    let heads: Vec<(&str, u32)> = fired
        .iter()
        .filter(|f| f.rule.starts_with("reach"))
        .map(|f| (f.head.as_str(), f.pos.line))
        .collect();
    let mut heads = heads;
    heads.sort();
    assert_eq!(
        heads,
        [("reach(a,b)", 2), ("reach(a,c)", 3), ("reach(b,c)", 2)]
    );
}

//! The per-query API: inputs replaced between queries, answers read by predicate.

use srdqn_asp::{Outcome, Program, QueryError, Reasoner};

fn reasoner(src: &str, inputs: &[(&str, usize)]) -> Reasoner {
    Reasoner::new(&Program::parse_str("q.lp", src).unwrap(), inputs).unwrap()
}

#[test]
fn queries_do_not_leak_into_each_other() {
    let mut r = reasoner(
        "reach(X) :- start(X).\nreach(Y) :- reach(X), edge(X,Y).\n:- reach(bad).",
        &[("start", 1), ("edge", 2)],
    );
    let (start, edge, reach) = (
        r.predicate("start", 1).unwrap(),
        r.predicate("edge", 2).unwrap(),
        r.predicate("reach", 1).unwrap(),
    );
    let [a, b, c, bad] = ["a", "b", "c", "bad"].map(|s| r.constant(s));

    r.clear_inputs();
    r.add_fact(start, &[a]).unwrap();
    r.add_fact(edge, &[a, b]).unwrap();
    r.add_fact(edge, &[b, c]).unwrap();
    assert_eq!(r.solve(), Outcome::Satisfiable);
    let names = |r: &Reasoner| {
        let mut v: Vec<String> = r
            .atoms(reach)
            .map(|t| r.symbols().display(t[0]).to_string())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&r), ["a", "b", "c"]);

    r.clear_inputs();
    r.add_fact(start, &[b]).unwrap();
    r.add_fact(edge, &[b, bad]).unwrap();
    assert_eq!(r.solve(), Outcome::Unsatisfiable);

    r.clear_inputs();
    r.add_fact(start, &[c]).unwrap();
    assert_eq!(r.solve(), Outcome::Satisfiable);
    assert_eq!(names(&r), ["c"]);
    // Solving again without changes gives the same answer.
    assert_eq!(r.solve(), Outcome::Satisfiable);
    assert_eq!(names(&r), ["c"]);
}

#[test]
fn facts_may_be_added_after_a_solve() {
    let mut r = reasoner("q(X) :- p(X).", &[("p", 1)]);
    let (p, q) = (r.predicate("p", 1).unwrap(), r.predicate("q", 1).unwrap());
    let one = r.symbols_mut().int(1);
    let two = r.symbols_mut().int(2);
    r.clear_inputs();
    r.add_fact(p, &[one]).unwrap();
    r.solve();
    r.add_fact(p, &[two]).unwrap();
    r.solve();
    assert_eq!(r.atoms(q).count(), 2);
}

#[test]
fn program_facts_stay_and_input_independent_rules_hold() {
    let mut r = reasoner(
        "base(1..3). sq(X*X) :- base(X). hit(X) :- sq(X), in(X).",
        &[("in", 1)],
    );
    let (input, hit, sq) = (
        r.predicate("in", 1).unwrap(),
        r.predicate("hit", 1).unwrap(),
        r.predicate("sq", 1).unwrap(),
    );
    for v in [4, 5, 9] {
        r.clear_inputs();
        let s = r.symbols_mut().int(v);
        r.add_fact(input, &[s]).unwrap();
        r.solve();
        assert_eq!(r.atoms(sq).count(), 3);
        assert_eq!(r.atoms(hit).count(), usize::from(v != 5));
    }
}

#[test]
fn misuse_is_an_error_not_a_panic() {
    let mut r = reasoner("q(X) :- p(X).", &[("p", 1)]);
    let (p, q) = (r.predicate("p", 1).unwrap(), r.predicate("q", 1).unwrap());
    let a = r.constant("a");
    assert!(matches!(r.add_fact(q, &[a]), Err(QueryError::NotInput(_))));
    assert!(matches!(
        r.add_fact(p, &[a, a]),
        Err(QueryError::Arity {
            arity: 1,
            got: 2,
            ..
        })
    ));
    assert!(matches!(
        r.add_fact(p, &[srdqn_asp::Sym(1 << 30)]),
        Err(QueryError::UnknownSymbol(_))
    ));
    assert_eq!(r.predicate("p", 2), None);
}

#[test]
fn plans_are_explained_with_the_rules_variable_names() {
    let r = reasoner(
        "t(X,Y) :- e(X,Y).\nt(X,Z) :- t(X,Y), e(Y,Z), not b(Z).",
        &[("e", 2), ("b", 1)],
    );
    let text = r.explain();
    assert!(
        text.contains("stratum 0 {t/2} (per query, recursive)"),
        "{text}"
    );
    assert!(
        text.contains("for each t(X!,Y!) in recent tuples"),
        "{text}"
    );
    assert!(text.contains("for each e(Y,Z!) in all tuples"), "{text}");
    assert!(text.contains("if not b(Z)"), "{text}");
}

#[test]
fn an_input_predicate_may_also_have_rules_and_program_facts() {
    let mut r = reasoner(
        "door(d0).\ndoor(X) :- painted(X).\npainted(d9) :- door(d1).\nn(X) :- door(X).",
        &[("door", 1)],
    );
    let (door, n) = (
        r.predicate("door", 1).unwrap(),
        r.predicate("n", 1).unwrap(),
    );
    let names = |r: &Reasoner| {
        let mut v: Vec<String> = r
            .atoms(n)
            .map(|t| r.symbols().display(t[0]).to_string())
            .collect();
        v.sort();
        v
    };
    let d1 = r.constant("d1");
    let d2 = r.constant("d2");
    r.clear_inputs();
    r.add_fact(door, &[d1]).unwrap();
    r.solve();
    assert_eq!(names(&r), ["d0", "d1", "d9"]);
    r.clear_inputs();
    r.add_fact(door, &[d2]).unwrap();
    r.solve();
    assert_eq!(names(&r), ["d0", "d2"]);
}

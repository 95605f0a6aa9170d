//! Hand-written programs with their answer sets (each checked against clingo 5.8.3 by hand).

use crate::{answer, check};

#[test]
fn facts_rules_and_negation() {
    check("a. b :- a. c :- not a. d :- not c.", "a b d");
}

#[test]
fn predicates_differ_by_arity() {
    check("p(1). p. q :- p(1,2). r :- p.", "p(1) p r");
}

#[test]
fn recursion_reaches_the_fixpoint() {
    check(
        "e(1,2). e(2,3). e(3,1). e(3,4). t(X,Y) :- e(X,Y). t(X,Z) :- t(X,Y), e(Y,Z). #show t/2.",
        "t(1,1) t(1,2) t(1,3) t(1,4) t(2,1) t(2,2) t(2,3) t(2,4) t(3,1) t(3,2) t(3,3) t(3,4)",
    );
}

#[test]
fn nonlinear_recursion_matches_linear() {
    check(
        "e(1,2). e(2,3). e(3,4). t(X,Y) :- e(X,Y). t(X,Z) :- t(X,Y), t(Y,Z). #show t/2.",
        "t(1,2) t(1,3) t(1,4) t(2,3) t(2,4) t(3,4)",
    );
}

#[test]
fn negation_over_a_lower_stratum() {
    check(
        "n(1..4). e(1,2). r(1). r(Y) :- r(X), e(X,Y). u(X) :- n(X), not r(X). #show u/1.",
        "u(3) u(4)",
    );
}

#[test]
fn order_of_terms_across_kinds() {
    check(
        "t(-3). t(1). t(a). t(\"s\"). t(f(1)). lt(X,Y) :- t(X), t(Y), X < Y. #show lt/2.",
        "lt(-3,1) lt(-3,a) lt(-3,\"s\") lt(-3,f(1)) lt(1,a) lt(1,\"s\") lt(1,f(1)) lt(a,\"s\") lt(a,f(1)) lt(\"s\",f(1))",
    );
    // Functions: by arity, then name, then arguments.
    check(
        "t(g(0)). t(f(1,1)). t(f(a)). lt(X,Y) :- t(X), t(Y), X < Y. #show lt/2.",
        "lt(f(a),g(0)) lt(f(a),f(1,1)) lt(g(0),f(1,1))",
    );
}

#[test]
fn arithmetic_and_assignment() {
    check(
        "p(1..3). q(Y) :- p(X), Y = X*2-1. #show q/1.",
        "q(1) q(3) q(5)",
    );
    check(
        "p(7). q(X/2, X\\2, -X/2, (-7)\\2) :- p(X). #show q/4.",
        "q(3,1,-3,-1)",
    );
    check("p(a). q(X+1) :- p(X). #show q/1.", "");
}

#[test]
fn unification_through_equality_and_functions() {
    check(
        "p(f(1,a)). q(X,Y) :- p(f(X,Y)). r(Y) :- p(X), f(Y,_) = X. #show q/2. #show r/1.",
        "q(1,a) r(1)",
    );
}

#[test]
fn anonymous_variables_in_negation_project() {
    check(
        "p(1). q :- not r(_). s :- not p(_). #show q/0. #show s/0.",
        "q",
    );
}

#[test]
fn constants_and_intervals() {
    check(
        "#const n = 2. #const m = n + 1. p(1..m). q(n).",
        "p(1) p(2) p(3) q(2)",
    );
    check("p(1..2, a..b).", "");
    check("p(3..1).", "");
}

#[test]
fn show_nothing_and_show_signatures() {
    check("#show. p.", "");
    check("p. q. #show p/0.", "p");
}

#[test]
fn violated_constraint_is_unsatisfiable() {
    assert_eq!(answer("a. :- a.").unwrap(), None);
    assert_eq!(
        answer("p(1..3). :- p(X), X > 3.").unwrap(),
        Some(vec!["p(1)".into(), "p(2)".into(), "p(3)".into()])
    );
}

#[test]
fn comments_are_ignored() {
    check("% line\na. %* block\n spanning :- lines *% b :- a.", "a b");
}

#[test]
fn strings_print_escaped() {
    check("p(\"a\\\"b\\\\c\\n\").", "p(\"a\\\"b\\\\c\\n\")");
}

#[test]
fn several_files_are_one_program() {
    let p = srdqn_asp::Program::parse(&[("a.lp", "a. c :- b."), ("b.lp", "b :- a.")]).unwrap();
    let mut r = srdqn_asp::Reasoner::new(&p, &[]).unwrap();
    r.solve();
    assert_eq!(r.shown_atoms(), ["a", "b", "c"]);
}

#[test]
fn linear_terms_are_solved_for_their_variable() {
    check("p(1..6). q(X) :- p(2*(X+1)). #show q/1.", "q(0) q(1) q(2)");
    check(
        "p(-6..6). q(X) :- p(1-X). #show q/1.",
        "q(-5) q(-4) q(-3) q(-2) q(-1) q(0) q(1) q(2) q(3) q(4) q(5) q(6) q(7)",
    );
    check("p(1..6). q(X) :- p(3*X-1). #show q/1.", "q(1) q(2)");
    check("p(f(3)). q(X) :- p(f(X+1)). #show q/1.", "q(2)");
    check("p(3). q(X) :- Y = X+1, p(Y). #show q/1.", "q(2)");
    check("p(a). q(X) :- p(X+1). #show q/1.", "");
}

#[test]
fn nonlinear_arithmetic_does_not_bind() {
    for src in [
        "p(1..6). q(X) :- p(X+X).",
        "p(1). r(1). q(X,Y) :- p(X+Y), r(Y).",
        "p(1). q(X) :- p(X*0).",
        "p(1). q(X) :- p(X/2).",
        "p(1). q(X) :- p(|X|).",
    ] {
        assert!(
            crate::error(src).message.starts_with("unsafe variables"),
            "{src}"
        );
    }
}

#[test]
fn signed_terms_and_tuples() {
    // clingo: positive before negative, then arity, name, arguments; `-` flips tuples too.
    check(
        "t(-(1,2)). t(-f(1)). t(f(1,2)). t(-a). t((1,2)). lt(X,Y) :- t(X), t(Y), X < Y. #show lt/2.",
        "lt((1,2),-(1,2)) lt((1,2),-f(1)) lt((1,2),f(1,2)) lt(-a,(1,2)) lt(-a,-(1,2)) lt(-a,-f(1)) lt(-a,f(1,2)) lt(-f(1),-(1,2)) lt(f(1,2),-(1,2)) lt(f(1,2),-f(1))",
    );
    check(
        "p(-(-(1,2))). p((1,2,)). p((,)). p(-\"s\").",
        "p((1,2)) p(())",
    );
    assert!(crate::error("p(1,).").message.contains("syntax error"));
}

#[test]
fn signed_patterns_match_like_clingo() {
    check(
        "p(f(\"s\")). p(key_red). p((b,2)). p(\"s\"). p(3). q(W) :- p(-W). #show q/1.",
        "q(-f(\"s\")) q(-key_red) q(-(b,2)) q(-3)",
    );
    check(
        "p(-f(1)). p(f(2)). p(-(1,2)). q(X) :- p(-f(X)). r(X) :- p(-(X,_)). #show q/1. #show r/1.",
        "q(1) r(1)",
    );
}

#[test]
fn arithmetic_over_variables_bound_in_the_same_atom() {
    check(
        "p(-1,1). p(-3,1). p(0,1). p(2,-2). q(Y) :- p(Y,-Y). #show q/1.",
        "q(-1) q(2)",
    );
    check(
        "p(1,2). p(2,2). p(f(3,4)). q(X) :- p(X,X+1). r(X) :- p(f(X,X+1)). #show q/1. #show r/1.",
        "q(1) r(3)",
    );
    check(
        "p(1). q(X) :- p(X), f(Y, Y*2) = f(2, 4), X < Y. #show q/1.",
        "q(1)",
    );
}

#[test]
fn large_recursive_relations_join_through_indexes() {
    // A chain of 200 nodes: the nonlinear closure has 200 * 199 / 2 pairs.
    let src = "n(1..200). e(X,X+1) :- n(X), n(X+1). t(X,Y) :- e(X,Y). t(X,Z) :- t(X,Y), t(Y,Z). c(X) :- t(1,X).";
    let p = srdqn_asp::Program::parse_str("chain.lp", src).unwrap();
    let mut r = srdqn_asp::Reasoner::new(&p, &[]).unwrap();
    r.solve();
    let count = |n: &str, a: usize| r.atoms(r.predicate(n, a).unwrap()).count();
    assert_eq!(count("t", 2), 200 * 199 / 2);
    assert_eq!(count("c", 1), 199);
    assert!(
        r.explain().contains("for each t(Y,Z!) in all tuples"),
        "{}",
        r.explain()
    );
}

#[test]
fn lexical_details_as_clingo() {
    check("a. %* x %* nested *% still comment *% b.", "a b");
    assert!(crate::error("p(007).").message.contains("syntax error"));
    check("p(0x1F). p(0o17). p(0b101). p(0).", "p(31) p(15) p(5) p(0)");
    // `^` binds loosest, then `?`, then `&`.
    check("p(X) :- X = 1 ? 2 ^ 3. q(X) :- X = 1 ^ 2 & 3.", "p(0) q(3)");
}

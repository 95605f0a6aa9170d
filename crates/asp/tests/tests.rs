//! Integration tests, one binary: topic modules share the helpers below.

#[path = "suite/answers.rs"]
mod answers;
#[path = "suite/differential.rs"]
mod differential;
#[path = "suite/errors.rs"]
mod errors;
#[path = "suite/per_query.rs"]
mod per_query;
#[path = "suite/provenance.rs"]
mod provenance;
#[path = "suite/roundtrip.rs"]
mod roundtrip;

use srdqn_asp::{Error, Outcome, Program, Reasoner};

/// The shown atoms of a program's answer set (sorted), or `None` when unsatisfiable.
pub fn answer(src: &str) -> Result<Option<Vec<String>>, Error> {
    let p = Program::parse_str("test.lp", src)?;
    let mut r = Reasoner::new(&p, &[])?;
    Ok(match r.solve() {
        Outcome::Satisfiable => Some(r.shown_atoms()),
        Outcome::Unsatisfiable => None,
    })
}

/// Asserts the answer of `src` is exactly the space-separated atoms of `expect`.
pub fn check(src: &str, expect: &str) {
    let got = answer(src).unwrap_or_else(|e| panic!("{src}\nrejected:\n{e}"));
    let mut want: Vec<String> = expect.split_whitespace().map(String::from).collect();
    want.sort();
    assert_eq!(got, Some(want), "program:\n{src}");
}

/// The first error of `src` (panics when accepted).
pub fn error(src: &str) -> srdqn_asp::Diagnostic {
    match answer(src) {
        Ok(a) => panic!("accepted, answer {a:?}:\n{src}"),
        Err(e) => e.first().expect("an error has diagnostics").clone(),
    }
}

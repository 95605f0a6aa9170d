//! `srdqn reason`: clingo's output format and exit codes.

use std::process::Command;

fn reason(files: &[(&str, &str)], facts: Option<&str>) -> (i32, String, String) {
    let dir = std::env::temp_dir().join(format!(
        "srdqn-reason-{}-{}",
        std::process::id(),
        files[0].0
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_srdqn"));
    cmd.arg("reason");
    for (name, text) in files {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        cmd.arg(p);
    }
    if let Some(f) = facts {
        let p = dir.join("facts.lp");
        std::fs::write(&p, f).unwrap();
        cmd.arg("--facts").arg(p);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn satisfiable_prints_answer_and_exits_10() {
    let (code, out, _) = reason(
        &[
            ("a.lp", "p(X) :- q(X), not r(X).\n"),
            ("b.lp", "r(2).\n#show p/1.\n"),
        ],
        Some("q(1). q(2). q(3)."),
    );
    assert_eq!(code, 10);
    assert_eq!(out, "Answer: 1\np(1) p(3)\nSATISFIABLE\n");
}

#[test]
fn unsatisfiable_exits_20() {
    let (code, out, _) = reason(&[("u.lp", "a. :- a.\n")], None);
    assert_eq!(code, 20);
    assert_eq!(out, "UNSATISFIABLE\n");
}

#[test]
fn input_error_names_file_line_column_and_exits_65() {
    let (code, out, err) = reason(&[("bad.lp", "a.\nb :- a\nc.\n")], None);
    assert_eq!(code, 65);
    assert!(out.is_empty());
    assert!(err.contains("bad.lp:3:1: error: syntax error"), "{err}");
}

#[test]
fn unsafe_rule_is_an_input_error() {
    let (code, _, err) = reason(&[("unsafe.lp", "p(X) :- not q(X).\n")], None);
    assert_eq!(code, 65);
    assert!(
        err.contains("unsafe.lp:1:1: error: unsafe variables in: p(X) :- not q(X)."),
        "{err}"
    );
    assert!(err.contains("unsafe.lp:1:3: note: 'X' is unsafe"), "{err}");
}

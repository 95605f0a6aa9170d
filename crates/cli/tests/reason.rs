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

/// `srdqn reason` with `args`, `stdin` on its standard input.
fn reason_stdin(args: &[&str], stdin: &str) -> (i32, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .arg("reason")
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// As clingo: no file, or `-`, reads standard input, named `-` in messages; `-` among files
/// is read in its place.
#[test]
fn standard_input_is_read_for_no_file_and_for_dash() {
    let program = "p(X) :- q(X), not r(X).\nq(1). q(2). r(2).\n";
    for args in [&[][..], &["-"]] {
        let (code, out, err) = reason_stdin(args, program);
        assert_eq!(
            (code, out.as_str()),
            (10, "Answer: 1\np(1) q(1) q(2) r(2)\nSATISFIABLE\n"),
            "{args:?}: {err}"
        );
    }
    let (code, _, err) = reason_stdin(&["-"], "a.\nb :- a\nc.\n");
    assert_eq!(code, 65);
    assert!(err.contains("-:3:1: error: syntax error"), "{err}");
    // A file, then standard input, then facts from a file: one program, in that order.
    let dir = std::env::temp_dir().join(format!("srdqn-reason-stdin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rules = dir.join("rules.lp");
    std::fs::write(&rules, "p(X) :- q(X), not r(X).\n#show p/1.\n").unwrap();
    let facts = dir.join("facts.lp");
    std::fs::write(&facts, "q(3).\n").unwrap();
    let (code, out, err) = reason_stdin(
        &[
            rules.to_str().unwrap(),
            "-",
            "--facts",
            facts.to_str().unwrap(),
        ],
        "q(1). r(1). q(2).",
    );
    assert_eq!(
        (code, out.as_str()),
        (10, "Answer: 1\np(2) p(3)\nSATISFIABLE\n"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

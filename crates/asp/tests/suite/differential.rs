//! Differential tests: the answers and errors of clingo 5.8.3, recorded by
//! `tools/asp_fixtures.sh` in `tests/data/`, must be ours.

use srdqn_asp::{Outcome, Program, Reasoner, Sym, ast};

/// One recorded case: name, program text, and the expected result section.
pub struct Case {
    pub name: String,
    pub program: String,
    /// `answer` or `error LINE`.
    kind: String,
    expect: Vec<String>,
}

pub fn cases(file: &str) -> Vec<Case> {
    let path = format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut out = Vec::new();
    let mut lines = text.lines();
    while let Some(l) = lines.next() {
        let name = l
            .strip_prefix("%%% case ")
            .unwrap_or_else(|| panic!("{file}: expected a case, got {l}"));
        let mut program = String::new();
        let kind = loop {
            let l = lines.next().expect("unterminated case");
            if let Some(k) = l.strip_prefix("%%% ") {
                break k.to_string();
            }
            program.push_str(l);
            program.push('\n');
        };
        let expect: Vec<String> = lines
            .by_ref()
            .take_while(|l| *l != "%%% end")
            .map(String::from)
            .collect();
        out.push(Case {
            name: name.to_string(),
            program,
            kind,
            expect,
        });
    }
    out
}

/// clingo's answer as recorded: `None` for UNSATISFIABLE, else the sorted atoms.
fn expected(c: &Case) -> Option<Vec<String>> {
    assert_eq!(c.kind, "answer", "{}", c.name);
    match c.expect[0].as_str() {
        "UNSATISFIABLE" => None,
        "SATISFIABLE" => {
            let mut v = c.expect[1..].to_vec();
            v.sort();
            Some(v)
        }
        other => panic!("{}: bad answer line {other}", c.name),
    }
}

fn ours(program: &str) -> Option<Vec<String>> {
    let p = Program::parse_str("case.lp", program)
        .unwrap_or_else(|e| panic!("rejected:\n{e}\n{program}"));
    let mut r = Reasoner::new(&p, &[]).unwrap_or_else(|e| panic!("rejected:\n{e}\n{program}"));
    match r.solve() {
        Outcome::Satisfiable => Some(r.shown_atoms()),
        Outcome::Unsatisfiable => None,
    }
}

#[test]
fn random_programs_have_clingos_answers() {
    let cases = cases("random_programs.txt");
    assert!(cases.len() >= 500, "only {} random programs", cases.len());
    for c in &cases {
        assert_eq!(ours(&c.program), expected(c), "{}:\n{}", c.name, c.program);
    }
}

#[test]
fn malformed_programs_are_rejected_on_clingos_line() {
    let cases = cases("malformed.txt");
    assert!(cases.len() >= 100);
    for c in &cases {
        let line: u32 = c
            .kind
            .strip_prefix("error ")
            .and_then(|l| l.parse().ok())
            .expect("error line");
        let result = Program::parse_str("case.lp", &c.program).and_then(|p| Reasoner::new(&p, &[]));
        let Err(e) = result else {
            panic!(
                "{}: accepted, clingo says {}\n{}",
                c.name, c.expect[0], c.program
            )
        };
        let ours = e.first().expect("an error has diagnostics").line;
        assert!(
            ours.abs_diff(line) <= 1,
            "{}: our error on line {ours}, clingo's on {line}:\n{e}\nclingo: {}\n{}",
            c.name,
            c.expect[0],
            c.program
        );
    }
}

fn rules(files: &[&str]) -> String {
    files
        .iter()
        .map(|f| {
            let path = format!("{}/../../rules/{f}", env!("CARGO_MANIFEST_DIR"));
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
        })
        .collect()
}

/// The facts of `text` as (name, arguments) with arguments constants or integers.
fn facts(text: &str) -> Vec<(String, Vec<ast::Term>)> {
    let p = Program::parse_str("facts.lp", text).expect("facts parse");
    p.ast()
        .statements
        .iter()
        .map(|s| match s {
            ast::Statement::Rule(ast::Rule {
                head: Some(h),
                body,
                ..
            }) if body.is_empty() => (h.name.clone(), h.args.clone()),
            other => panic!("not a fact: {other}"),
        })
        .collect()
}

fn sym(r: &mut Reasoner, t: &ast::Term) -> Sym {
    match t {
        ast::Term::Func(n, a) if a.is_empty() => r.constant(n),
        ast::Term::Int(i) => r.symbols_mut().int(*i),
        other => panic!("unexpected fact argument {other}"),
    }
}

/// Checks every case of `file` twice: facts appended to the rule text, and through the
/// per-query API of one reasoner reused for all cases.
fn check_fact_sets(
    file: &str,
    rule_files: impl Fn(&str) -> Vec<&'static str>,
    inputs: &[(&str, usize)],
) {
    let cases = cases(file);
    assert!(cases.len() >= 100);
    let mut reused: std::collections::HashMap<Vec<&str>, Reasoner> = Default::default();
    for c in &cases {
        let files = rule_files(&c.name);
        let text = rules(&files);
        let want = expected(c);
        assert_eq!(
            ours(&(text.clone() + &c.program)),
            want,
            "{} (as one program): {}",
            c.name,
            c.program
        );

        let r = reused.entry(files.clone()).or_insert_with(|| {
            let p = Program::parse_str("rules.lp", &text).expect("rules parse");
            Reasoner::new(&p, inputs).expect("rules compile")
        });
        r.clear_inputs();
        for (name, args) in facts(&c.program) {
            let pred = r
                .predicate(&name, args.len())
                .unwrap_or_else(|| panic!("{name}/{} is not an input", args.len()));
            let syms: Vec<Sym> = args.iter().map(|t| sym(r, t)).collect();
            r.add_fact(pred, &syms).expect("input fact");
        }
        let got = match r.solve() {
            Outcome::Satisfiable => Some(r.shown_atoms()),
            Outcome::Unsatisfiable => None,
        };
        assert_eq!(got, want, "{} (per-query API): {}", c.name, c.program);
    }
}

pub const DOORKEY_INPUTS: &[(&str, usize)] = include!("../data/doorkey_inputs.rs.in");

pub const OFFICEWORLD_INPUTS: &[(&str, usize)] = &[
    ("coffee", 1),
    ("mail", 1),
    ("office", 1),
    ("room", 1),
    ("hasCoffee", 0),
    ("hasMail", 0),
    ("visited", 1),
    ("towards", 2),
    ("decoration", 1),
];

#[test]
fn doorkey_rules_agree_with_clingo_on_random_fact_sets() {
    check_fact_sets(
        "doorkey_facts.txt",
        |_| vec!["doorkey/policy.lp", "doorkey/action_map.lp"],
        DOORKEY_INPUTS,
    );
}

#[test]
fn officeworld_rules_agree_with_clingo_on_random_fact_sets() {
    check_fact_sets(
        "officeworld_facts.txt",
        |name| {
            let task = if name.starts_with("deliver_coffee") {
                "officeworld/deliver_coffee.lp"
            } else {
                "officeworld/visit_ab.lp"
            };
            vec![task, "officeworld/action_map.lp"]
        },
        OFFICEWORLD_INPUTS,
    );
}

/// A ground fact argument as a symbol (None for terms the generator does not put in facts).
fn ground_sym(r: &mut Reasoner, t: &ast::Term) -> Option<Sym> {
    Some(match t {
        ast::Term::Int(i) => r.symbols_mut().int(*i),
        ast::Term::Str(s) => r.symbols_mut().string(s),
        ast::Term::Func(n, a) => {
            let args = a
                .iter()
                .map(|x| ground_sym(r, x))
                .collect::<Option<Vec<_>>>()?;
            r.symbols_mut().function(n, &args)
        }
        ast::Term::Tuple(a) => {
            let args = a
                .iter()
                .map(|x| ground_sym(r, x))
                .collect::<Option<Vec<_>>>()?;
            r.symbols_mut().function("", &args)
        }
        _ => return None,
    })
}

/// The random programs again, with the facts of every predicate that has no rule given per
/// query through the API instead (after a query with other inputs, to catch leftovers).
#[test]
fn random_programs_through_the_per_query_api() {
    let mut checked = 0;
    for c in &cases("random_programs.txt") {
        let program = Program::parse_str("case.lp", &c.program).expect("parses");
        let stmts = &program.ast().statements;
        if stmts
            .iter()
            .any(|s| matches!(s, ast::Statement::Const { .. }))
        {
            continue; // facts would need the constants substituted
        }
        let heads_of_rules: std::collections::HashSet<(String, usize)> = stmts
            .iter()
            .filter_map(|s| match s {
                ast::Statement::Rule(ast::Rule {
                    head: Some(h),
                    body,
                    ..
                }) if !body.is_empty() => Some((h.name.clone(), h.args.len())),
                _ => None,
            })
            .collect();
        let is_input_fact = |s: &ast::Statement| match s {
            ast::Statement::Rule(ast::Rule {
                head: Some(h),
                body,
                ..
            }) => {
                body.is_empty()
                    && !heads_of_rules.contains(&(h.name.clone(), h.args.len()))
                    && h.args.iter().all(ground_fact_arg)
            }
            _ => false,
        };
        let (facts, rest): (Vec<&ast::Statement>, Vec<&ast::Statement>) =
            stmts.iter().partition(|s| is_input_fact(s));
        if facts.is_empty() {
            continue;
        }
        let mut sigs: Vec<(String, usize)> = facts
            .iter()
            .map(|s| match s {
                ast::Statement::Rule(ast::Rule { head: Some(h), .. }) => {
                    (h.name.clone(), h.args.len())
                }
                _ => unreachable!("facts are rules"),
            })
            .collect();
        sigs.sort();
        sigs.dedup();
        let rules: String = rest.iter().map(|s| format!("{s}\n")).collect();
        let inputs: Vec<(&str, usize)> = sigs.iter().map(|(n, a)| (n.as_str(), *a)).collect();
        let p = Program::parse_str("rules.lp", &rules)
            .unwrap_or_else(|e| panic!("{}: {e}\n{rules}", c.name));
        let mut r =
            Reasoner::new(&p, &inputs).unwrap_or_else(|e| panic!("{}: {e}\n{rules}", c.name));
        // A first query with one unrelated fact per input predicate.
        r.clear_inputs();
        for (n, a) in &sigs {
            let pred = r.predicate(n, *a).expect("input");
            let junk = vec![r.constant("junk"); *a];
            r.add_fact(pred, &junk).expect("input fact");
        }
        r.solve();
        r.clear_inputs();
        for s in &facts {
            let ast::Statement::Rule(ast::Rule { head: Some(h), .. }) = s else {
                unreachable!("facts are rules")
            };
            let pred = r.predicate(&h.name, h.args.len()).expect("input");
            let args: Vec<Sym> = h
                .args
                .iter()
                .map(|t| ground_sym(&mut r, t).expect("ground"))
                .collect();
            r.add_fact(pred, &args).expect("input fact");
        }
        let got = match r.solve() {
            Outcome::Satisfiable => Some(r.shown_atoms()),
            Outcome::Unsatisfiable => None,
        };
        assert_eq!(
            got,
            expected(c),
            "{} (per-query API, inputs {sigs:?}):\n{}",
            c.name,
            c.program
        );
        checked += 1;
    }
    assert!(checked >= 500, "only {checked} programs had input facts");
}

/// Fact arguments given as symbols: no intervals, no arithmetic.
fn ground_fact_arg(t: &ast::Term) -> bool {
    match t {
        ast::Term::Int(_) | ast::Term::Str(_) => true,
        ast::Term::Func(_, a) | ast::Term::Tuple(a) => a.iter().all(ground_fact_arg),
        _ => false,
    }
}

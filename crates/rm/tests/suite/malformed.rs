//! Malformed files: each kind gives an error at its line and column, naming the file.

use srdqn_rm::{Error, ParseErrorKind as K, RewardMachine};

const HEAD: &str = "0 # initial state\n[1] # terminal state\n";
const GOOD: &str = "(0,1,'a',ConstantRewardFunction(1))";

/// Parses `text` as `bad.txt` and checks the error's position and kind.
fn check(text: &str, line: usize, column: usize, kind: K) {
    let err = RewardMachine::parse("bad.txt", text).expect_err(text);
    assert_eq!(
        (err.line, err.column, &err.kind),
        (line, column, &kind),
        "{text:?}: {err}"
    );
    assert_eq!(err.file, "bad.txt");
    assert!(
        err.to_string()
            .starts_with(&format!("bad.txt:{line}:{column}: ")),
        "{err}"
    );
}

/// A one-transition file whose third line is `transition`.
fn with(transition: &str) -> String {
    format!("{HEAD}{transition}\n")
}

fn expected(expected: &'static str, found: &str) -> K {
    K::Expected {
        expected,
        found: found.into(),
    }
}

#[test]
fn the_good_file_parses() {
    let rm = RewardMachine::parse("good.txt", &with(GOOD)).unwrap();
    assert_eq!(rm.num_states(), 2);
    // Windows line ends, blank and comment-only lines, spaces, trailing commas, double quotes.
    let loose = "\r\n# a comment\r\n 0 \r\n\r\n[ 1, ]\r\n( 0 , 1 , \"a\" , ConstantRewardFunction( +1.5e0 ) , ) # x\r\n";
    let rm = RewardMachine::parse("loose.txt", loose).unwrap();
    assert_eq!(rm.rules().next().unwrap().reward, 1.5);
}

#[test]
fn missing_lines() {
    check("", 1, 1, K::MissingInitialState);
    check("# nothing but a comment\n\n", 3, 1, K::MissingInitialState);
    check("0\n", 2, 1, K::MissingTerminalStates);
    check("0 # initial", 1, 12, K::MissingTerminalStates);
    check(HEAD, 3, 1, K::NoTransitions);
}

#[test]
fn bad_initial_state() {
    check("x\n[1]\n", 1, 1, expected("a state number", "`x`"));
    check("-1\n[1]\n", 1, 1, K::NegativeState("-1".into()));
    check("1.5\n[1]\n", 1, 1, K::NonIntegerState("1.5".into()));
    check(
        "99999999999\n[1]\n",
        1,
        1,
        K::StateOutOfRange("99999999999".into()),
    );
    check("0 1\n[1]\n", 1, 3, expected("end of line", "`1`"));
    check("[0]\n[1]\n", 1, 1, expected("a state number", "`[`"));
}

#[test]
fn bad_terminal_list() {
    let list = "the terminal-state list, such as `[2]` or `[2, 3]`";
    check("0\n2\n", 2, 1, expected(list, "`2`"));
    check("0\n(1, 2)\n", 2, 1, expected(list, "`(`"));
    check(
        "0\n[2, 3\n",
        2,
        6,
        expected("`,` or `]` in the terminal-state list", "end of line"),
    );
    check(
        "0\n[2 3]\n",
        2,
        4,
        expected("`,` or `]` in the terminal-state list", "`3`"),
    );
    check("0\n[2, x]\n", 2, 5, expected("a state number", "`x`"));
    check("0\n[2, 2]\n", 2, 5, K::DuplicateTerminal(2));
    check("0\n[1, 0]\n", 2, 5, K::InitialStateTerminal(0));
    check("0\n[1] x\n", 2, 5, expected("end of line", "`x`"));
}

#[test]
fn bad_transition_shape() {
    check(
        &with("0,1,'a',ConstantRewardFunction(1)"),
        3,
        1,
        expected("`(` starting a transition", "`0`"),
    );
    check(
        &with("(0,1,'a')"),
        3,
        9,
        expected("`,` after the formula", "`)`"),
    );
    check(
        &with("(0 1,'a',ConstantRewardFunction(1))"),
        3,
        4,
        expected("`,` after the source state", "`1`"),
    );
    check(
        &with("(0,-1,'a',ConstantRewardFunction(1))"),
        3,
        4,
        K::NegativeState("-1".into()),
    );
    check(
        &with("(0,1,a,ConstantRewardFunction(1))"),
        3,
        6,
        expected("a quoted formula such as 'f&!n'", "`a`"),
    );
    check(
        &with("(0,1,'a,ConstantRewardFunction(1))"),
        3,
        6,
        K::UnterminatedString('\''),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction(1)"),
        3,
        35,
        expected("`)` closing the transition", "end of line"),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction(1)) x"),
        3,
        37,
        expected("end of line", "`x`"),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction(1)) ; (0,0,'b',ConstantRewardFunction(0))"),
        3,
        37,
        K::UnexpectedChar(';'),
    );
}

#[test]
fn bad_rewards() {
    check(
        &with("(0,1,'a',)"),
        3,
        10,
        expected("the reward `ConstantRewardFunction(r)`", "`)`"),
    );
    check(
        &with("(0,1,'a',1)"),
        3,
        10,
        expected("the reward `ConstantRewardFunction(r)`", "`1`"),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction(x))"),
        3,
        33,
        K::NonNumericReward("`x`".into()),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction())"),
        3,
        33,
        K::NonNumericReward("`)`".into()),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction(1/2))"),
        3,
        34,
        K::UnexpectedChar('/'),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction(1e999))"),
        3,
        33,
        K::NonFiniteReward("1e999".into()),
    );
    check(
        &with("(0,1,'a',ConstantRewardFunction 1)"),
        3,
        33,
        expected("`(` after ConstantRewardFunction", "`1`"),
    );
    check(
        &with("(0,1,'a',RewardForward(1))"),
        3,
        10,
        K::UnsupportedRewardFunction("RewardForward".into()),
    );
}

#[test]
fn bad_formulas() {
    // The formula's first character is column 7.
    check(
        &with("(0,1,'(a&b',ConstantRewardFunction(1))"),
        3,
        7,
        K::UnclosedParen,
    );
    check(
        &with("(0,1,'a)',ConstantRewardFunction(1))"),
        3,
        8,
        K::UnmatchedParen,
    );
    check(
        &with("(0,1,'a&$',ConstantRewardFunction(1))"),
        3,
        9,
        K::UnexpectedFormulaChar('$'),
    );
    check(
        &with("(0,1,'coffee',ConstantRewardFunction(1))"),
        3,
        7,
        K::UnknownName("coffee".into()),
    );
    check(
        &with("(0,1,'true',ConstantRewardFunction(1))"),
        3,
        7,
        K::UnknownName("true".into()),
    );
    check(
        &with("(0,1,'A',ConstantRewardFunction(1))"),
        3,
        7,
        K::UnknownName("A".into()),
    );
    check(
        &with("(0,1,'',ConstantRewardFunction(1))"),
        3,
        7,
        K::EmptyFormula,
    );
    check(
        &with("(0,1,'a&',ConstantRewardFunction(1))"),
        3,
        9,
        K::FormulaEndsEarly,
    );
    check(
        &with("(0,1,'a||b',ConstantRewardFunction(1))"),
        3,
        9,
        K::ExpectedOperand('|'),
    );
    check(
        &with("(0,1,'a!b',ConstantRewardFunction(1))"),
        3,
        8,
        K::ExpectedOperator('!'),
    );
    check(
        &with("(0,1,'a & b',ConstantRewardFunction(1))"),
        3,
        8,
        K::WhitespaceInFormula,
    );
    // Columns count characters, not bytes.
    check(
        &with("(0,1,'é',ConstantRewardFunction(1))"),
        3,
        7,
        K::UnexpectedFormulaChar('é'),
    );
    check(
        &format!("{HEAD}{GOOD} # café\n(0,1é"),
        4,
        5,
        K::UnexpectedChar('é'),
    );
    let deep = format!(
        "(0,1,'{}a{}',ConstantRewardFunction(1))",
        "(".repeat(20),
        ")".repeat(20)
    );
    check(&with(&deep), 3, 7 + 16, K::TooDeep(16));
}

#[test]
fn inconsistent_machines() {
    check(
        &format!("{HEAD}{GOOD}\n(0,1,'b',ConstantRewardFunction(0))\n"),
        4,
        2,
        K::DuplicateTransition {
            from: 0,
            to: 1,
            first_line: 3,
        },
    );
    check(
        &format!("{HEAD}{GOOD}\n(1,0,'b',ConstantRewardFunction(0))\n"),
        4,
        2,
        K::TransitionFromTerminal(1),
    );
    check(
        &format!("5 # initial\n[1]\n{GOOD}\n"),
        1,
        1,
        K::InitialStateWithoutTransitions(5),
    );
}

#[test]
fn unreadable_file_names_its_path() {
    let err = RewardMachine::from_file("no/such/machine.txt").unwrap_err();
    assert!(matches!(&err, Error::Io { path, .. } if path.ends_with("machine.txt")));
    assert!(err.to_string().contains("no/such/machine.txt"), "{err}");
}

//! Integration tests of srdqn-rm, built as one binary.

#[path = "suite/fuzz.rs"]
mod fuzz;
#[path = "suite/malformed.rs"]
mod malformed;
#[path = "suite/reference.rs"]
mod reference;
#[path = "suite/semantics.rs"]
mod semantics;
#[path = "suite/shipped.rs"]
mod shipped;

use srdqn_rm::{Labels, RewardMachine, StateId, Transition};

/// The label set of these letters.
pub fn l(letters: &str) -> Labels {
    Labels::from_letters(letters).expect("letters a..z")
}

/// A machine from its text; panics with the error (tests of valid files).
pub fn machine(name: &str, text: &str) -> RewardMachine {
    RewardMachine::parse(name, text).unwrap_or_else(|e| panic!("{e}"))
}

/// The state the file numbers `n`.
pub fn state(rm: &RewardMachine, n: u32) -> StateId {
    rm.state_by_number(n)
        .unwrap_or_else(|| panic!("no state {n}"))
}

/// A step written with the file's state numbers: `"1"` moved to 1 with reward 0, `"1 r0.5"`
/// with reward 0.5, `"T2 r1"` reached terminal state 2, `"fell"`, `"stay"`.
pub fn show(rm: &RewardMachine, t: Transition) -> String {
    let reward = |r: f64| {
        if r == 0.0 {
            String::new()
        } else {
            format!(" r{r}")
        }
    };
    match t {
        Transition::Moved { to, reward: r } => format!("{}{}", rm.state_number(to), reward(r)),
        Transition::Terminal { to, reward: r } => {
            format!("T{}{}", rm.state_number(to), reward(r))
        }
        Transition::FellOff => "fell".into(),
        Transition::Stayed => "stay".into(),
    }
}

/// Runs the machine from its initial state over label sets (letters separated by spaces, `-`
/// for none) and returns each step as [`show`] writes it, stopping when it is done.
pub fn run(rm: &RewardMachine, labels: &str) -> Vec<String> {
    let mut u = rm.initial();
    let mut out = Vec::new();
    for word in labels.split_whitespace() {
        let t = rm.step(u, l(word.trim_matches('-')));
        out.push(show(rm, t));
        match t.next(u) {
            Some(next) if !t.is_done() => u = next,
            _ => break,
        }
    }
    out
}

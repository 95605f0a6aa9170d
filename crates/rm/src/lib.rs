//! Reward machines for SR-DQN's RM-DQN baseline (Toro Icarte et al., "Using Reward Machines for
//! High-Level Task Specification and Decomposition in Reinforcement Learning", ICML 2018; code
//! `RodrigoToroIcarte/reward_machines`).
//!
//! A reward machine is a finite automaton over the propositions an environment makes true:
//! states, an initial state, terminal states, and transitions guarded by propositional formulas,
//! each with a constant reward. This crate provides
//!
//! * the machine ([`RewardMachine`]) and a parser for the reference's text format
//!   ([`RewardMachine::parse`], [`RewardMachine::from_file`]) that evaluates no Python and reports
//!   a malformed file with its line, column and what is wrong ([`ParseError`]);
//! * stepping on a label bit set ([`RewardMachine::step`] → [`Transition`]);
//! * potential-based shaping, Φ(u) = −V(u) by value iteration ([`RewardMachine::potentials`]);
//! * counterfactual experiences for CRM ([`RewardMachine::counterfactuals`]).
//!
//! It is **not** an RL algorithm and knows no environment: it reads label sets, never
//! observations, and has no replay buffer, network or episode loop. It depends on no other
//! project crate.
//!
//! # Brief overview
//!
//! An environment reports, after each step, the propositions that hold as a [`Labels`] bit set:
//! **bit `i` is the letter `'a' + i`** — the convention of `srdqn-env`'s `Labelled::labels`,
//! which returns the plain `u32` for [`Labels::from_bits`]. The learner keeps the machine state
//! ([`StateId`]); [`RewardMachine::step`] gives the [`Transition`]; the learner adds its reward
//! (and, with shaping, [`Potentials::shaping`]) to the environment's, and ends the episode when
//! [`Transition::is_done`] or the environment says so. With CRM it also stores one experience per
//! non-terminal state ([`Counterfactual`]). Stepping, shaping and the counterfactual iterator
//! allocate nothing: guards are compiled at parse time into postfix code over the bit set.
//!
//! # Semantics, and how they differ from the reference
//!
//! The reference (`reward_machine.py`) maps every terminal state *and* "no transition matches"
//! to one state −1, so a step has two outcomes: a next state, or −1 (done). Here a step has
//! distinct outcomes:
//!
//! * [`Transition::Moved`]: a transition matched, to a non-terminal state (an explicit self-loop
//!   is a `Moved` to the same state);
//! * [`Transition::Terminal`]: a transition matched, to a terminal state, with its reward;
//! * [`Transition::FellOff`]: nothing matched, the machine ends as a failure with reward 0 — the
//!   reference behaviour and the default ([`Unmatched::FallOff`]);
//! * [`Transition::Stayed`]: nothing matched and the state is kept with reward 0, only under
//!   [`Unmatched::Stay`] (ISA's automata; an implicit self-loop).
//!
//! Self-loops are therefore explicit in the format, as every reference file writes them
//! (`(0,0,'!f&!n',…)`); a label set no transition of the state matches (a decoration `n` in
//! OfficeWorld) falls off. Two consequences of the reference's conflation that this crate does
//! **not** reproduce:
//!
//! * the reference pays the reward of a transition `u → terminal` whenever the next state is −1,
//!   so falling off from the last state before the goal (stepping on a decoration there) is paid
//!   as if the task were done (t1 and t2 in state 1, t3 in 4, t4 in 3: reward 1). Here falling
//!   off pays 0;
//! * distinct terminal states (e.g. an accepting and a rejecting one) stay distinct, with their
//!   own rewards; the reference merges them (and two transitions from one state into two terminal
//!   states overwrite each other).
//!
//! The first matching transition in file order wins, as in the reference. The parser rejects a
//! few files the reference loads silently with another meaning (see [`RewardMachine::parse`]).
//!
//! # Example
//!
//! ```
//! use srdqn_rm::{Labels, RewardMachine, Transition};
//!
//! let text = "0 # initial state\n[2] # terminal state\n\
//!             (0,0,'!f&!n',ConstantRewardFunction(0))\n\
//!             (0,1,'f&!n',ConstantRewardFunction(0))\n\
//!             (1,1,'!g&!n',ConstantRewardFunction(0))\n\
//!             (1,2,'g&!n',ConstantRewardFunction(1))\n";
//! let rm = RewardMachine::parse("t1.txt", text).unwrap();
//! let l = |s: &str| Labels::from_letters(s).unwrap();
//! let u0 = rm.initial();
//! let Transition::Moved { to: u1, reward } = rm.step(u0, l("f")) else { panic!() };
//! assert_eq!((rm.state_number(u1), reward), (1, 0.0));
//! assert!(matches!(rm.step(u1, l("g")), Transition::Terminal { reward: 1.0, .. }));
//! assert_eq!(rm.step(u1, l("n")), Transition::FellOff); // a decoration: failure, reward 0
//! let phi = rm.potentials(0.9).unwrap();
//! assert_eq!(phi.as_slice(), &[-0.9, -1.0, 0.0]);
//! assert_eq!(rm.counterfactuals(l("f")).len(), 2);
//! ```
#![forbid(unsafe_code)]

mod error;
mod formula;
mod labels;
mod machine;
mod parse;
mod shaping;

use std::path::Path;

pub use error::{Error, ParseError, ParseErrorKind, ShapingError};
pub use labels::Labels;
pub use machine::{
    Counterfactual, Counterfactuals, RewardMachine, Rule, StateId, Transition, Unmatched,
};
pub use shaping::Potentials;

impl RewardMachine {
    /// Parses a machine in the reference text format; `file` names it in errors and is kept as
    /// [`RewardMachine::name`].
    ///
    /// The format: the first line that holds anything but whitespace and `#` comments is the
    /// initial state, the second the terminal-state list (`[2]`, `[2, 3]`, `[]`), every further
    /// one a transition `(u1, u2, 'formula', ConstantRewardFunction(r))`. Formulas use single
    /// lowercase letters, `True`, `False`, `!`, `&`, `|` and parentheses, with no whitespace.
    /// States are non-negative integers; rewards number literals.
    ///
    /// Rejected although the reference loads them: a transition from a terminal state (the
    /// reference skips it), two transitions with the same source and target (the reference keeps
    /// the later formula at the earlier one's place), an initial state that is terminal or has no
    /// outgoing transition, a terminal state listed twice, whitespace in a formula (the reference
    /// reads `a ` as a proposition that never holds), an empty formula (the reference reads it as
    /// true), a multi-letter proposition. Overlapping guards are not rejected: the first match in
    /// file order wins. Bad input never panics.
    pub fn parse(file: &str, text: &str) -> Result<RewardMachine, ParseError> {
        parse::parse(file, text)
    }

    /// Reads and parses a machine file; errors name the path.
    pub fn from_file(path: impl AsRef<Path>) -> Result<RewardMachine, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(RewardMachine::parse(&path.display().to_string(), &text)?)
    }
}

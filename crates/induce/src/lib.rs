//! Rules learned from traces: `srdqn induce`'s learner of partial policies.
//!
//! **What it is for.** SR-DQN takes its partial policy as given; the paper's were learned from
//! traces of small instances by other systems (DERRL, ISA). This crate closes that loop: from
//! per-step traces — the facts of each state, the action taken, the episode's return — it
//! learns normal rules whose heads are actions (`do(A)`) or high-level actions (`pickup(X)`,
//! with an action map turning them into `do(A)`), that clingo reads and srdqn's advisor uses.
//!
//! - [`trace`]: the trace format (JSONL, one step a line) and the examples made from it: the
//!   episodes whose return is at least the mean; at each step the action taken is a positive
//!   example and every other action a negative one, in the context of the state's facts.
//! - [`bias`]: the mode bias (TOML): head and body predicates with argument types, constants,
//!   `not`, the bounds on body literals and variables, the acceptance thresholds.
//! - [`rule`]: candidate rules and their ASP text.
//! - [`learn`](mod@learn): greedy covering (FOIL-style): rule by rule, the body grown one literal at a
//!   time by FOIL gain; each candidate is scored by the reasoner on the examples (a round of
//!   candidates compiled into one program, each with its own copy of the action map); a rule is
//!   accepted at a minimum precision and coverage, with a description-length penalty.
//! - [`metrics`]: precision and recall per action of a policy on held-out examples.
//!
//! **What it is not.** It is not a general inductive logic programming system: no recursion,
//! no learned constraints or choice rules, one rule layer over the feature map's predicates.
//! It does not run environments: traces come from `srdqn eval --trace` or any other source.

#![forbid(unsafe_code)]

pub mod bias;
pub mod learn;
pub mod metrics;
pub mod rule;
pub mod trace;

pub use bias::{Bias, BiasError};
pub use learn::{Learned, LearnedRule, learn};
pub use metrics::{ActionScore, evaluate};
pub use rule::{Literal, Rule};
pub use trace::{Example, Examples, Step, TraceError};

//! SR-DQN's symbolic advisor: the state's facts, a partial policy in ASP, and the actions it
//! entails, turned into guidance for DQN (paper §4, Algorithms 2 and 3, Eq. 3).
//!
//! **What it is for.** An [`Advisor`] joins three parts:
//! * a feature map F_F ([`FeatureMap`]; [`DoorKeyFeatures`], [`MiniGridFeatures`] for every
//!   MiniGrid task, [`OfficeFeatures`]) that writes the ground facts of the current
//!   observation into the reasoner as symbol ids — no strings per step;
//! * rule files read by [`srdqn_asp`]: the partial policy π_ASP (high-level actions such as
//!   `pickup(X)`, `open(X)`, `goto(X)`) and the action map F_A (`do(Action)` atoms naming
//!   primitive actions, shipped under `rules/`);
//! * the mapping F_A⁻¹ from `do(a)` atoms to the environment's action ids, giving A_π.
//!
//! It implements [`srdqn_dqn::Guidance`]: SR-Exploration draws with weights w_a = ρ for a ∈ A_π
//! and 1 − ρ otherwise (normalised; uniform when A_π is empty); SR-Exploitation rescales
//! Q'(a) = Q(a)·(1 + ε·w_a) with the same, unnormalised, w_a before the argmax.
//!
//! **What it is not for.** It does not learn and does not parse configuration; the DQN loop
//! and the command line own those. Rules are plain ASP that clingo also accepts.
//!
//! **Answer reuse (exact).** Asked every env step, the advisor must cost little next to a DQN
//! step (~15 µs). An unchanged observation (about half of all steps) reuses the previous
//! answer; otherwise a direct-mapped memo answers by a key that determines the facts — the
//! feature map's [`FeatureMap::signature`] (DoorKey: one word per object in view) or the
//! [`Facts`] themselves — and the reasoner runs only for keys not in it (about 1 step in 60
//! on DoorKey-8x8 with 2 keys). [`Advisor::set_memo`] turns this off.
//!
//! **Choice and caveat (Eq. 3).** w_a is not normalised in exploitation, so with an empty A_π
//! every Q-value is scaled by the same 1 + ε(1 − ρ) and the greedy action is unchanged. The
//! rescaling multiplies: for a negative Q(a), a factor above 1 *lowers* the value, so advice
//! favours suggested actions only where Q is positive (as in the paper's formula).
//!
//! # Example
//!
//! ```
//! use srdqn_advisor::{Advisor, DoorKeyFeatures, Mode};
//! use srdqn_dqn::Guidance;
//! use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment};
//!
//! let env = DoorKey::new(DoorKeyConfig { size: 5, actions: ActionSet::Paper, ..Default::default() }).unwrap();
//! let rules = [
//!     ("policy.lp", srdqn_advisor::rules::DOORKEY_POLICY),
//!     ("action_map.lp", srdqn_advisor::rules::DOORKEY_ACTION_MAP),
//! ];
//! let mut advisor = Advisor::new(DoorKeyFeatures::new(), &rules, env.spec(), 0.8, Mode::Both).unwrap();
//! let mut obs = vec![0u8; env.spec().obs_len()];
//! let mut env = env;
//! env.reset(Some(1), &mut obs);
//! advisor.on_reset(&obs);
//! advisor.advise(&obs);
//! let names: Vec<_> = advisor.suggested().map(|a| env.spec().action_names[a]).collect();
//! // Seed 1 (MiniGrid's layout for it): the agent faces the key of the door's colour.
//! assert_eq!(names, ["pickup"]);
//! ```

#![forbid(unsafe_code)]

// One concern per module: `mode` (the ablation), `feature_map` (the trait F_F and its
// contract), `facts` (what a feature map writes: `Facts`, `Signature`), `memo` (exact answer
// reuse), `advisor` (building and querying), `guidance` (Eq. 3, statistics), `timing` (the
// sampled clock), `diagnostics` (rules that cannot act); `doorkey`, `minigrid` (DoorKey's
// vocabulary extended to the key/door/box/ball family) and `officeworld` are the feature maps.
mod advisor;
mod diagnostics;
mod doorkey;
mod error;
mod facts;
mod feature_map;
mod guidance;
mod memo;
mod minigrid;
mod mode;
mod officeworld;
pub mod rules;
mod timing;

pub use advisor::Advisor;
pub use diagnostics::{ReadPredicate, read_predicates};
pub use doorkey::DoorKeyFeatures;
pub use error::AdvisorError;
pub use facts::{Facts, Signature};
pub use feature_map::FeatureMap;
pub use minigrid::MiniGridFeatures;
pub use mode::{Mode, Rescale};
pub use officeworld::OfficeFeatures;

//! The machine: states, guarded transitions, stepping, counterfactual experiences.

use std::fmt;

use crate::formula::{self, Op};
use crate::labels::Labels;

/// A machine state, numbered `0..num_states()` after parsing: the non-terminal states first
/// (`0..num_live_states()`, ascending by their number in the file), then the terminal states
/// (ascending). The index of a non-terminal state is therefore its slot in a one-hot encoding
/// of width [`RewardMachine::num_live_states`]; a terminal state has no slot (the reference
/// encodes it as all zeros). The file's own number is [`RewardMachine::state_number`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct StateId(pub u32);

impl StateId {
    /// The id as an index.
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a label set does to the machine from one state: the three outcomes the reference
/// conflates (it maps all of "reached a terminal state" and "no transition matches" to one
/// state −1) are kept apart, and a fourth says that an unmatched label kept the state under
/// [`Unmatched::Stay`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transition {
    /// A transition matched and leads to the non-terminal state `to` (possibly the same state:
    /// an explicit self-loop of the file).
    Moved {
        /// The next state.
        to: StateId,
        /// The transition's reward.
        reward: f64,
    },
    /// A transition matched and leads to the terminal state `to`: the machine has ended as its
    /// author meant (usually the task is done; a file may also mark failure states terminal).
    Terminal {
        /// The terminal state reached.
        to: StateId,
        /// The transition's reward.
        reward: f64,
    },
    /// No transition matched and the machine falls off ([`Unmatched::FallOff`], the reference
    /// behaviour): the machine ends as a failure, with reward 0 and no next state.
    FellOff,
    /// No transition matched and the machine keeps its state with reward 0 ([`Unmatched::Stay`],
    /// an implicit self-loop as in ISA's automata).
    Stayed,
}

impl Transition {
    /// The machine state after the transition from `from`: `None` when it fell off.
    pub const fn next(self, from: StateId) -> Option<StateId> {
        match self {
            Transition::Moved { to, .. } | Transition::Terminal { to, .. } => Some(to),
            Transition::FellOff => None,
            Transition::Stayed => Some(from),
        }
    }

    /// The machine's reward for the transition (0 when nothing matched).
    pub const fn reward(self) -> f64 {
        match self {
            Transition::Moved { reward, .. } | Transition::Terminal { reward, .. } => reward,
            Transition::FellOff | Transition::Stayed => 0.0,
        }
    }

    /// Whether the machine has ended: a terminal state was reached or it fell off.
    pub const fn is_done(self) -> bool {
        matches!(self, Transition::Terminal { .. } | Transition::FellOff)
    }
}

/// What an unmatched label set does.
///
/// In the reference text format self-loops are explicit (every reference file lists `0→0` on
/// `!f&!n` and so on), and a label set that no transition of the current state matches makes
/// the machine **fall off**: `_compute_next_state` returns the terminal id −1 and the episode
/// ends. That is the default here. ISA's automata instead keep their state when no edge fires.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Unmatched {
    /// The reference behaviour: the machine ends ([`Transition::FellOff`], reward 0).
    #[default]
    FallOff,
    /// An implicit self-loop with reward 0 ([`Transition::Stayed`]).
    Stay,
}

/// One transition of the machine as the file wrote it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Edge {
    pub(crate) from: StateId,
    pub(crate) to: StateId,
    pub(crate) reward: f64,
    /// `ops[start..end]` of the machine.
    pub(crate) code: (u32, u32),
    pub(crate) formula: String,
}

/// A transition rule of a machine, for inspection and display.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule<'a> {
    /// Source state.
    pub from: StateId,
    /// Target state.
    pub to: StateId,
    /// The guard as written in the file.
    pub formula: &'a str,
    /// The transition's reward.
    pub reward: f64,
}

/// A reward machine (see the crate documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct RewardMachine {
    pub(crate) name: String,
    /// The file's number of every state, by id.
    pub(crate) numbers: Vec<u32>,
    pub(crate) live: u32,
    pub(crate) initial: StateId,
    /// Sorted by source, in file order within a source.
    pub(crate) edges: Vec<Edge>,
    /// `edges[first[u]..first[u + 1]]` leave state `u`.
    pub(crate) first: Vec<u32>,
    pub(crate) ops: Vec<Op>,
    pub(crate) props: Labels,
    pub(crate) unmatched: Unmatched,
}

impl RewardMachine {
    /// The name given at parsing (the file's path or a label).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of states, terminal ones included.
    pub fn num_states(&self) -> usize {
        self.numbers.len()
    }

    /// Number of non-terminal states: the width of the one-hot machine-state encoding, and the
    /// number of counterfactual experiences per step.
    pub fn num_live_states(&self) -> usize {
        self.live as usize
    }

    /// The initial state (never terminal).
    pub fn initial(&self) -> StateId {
        self.initial
    }

    /// Whether `u` is a terminal state.
    pub fn is_terminal(&self, u: StateId) -> bool {
        u.0 >= self.live
    }

    /// The state's number in the file.
    ///
    /// # Panics
    /// If `u` is not a state of this machine.
    pub fn state_number(&self, u: StateId) -> u32 {
        self.numbers[u.index()]
    }

    /// The state the file numbers `number`, if any.
    pub fn state_by_number(&self, number: u32) -> Option<StateId> {
        self.numbers
            .iter()
            .position(|&n| n == number)
            .map(|i| StateId(i as u32))
    }

    /// All states, ids ascending.
    pub fn states(&self) -> impl Iterator<Item = StateId> + '_ {
        (0..self.numbers.len() as u32).map(StateId)
    }

    /// The propositions some guard mentions.
    pub fn propositions(&self) -> Labels {
        self.props
    }

    /// What an unmatched label set does (default [`Unmatched::FallOff`]).
    pub fn unmatched(&self) -> Unmatched {
        self.unmatched
    }

    /// This machine with another [`Unmatched`] behaviour.
    pub fn with_unmatched(mut self, unmatched: Unmatched) -> RewardMachine {
        self.unmatched = unmatched;
        self
    }

    /// The transitions leaving `u`, in the order they are tried (file order).
    pub fn rules_from(&self, u: StateId) -> impl Iterator<Item = Rule<'_>> + '_ {
        self.edges_from(u).iter().map(Edge::rule)
    }

    /// All transitions, by source state, in file order within a source.
    pub fn rules(&self) -> impl Iterator<Item = Rule<'_>> + '_ {
        self.edges.iter().map(Edge::rule)
    }

    fn edges_from(&self, u: StateId) -> &[Edge] {
        let (start, end) = (self.first[u.index()], self.first[u.index() + 1]);
        &self.edges[start as usize..end as usize]
    }

    /// One machine step from `u` on the labels true after an environment step: the **first**
    /// transition of `u` whose guard holds, in file order (as the reference), else the
    /// [`Unmatched`] behaviour. Allocates nothing.
    ///
    /// A terminal `u` is absorbing: the result is [`Transition::Terminal`] to `u` itself with
    /// reward 0 (the reference asserts instead; a caller should have ended the episode).
    ///
    /// # Panics
    /// If `u` is not a state of this machine.
    #[inline]
    pub fn step(&self, u: StateId, labels: Labels) -> Transition {
        if self.is_terminal(u) {
            assert!(u.index() < self.numbers.len(), "state {} out of range", u.0);
            return Transition::Terminal { to: u, reward: 0.0 };
        }
        let bits = labels.bits();
        for edge in self.edges_from(u) {
            let (start, end) = edge.code;
            if formula::eval(&self.ops[start as usize..end as usize], bits) {
                return if self.is_terminal(edge.to) {
                    Transition::Terminal {
                        to: edge.to,
                        reward: edge.reward,
                    }
                } else {
                    Transition::Moved {
                        to: edge.to,
                        reward: edge.reward,
                    }
                };
            }
        }
        match self.unmatched {
            Unmatched::FallOff => Transition::FellOff,
            Unmatched::Stay => Transition::Stayed,
        }
    }

    /// Counterfactual experiences (CRM): for every non-terminal state `u`, in id order, the
    /// machine step from `u` on the same `labels`. Exactly [`num_live_states`] items; allocates
    /// nothing.
    ///
    /// The reference (`RewardMachineWrapper._get_crm_experience`) additionally drops the
    /// experiences of states not reachable on the previous step's labels ("valid_states"); that
    /// filter belongs to the caller, which can keep the set of `next` states of the previous
    /// call.
    ///
    /// [`num_live_states`]: RewardMachine::num_live_states
    pub fn counterfactuals(&self, labels: Labels) -> Counterfactuals<'_> {
        Counterfactuals {
            machine: self,
            labels,
            next: 0,
        }
    }
}

impl Edge {
    fn rule(&self) -> Rule<'_> {
        Rule {
            from: self.from,
            to: self.to,
            formula: &self.formula,
            reward: self.reward,
        }
    }
}

/// One counterfactual experience: the machine step from `from` on the real step's labels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Counterfactual {
    /// The (non-terminal) state the experience pretends the machine was in.
    pub from: StateId,
    /// What the labels do from there.
    pub transition: Transition,
}

impl Counterfactual {
    /// The next machine state (`None` if it fell off).
    pub const fn next(&self) -> Option<StateId> {
        self.transition.next(self.from)
    }

    /// The machine's reward.
    pub const fn reward(&self) -> f64 {
        self.transition.reward()
    }

    /// Whether the machine ended (terminal state or fell off). The experience's `done` is this
    /// or the environment's own termination.
    pub const fn done(&self) -> bool {
        self.transition.is_done()
    }
}

/// The iterator of [`RewardMachine::counterfactuals`].
#[derive(Clone, Debug)]
pub struct Counterfactuals<'a> {
    machine: &'a RewardMachine,
    labels: Labels,
    next: u32,
}

impl Iterator for Counterfactuals<'_> {
    type Item = Counterfactual;

    fn next(&mut self) -> Option<Counterfactual> {
        if self.next >= self.machine.live {
            return None;
        }
        let from = StateId(self.next);
        self.next += 1;
        Some(Counterfactual {
            from,
            transition: self.machine.step(from, self.labels),
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.machine.live - self.next.min(self.machine.live)) as usize;
        (left, Some(left))
    }
}

impl ExactSizeIterator for Counterfactuals<'_> {}

/// The machine in the reference text format (states by their file numbers; the reward as
/// Rust prints the `f64`, so `1` reads back as `1`). Parsing the output gives an equal
/// machine, the name aside.
impl fmt::Display for RewardMachine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} # initial state", self.state_number(self.initial))?;
        f.write_str("[")?;
        for (i, u) in (self.live..self.numbers.len() as u32).enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}", self.numbers[u as usize])?;
        }
        writeln!(f, "] # terminal states")?;
        for edge in &self.edges {
            writeln!(
                f,
                "({},{},'{}',ConstantRewardFunction({}))",
                self.numbers[edge.from.index()],
                self.numbers[edge.to.index()],
                edge.formula,
                edge.reward
            )?;
        }
        Ok(())
    }
}

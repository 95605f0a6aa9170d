//! The ceiling of a run configuration's setting: the returns of an optimal agent on the run's
//! own greedy-evaluation layouts, and those of the same agent when it takes a uniformly random
//! action with the run's final exploration rate ε.
//!
//! A reproduction report prints it beside each setting, so that a reader sees how far every
//! method is from the best any agent can do, and from what the optimal agent shows when it
//! still acts at random with probability ε, as the learners do at the end of training. The
//! second is a yardstick, not a strict bound: under the noise a policy that keeps away from
//! risky cells (OfficeWorld's decorations) can fare a little better than the shortest one. It
//! is a Monte-Carlo estimate over the simulated episodes; the first is exact.
//!
//! The ceiling is of the environment's own reward: `[reward_machine]`, `[advisor]`, frame
//! stacking and object memory change what an agent sees or is paid in training, not what it can
//! earn from the environment. Returns are counted as the training loop counts them
//! (`srdqn_dqn::train`): undiscounted Σ r_t, discounted Σ γ^t r_t with t from 0.
//!
//! How: a breadth-first search over the states a layout reaches by real
//! [`Environment::step`] calls on clones of it gives the whole reachable state graph; the
//! shortest episode that terminates with a positive reward is the optimal one (both
//! environments pay `1 − 0.9·steps/max_steps`, so a shorter success pays more), and each
//! state's distance to a rewarded ending gives the optimal agent's action there. The ε agent
//! is then simulated on clones of the layout, since the step count (left out of the state, as
//! it would make every state new) decides truncation and the reward.

use std::collections::hash_map::Entry;
use std::collections::{HashMap, VecDeque};
use std::hash::Hash;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_dqn::{eval_noise_seed, eval_seed};
use srdqn_env::{Environment, Step};

use crate::RunError;
use crate::config::RunConfig;
use crate::domain::{Domain, DomainVisitor, with_domain};

/// Mean returns over layouts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Returns {
    /// Σ γ^t r_t, t from 0.
    pub discounted: f64,
    /// Σ r_t.
    pub undiscounted: f64,
}

impl Returns {
    const ZERO: Returns = Returns {
        discounted: 0.0,
        undiscounted: 0.0,
    };
}

/// What an optimal agent earns on a run's evaluation layouts, greedy and at the run's final ε.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ceiling {
    /// Layouts evaluated: the run's evaluation layouts `0..layouts`.
    pub layouts: usize,
    /// Layouts from which a rewarded ending can be reached before the step limit.
    pub solvable: usize,
    /// The optimal agent (the shortest rewarded episode), mean over layouts; an unsolvable
    /// layout counts 0.
    pub optimal: Returns,
    /// The ε of [`Ceiling::with_epsilon`]: the run's `[agent] exploration_final_eps`.
    pub epsilon: f64,
    /// The optimal agent taking a uniformly random action with probability ε, mean over
    /// layouts of the mean over each layout's simulated episodes.
    pub with_epsilon: Returns,
}

/// The ceiling of `config`'s setting on its first `layouts` greedy-evaluation layouts (the
/// environment after `reset(Some(eval_seed(seed, k)))`), with `episodes_per_layout` simulated
/// episodes of the ε agent on each. Deterministic: the ε agent's draws come from a generator
/// seeded by the run's seed and the layout.
pub fn ceiling(
    config: &RunConfig,
    layouts: usize,
    episodes_per_layout: usize,
) -> Result<Ceiling, RunError> {
    if layouts == 0 || episodes_per_layout == 0 {
        return Err(RunError::config(format!(
            "ceiling: {layouts} layouts of {episodes_per_layout} episodes; both must be at \
             least 1"
        )));
    }
    let settings = Settings {
        gamma: config.agent.gamma,
        epsilon: config.agent.exploration_final_eps,
        episodes: episodes_per_layout,
    };
    struct PerLayout<'a> {
        config: &'a RunConfig,
        layouts: usize,
        settings: &'a Settings,
    }
    impl DomainVisitor for PerLayout<'_> {
        type Output = Result<Vec<LayoutCeiling>, RunError>;
        fn visit<D: Domain>(self) -> Self::Output {
            if !D::SEARCHABLE {
                return Err(RunError::config(format!(
                    "ceiling: the states of a `{}` environment cannot be searched",
                    D::NAME
                )));
            }
            let c = D::read_config(&self.config.env).map_err(RunError::Config)?;
            let env = D::env(&c).map_err(RunError::Config)?;
            Ok(over_layouts(
                env,
                self.config.seed,
                self.layouts,
                |start, rng| D::layout_ceiling(start, self.settings, rng),
            ))
        }
    }
    let per_layout = with_domain(
        config.env.name,
        PerLayout {
            config,
            layouts,
            settings: &settings,
        },
    )?;
    // The same sum in the same order for both figures, so that with ε = 0 they are equal to
    // the bit.
    let mean = |of: &dyn Fn(&LayoutCeiling) -> Returns| {
        let sum = per_layout.iter().fold(Returns::ZERO, |sum, l| Returns {
            discounted: sum.discounted + of(l).discounted,
            undiscounted: sum.undiscounted + of(l).undiscounted,
        });
        Returns {
            discounted: sum.discounted / layouts as f64,
            undiscounted: sum.undiscounted / layouts as f64,
        }
    };
    Ok(Ceiling {
        layouts,
        solvable: per_layout.iter().filter(|l| l.optimal.is_some()).count(),
        optimal: mean(&|l| l.optimal.map_or(Returns::ZERO, |o| o.returns)),
        epsilon: settings.epsilon,
        with_epsilon: mean(&|l| l.with_epsilon),
    })
}

/// What the search of one layout needs besides the layout: the discount, the ε and the simulated
/// episodes.
pub struct Settings {
    gamma: f64,
    epsilon: f64,
    /// Simulated ε episodes per layout.
    episodes: usize,
}

/// Calls `per_layout` on each of the run's evaluation layouts `0..layouts`, with the ε agent's
/// generator for that layout.
fn over_layouts<E: Environment>(
    mut env: E,
    seed: u64,
    layouts: usize,
    mut per_layout: impl FnMut(&E, &mut Pcg64Mcg) -> LayoutCeiling,
) -> Vec<LayoutCeiling> {
    let mut obs = vec![0u8; env.spec().obs_len()];
    (0..layouts as u64)
        .map(|k| {
            env.reset(Some(eval_seed(seed, k)), &mut obs);
            let mut rng = Pcg64Mcg::seed_from_u64(eval_noise_seed(seed, k));
            per_layout(&env, &mut rng)
        })
        .collect()
}

/// One layout's ceiling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayoutCeiling {
    /// The optimal episode; `None` when no rewarded ending is reachable before the step limit.
    optimal: Option<Optimal>,
    /// The mean returns of the simulated ε episodes.
    with_epsilon: Returns,
}

impl LayoutCeiling {
    /// A layout where no rewarded ending was found.
    pub(crate) fn unsolvable() -> LayoutCeiling {
        LayoutCeiling {
            optimal: None,
            with_epsilon: Returns::ZERO,
        }
    }
}

/// An optimal episode of a layout.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Optimal {
    /// Its steps.
    length: usize,
    /// Its returns.
    returns: Returns,
}

/// The ceiling of the layout `start` (an environment just reset): its optimal episode and the
/// mean returns of `settings.episodes` episodes of the optimal agent taking a random action
/// with probability ε, drawn from `rng`. `key` is the environment's state apart from the step
/// count: two environments with equal keys must behave alike under every action.
pub(crate) fn layout_ceiling<E: Environment + Clone, K: Hash + Eq>(
    start: &E,
    key: impl Fn(&E) -> K,
    settings: &Settings,
    rng: &mut Pcg64Mcg,
) -> LayoutCeiling {
    let graph = StateGraph::explore(start, &key);
    let Some(optimal) = graph.optimal(start, settings.gamma) else {
        // Nothing rewarded is reachable, whatever the actions: every episode returns 0.
        return LayoutCeiling {
            optimal: None,
            with_epsilon: Returns::ZERO,
        };
    };
    let best = graph.best_actions();
    // With ε = 0 the agent and the environment are deterministic, so every episode is the
    // first; one is simulated (its mean is then the optimal return to the bit).
    let episodes = if settings.epsilon > 0.0 {
        settings.episodes
    } else {
        1
    };
    let mut obs = vec![0u8; start.spec().obs_len()];
    let mut sum = Returns::ZERO;
    for _ in 0..episodes {
        let mut env = start.clone();
        let mut returns = Returns::ZERO;
        let mut discount = 1.0;
        loop {
            // Every state an episode reaches before its step limit was explored, so the lookup
            // finds it; the fallback is for form.
            let greedy = graph.index.get(&key(&env)).map_or(0, |&n| best[n as usize]);
            // Drawn as the evaluation draws its ε actions (`srdqn_dqn::evaluate`).
            let action = if settings.epsilon > 0.0 && rng.random::<f64>() < settings.epsilon {
                rng.random_range(0..graph.actions)
            } else {
                greedy
            };
            let step = env.step(action, &mut obs);
            add_reward(&mut returns, &mut discount, &step, settings.gamma);
            if step.done() {
                break;
            }
        }
        sum.discounted += returns.discounted;
        sum.undiscounted += returns.undiscounted;
    }
    LayoutCeiling {
        optimal: Some(optimal),
        with_epsilon: Returns {
            discounted: sum.discounted / episodes as f64,
            undiscounted: sum.undiscounted / episodes as f64,
        },
    }
}

/// Adds one step's reward to `returns` as the training loop does: Σ r, and Σ γ^t r with
/// `discount` = γ^t kept as a running product.
fn add_reward(returns: &mut Returns, discount: &mut f64, step: &Step, gamma: f64) {
    returns.undiscounted += step.reward;
    returns.discounted += *discount * step.reward;
    *discount *= gamma;
}

/// Where an action leads from an explored state.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Edge {
    /// The state was not expanded (first reached by the step that hit the limit).
    Unexplored,
    /// The episode goes on (or is truncated) in this state.
    To(u32),
    /// The episode terminates, with this reward (at the state's shortest depth).
    End(f64),
}

/// The states reachable from a layout's start, numbered in breadth-first order (so by
/// nondecreasing depth), with each one's successor under every action.
struct StateGraph<K> {
    actions: usize,
    /// State number of each key.
    index: HashMap<K, u32>,
    /// `edges[state · actions + action]`.
    edges: Vec<Edge>,
    /// The fewest steps to each state.
    depth: Vec<u32>,
    /// The state and action each state is first reached from (the start: none).
    parent: Vec<Option<(u32, usize)>>,
}

impl<K: Hash + Eq> StateGraph<K> {
    /// Breadth-first search from `start` by real steps on clones. A state first reached by a
    /// truncated step is kept but not expanded: no episode acts from it (it is first reached
    /// at the limit).
    fn explore<E: Environment + Clone>(start: &E, key: &impl Fn(&E) -> K) -> StateGraph<K> {
        let actions = start.spec().num_actions();
        let mut obs = vec![0u8; start.spec().obs_len()];
        let mut graph = StateGraph {
            actions,
            index: HashMap::from([(key(start), 0)]),
            edges: vec![Edge::Unexplored; actions],
            depth: vec![0],
            parent: vec![None],
        };
        let mut queue = VecDeque::from([(0u32, start.clone())]);
        while let Some((state, env)) = queue.pop_front() {
            for action in 0..actions {
                let mut next = env.clone();
                let step = next.step(action, &mut obs);
                let edge = if step.terminated {
                    Edge::End(step.reward)
                } else {
                    let id = graph.depth.len() as u32;
                    match graph.index.entry(key(&next)) {
                        Entry::Occupied(seen) => Edge::To(*seen.get()),
                        Entry::Vacant(new) => {
                            new.insert(id);
                            graph.depth.push(graph.depth[state as usize] + 1);
                            graph.parent.push(Some((state, action)));
                            graph
                                .edges
                                .extend(std::iter::repeat_n(Edge::Unexplored, actions));
                            if !step.truncated {
                                queue.push_back((id, next));
                            }
                            Edge::To(id)
                        }
                    }
                };
                graph.edges[state as usize * actions + action] = edge;
            }
        }
        graph
    }

    fn edges_of(&self, state: usize) -> &[Edge] {
        &self.edges[state * self.actions..][..self.actions]
    }

    /// The optimal episode: the shortest that terminates with a positive reward. Both
    /// environments pay less the longer the episode (`1 − 0.9·steps/max_steps`), so the
    /// shortest is the best; among the shortest, the one whose last step pays most (the first
    /// found on a tie). Its returns come from replaying it on a clone of `start`.
    fn optimal<E: Environment + Clone>(&self, start: &E, gamma: f64) -> Option<Optimal> {
        let mut best: Option<(u32, f64, usize, usize)> = None; // (length, reward, state, action)
        for state in 0..self.depth.len() {
            let length = self.depth[state] + 1;
            if best.is_some_and(|(shortest, ..)| length > shortest) {
                break; // states come by nondecreasing depth
            }
            for (action, edge) in self.edges_of(state).iter().enumerate() {
                if let Edge::End(reward) = *edge
                    && reward > 0.0
                    && best.is_none_or(|(_, most, ..)| reward > most)
                {
                    best = Some((length, reward, state, action));
                }
            }
        }
        let (length, _, state, action) = best?;
        let mut actions = vec![action];
        let mut at = state;
        while let Some((parent, action)) = self.parent[at] {
            actions.push(action);
            at = parent as usize;
        }
        actions.reverse();
        let mut env = start.clone();
        let mut obs = vec![0u8; start.spec().obs_len()];
        let mut returns = Returns::ZERO;
        let mut discount = 1.0;
        for &action in &actions {
            let step = env.step(action, &mut obs);
            add_reward(&mut returns, &mut discount, &step, gamma);
        }
        debug_assert_eq!(actions.len(), length as usize);
        Some(Optimal {
            length: actions.len(),
            returns,
        })
    }

    /// Each state's fewest steps to a rewarded ending (`u32::MAX`: none), by a breadth-first
    /// search backwards from the states with a rewarded ending.
    fn distances(&self) -> Vec<u32> {
        let states = self.depth.len();
        // The predecessors of every state, in compressed rows: those of `s` are
        // `from[first[s]..first[s + 1]]`.
        let mut first = vec![0usize; states + 1];
        for edge in &self.edges {
            if let Edge::To(to) = *edge {
                first[to as usize + 1] += 1;
            }
        }
        for s in 0..states {
            first[s + 1] += first[s];
        }
        let mut fill = first.clone();
        let mut from = vec![0u32; first[states]];
        for (i, edge) in self.edges.iter().enumerate() {
            if let Edge::To(to) = *edge {
                from[fill[to as usize]] = (i / self.actions) as u32;
                fill[to as usize] += 1;
            }
        }
        let mut distance = vec![u32::MAX; states];
        let mut queue = VecDeque::new();
        for (state, d) in distance.iter_mut().enumerate() {
            let rewarded = self
                .edges_of(state)
                .iter()
                .any(|e| matches!(*e, Edge::End(r) if r > 0.0));
            if rewarded {
                *d = 1;
                queue.push_back(state);
            }
        }
        while let Some(state) = queue.pop_front() {
            for &p in &from[first[state]..first[state + 1]] {
                let p = p as usize;
                if distance[p] == u32::MAX {
                    distance[p] = distance[state] + 1;
                    queue.push_back(p);
                }
            }
        }
        distance
    }

    /// The optimal agent's action in each state: one that leads closest to a rewarded ending,
    /// the lowest on a tie (0 where none leads to one).
    fn best_actions(&self) -> Vec<usize> {
        let distance = self.distances();
        (0..self.depth.len())
            .map(|state| {
                let cost = |edge: &Edge| match *edge {
                    Edge::End(r) if r > 0.0 => 1,
                    Edge::To(to) => distance[to as usize].saturating_add(1),
                    _ => u32::MAX,
                };
                let edges = self.edges_of(state);
                (0..self.actions)
                    .min_by_key(|&a| (cost(&edges[a]), a))
                    .unwrap_or(0)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use srdqn_env::doorkey::Layout;
    use srdqn_env::minigrid::{Cell, LOCKED, YELLOW};
    use srdqn_env::{DoorKey, DoorKeyConfig, OfficeTask};

    use super::*;
    use crate::domain::doorkey::{DoorKeyDomain, DoorKeyGrid, doorkey_ceiling};

    const OFFICE_MAX_STEPS: f64 = 250.0;

    fn config(text: &str) -> RunConfig {
        RunConfig::parse(text, "t.toml", &[]).unwrap()
    }

    fn doorkey5(eps: f64) -> RunConfig {
        config(&format!(
            "seed = 4\n[env]\nname = \"doorkey\"\nsize = 5\nactions = \"paper\"\n\
             [agent]\ngamma = 0.95\nexploration_final_eps = {eps}\n"
        ))
    }

    fn office(task: OfficeTask, eps: f64) -> RunConfig {
        config(&format!(
            "[env]\nname = \"officeworld\"\ntask = \"{}\"\n\
             [agent]\ngamma = 0.9\nexploration_final_eps = {eps}\n",
            task.name()
        ))
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn officeworld_optimum_is_the_hand_checked_shortest_episode() {
        // Lengths from crates/env/tests/suite/officeworld.rs::shortest_solutions_on_the_paper_map.
        for (task, length) in [(OfficeTask::DeliverCoffee, 15), (OfficeTask::PatrolABC, 22)] {
            let c = ceiling(&office(task, 0.05), 1, 5).unwrap();
            // OfficeWorld pays 1 − 0.9·steps/max_steps, computed as the environment does.
            let reward = 1.0 - 0.9 * (length as f64 / OFFICE_MAX_STEPS);
            assert_eq!((c.layouts, c.solvable), (1, 1), "{task:?}");
            assert_eq!(c.optimal.undiscounted, reward, "{task:?}");
            let discounted = 0.9f64.powi(length - 1) * reward;
            assert!(close(c.optimal.discounted, discounted), "{task:?}: {c:?}");
            assert!(
                c.with_epsilon.undiscounted <= c.optimal.undiscounted,
                "{task:?}: {c:?}"
            );
        }
    }

    #[test]
    fn with_epsilon_zero_the_epsilon_ceiling_is_the_optimum() {
        for config in [doorkey5(0.0), office(OfficeTask::PatrolABC, 0.0)] {
            let c = ceiling(&config, 6, 10).unwrap();
            assert_eq!(c.epsilon, 0.0);
            assert!(c.optimal.undiscounted > 0.0, "{c:?}");
            assert_eq!(c.with_epsilon, c.optimal);
        }
    }

    #[test]
    fn doorkey_no_random_episode_beats_the_optimum_and_epsilon_costs() {
        let config = doorkey5(0.3);
        let env_config = DoorKeyDomain::read_config(&config.env).unwrap();
        let mut env = DoorKey::new(env_config).unwrap();
        let mut obs = vec![0u8; env.spec().obs_len()];
        let layouts = 4;
        let settings = Settings {
            gamma: config.agent.gamma,
            epsilon: 0.0,
            episodes: 1,
        };
        let mut random = Pcg64Mcg::seed_from_u64(11);
        let mut wins = 0;
        for k in 0..layouts {
            env.reset(Some(eval_seed(config.seed, k)), &mut obs);
            let layout = doorkey_ceiling(&env, &settings, &mut Pcg64Mcg::seed_from_u64(0));
            let optimal = layout.optimal.expect("one-key DoorKey is always solvable");
            for _ in 0..200 {
                let mut episode = env.clone();
                let (mut returns, mut discount) = (Returns::ZERO, 1.0);
                loop {
                    let step = episode.step(random.random_range(0..5), &mut obs);
                    add_reward(&mut returns, &mut discount, &step, settings.gamma);
                    if step.done() {
                        break;
                    }
                }
                wins += (returns.undiscounted > 0.0) as usize;
                assert!(
                    returns.undiscounted <= optimal.returns.undiscounted
                        && returns.discounted <= optimal.returns.discounted,
                    "layout {k}: random {returns:?} above the optimum {optimal:?}"
                );
            }
        }
        assert!(wins > 0, "some random episodes succeed, so the check bites");
        let c = ceiling(&config, layouts as usize, 50).unwrap();
        assert_eq!((c.layouts, c.solvable, c.epsilon), (4, 4, 0.3));
        for (with, optimal) in [
            (c.with_epsilon.undiscounted, c.optimal.undiscounted),
            (c.with_epsilon.discounted, c.optimal.discounted),
        ] {
            assert!(0.0 < with && with < optimal, "{c:?}");
        }
        assert_eq!(ceiling(&config, layouts as usize, 50).unwrap(), c);
    }

    /// ```text
    /// # # # # # # #
    /// # . . # . . #
    /// # > . D . . #     agent at (1, 2) facing +x; yellow door locked at (3, 2)
    /// # K . # . G #     key at (1, 3), goal at (5, 3)
    /// # # # # # # #
    /// ```
    fn hand_layout() -> Layout {
        let (w, h) = (7, 5);
        let mut cells = vec![Cell::EMPTY; w * h];
        for y in 0..h {
            for x in 0..w {
                if x == 0 || y == 0 || x == w - 1 || y == h - 1 || x == 3 {
                    cells[y * w + x] = Cell::WALL;
                }
            }
        }
        cells[2 * w + 3] = Cell::door(YELLOW, LOCKED);
        cells[3 * w + 1] = Cell::key(YELLOW);
        cells[3 * w + 5] = Cell::GOAL;
        Layout {
            width: w,
            height: h,
            cells,
            agent_pos: (1, 2),
            agent_dir: 0,
            carrying: None,
        }
    }

    #[test]
    fn doorkey_search_finds_the_hand_counted_optimum() {
        let config = DoorKeyConfig {
            actions: srdqn_env::ActionSet::Paper,
            ..DoorKeyConfig::default()
        };
        let mut env = DoorKey::from_layout(config, hand_layout()).unwrap();
        let mut obs = vec![0u8; env.spec().obs_len()];
        env.reset(None, &mut obs);
        // By hand: right (face the key), pickup, left, forward to (2, 2), toggle, forward
        // through the door to (3, 2), forward to (4, 2), forward to (5, 2), right, forward
        // onto the goal: 10. No fewer: 5 moves (x 1 → 5, y 2 → 3), the pickup, the toggle,
        // and 3 turns (to the key, back to the door, down to the goal row).
        let length = 10;
        let settings = Settings {
            gamma: 0.9,
            epsilon: 0.0,
            episodes: 1,
        };
        let layout = doorkey_ceiling(&env, &settings, &mut Pcg64Mcg::seed_from_u64(0));
        let optimal = layout.optimal.expect("the hand layout is solvable");
        assert_eq!(optimal.length, length);
        // MiniGrid pays 1 − 0.9·steps/max_steps, max_steps = 10·7·5.
        let reward = 1.0 - 0.9 * (length as f64 / 350.0);
        assert_eq!(optimal.returns.undiscounted, reward);
        assert!(close(
            optimal.returns.discounted,
            0.9f64.powi(length as i32 - 1) * reward
        ));
        assert_eq!(layout.with_epsilon, optimal.returns);
    }

    #[test]
    fn an_unsolvable_layout_counts_zero() {
        // The key is walled in behind the door it opens.
        let mut layout = hand_layout();
        layout.cells[3 * 7 + 1] = Cell::EMPTY;
        layout.cells[3 * 7 + 4] = Cell::key(YELLOW);
        let mut env = DoorKey::from_layout(DoorKeyConfig::default(), layout).unwrap();
        let mut obs = vec![0u8; env.spec().obs_len()];
        env.reset(None, &mut obs);
        let settings = Settings {
            gamma: 0.9,
            epsilon: 0.3,
            episodes: 3,
        };
        let layout = doorkey_ceiling(&env, &settings, &mut Pcg64Mcg::seed_from_u64(0));
        assert_eq!(layout.optimal, None);
        assert_eq!(layout.with_epsilon, Returns::ZERO);
    }

    #[test]
    fn the_watched_cells_tell_states_apart_as_the_whole_grid() {
        // The state of the brief, with every cell, against the watched cells' one: the same
        // states, the same ceiling, with and without drop, with one key and with several.
        let whole = |e: &DoorKey| (e.agent_pos(), e.agent_dir(), e.carrying(), e.layout().cells);
        for (actions, size, keys) in [("paper", 6, 1), ("paper", 6, 3), ("minigrid", 5, 2)] {
            let config = config(&format!(
                "[env]\nname = \"doorkey\"\nsize = {size}\nkeys = {keys}\nactions = \"{actions}\"\n"
            ));
            let env_config = DoorKeyDomain::read_config(&config.env).unwrap();
            let mut env = DoorKey::new(env_config).unwrap();
            let mut obs = vec![0u8; env.spec().obs_len()];
            let settings = Settings {
                gamma: 0.95,
                epsilon: 0.3,
                episodes: 5,
            };
            for k in 0..3 {
                env.reset(Some(eval_seed(0, k)), &mut obs);
                let grid = DoorKeyGrid::new(&env);
                let watched = StateGraph::explore(&env, &|e: &DoorKey| grid.state(e));
                let all = StateGraph::explore(&env, &whole);
                assert_eq!(watched.depth, all.depth, "{actions}, {keys} keys");
                assert_eq!(watched.edges, all.edges, "{actions}, {keys} keys");
                let mut rng = Pcg64Mcg::seed_from_u64(k);
                let by_watched = doorkey_ceiling(&env, &settings, &mut rng.clone());
                let by_all = layout_ceiling(&env, whole, &settings, &mut rng);
                assert_eq!(by_watched, by_all);
            }
        }
    }

    #[test]
    fn no_layouts_or_episodes_is_an_error() {
        assert!(ceiling(&doorkey5(0.3), 0, 5).is_err());
        assert!(ceiling(&doorkey5(0.3), 5, 0).is_err());
    }
}

//! DoorKey: layout invariants (property tests), MiniGrid's layout distribution (chi-square),
//! action semantics on hand-made layouts, and rejection of bad configurations and layouts.

use proptest::prelude::*;
use srdqn_env::doorkey::{DoorKeyError, Layout, max_keys};
use srdqn_env::minigrid::{
    Action, CLOSED, Cell, DOOR, GOAL, KEY, LOCKED, OPEN, RED, VIEW_LEN, WALL, YELLOW,
};
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment, Observation};

fn doorkey(size: usize, n_keys: usize) -> DoorKey {
    DoorKey::new(DoorKeyConfig {
        size,
        n_keys,
        ..DoorKeyConfig::default()
    })
    .unwrap()
}

/// The wall column of a generated layout: the one inner column that is all wall but the door.
fn split_of(env: &DoorKey) -> usize {
    let h = env.height() as i64;
    (1..env.width() as i64 - 1)
        .find(|&x| {
            (0..h).all(|y| matches!(env.cell(x, y).object, WALL | DOOR))
                && (0..h).any(|y| env.cell(x, y).object == DOOR)
        })
        .expect("a wall column with the door") as usize
}

fn count(env: &DoorKey, object: u8) -> usize {
    let mut n = 0;
    for y in 0..env.height() as i64 {
        for x in 0..env.width() as i64 {
            n += (env.cell(x, y).object == object) as usize;
        }
    }
    n
}

/// Generated layouts hold MiniGrid's invariants, before and during random play.
fn check_invariants(env: &DoorKey, n_keys: usize) {
    let (w, h) = (env.width(), env.height());
    let (ax, ay) = env.agent_pos();
    let under = env.cell(ax as i64, ay as i64);
    assert!(under.can_overlap(), "agent on {}", under.describe());
    assert!(
        ax > 0 && ay > 0 && ax < w - 1 && ay < h - 1,
        "agent on the border"
    );
    assert_eq!(count(env, GOAL), 1, "one goal");
    assert_eq!(
        env.cell(w as i64 - 2, h as i64 - 2),
        Cell::GOAL,
        "goal in the corner"
    );
    assert_eq!(count(env, DOOR), 1, "one door");
    let split = split_of(env);
    assert!((2..=w - 3).contains(&split), "wall column {split}");
    let door_y = (0..h as i64)
        .find(|&y| env.cell(split as i64, y).object == DOOR)
        .unwrap();
    assert!((1..=w as i64 - 3).contains(&door_y), "door row {door_y}");
    let keys = count(env, KEY) + env.carrying().is_some() as usize;
    assert_eq!(keys, n_keys, "keys are never created or lost");
    assert!(env.step_count() <= env.max_steps());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn generated_layouts_and_play_keep_invariants(
        size in 5usize..=16,
        keys in 1usize..=6,
        seed in any::<u64>(),
        actions in proptest::collection::vec(0usize..7, 0..300),
    ) {
        let n_keys = keys.min(max_keys(size));
        let mut env = doorkey(size, n_keys);
        let mut obs = vec![0u8; VIEW_LEN];
        env.reset(Some(seed), &mut obs);
        check_invariants(&env, n_keys);
        // Fresh layout: the door is locked and the agent carries nothing; left of the wall
        // lie the agent and every key.
        let split = split_of(&env);
        prop_assert!(env.agent_pos().0 < split);
        prop_assert!(env.carrying().is_none());
        let door_color = (0..size as i64).map(|y| env.cell(split as i64, y)).find(|c| c.object == DOOR).unwrap();
        prop_assert_eq!(door_color.state, LOCKED);
        if n_keys == 1 { prop_assert_eq!(door_color.color, YELLOW); }
        let mut colours = vec![];
        for y in 0..size as i64 { for x in 0..size as i64 {
            let c = env.cell(x, y);
            if c.object == KEY { prop_assert!((x as usize) < split); colours.push(c.color); }
        }}
        colours.sort();
        colours.dedup();
        prop_assert_eq!(colours.len(), n_keys, "distinct key colours");
        prop_assert!(colours.contains(&door_color.color), "the door's key exists");
        for (t, &a) in actions.iter().enumerate() {
            let step = env.step(a, &mut obs);
            check_invariants(&env, n_keys);
            prop_assert_eq!(step.truncated, t + 1 >= env.max_steps() as usize);
            prop_assert!(step.reward >= 0.0 && step.reward < 1.0);
            prop_assert_eq!(step.reward > 0.0, step.terminated);
            prop_assert!(obs.iter().all(|&v| v <= 10));
            let me = (3 * 7 + 6) * 3;
            let shown = env.carrying().unwrap_or(Cell::EMPTY).encode();
            prop_assert_eq!(&obs[me..me + 3], &shown[..]);
            if step.done() { break; }
        }
    }

    #[test]
    fn same_seed_same_episode(seed in any::<u64>(), keys in 1usize..=6) {
        let play = || {
            let mut env = doorkey(8, keys);
            let mut obs = vec![0u8; VIEW_LEN];
            env.reset(Some(seed), &mut obs);
            let mut trace = obs.clone();
            for t in 0..50 { env.step(t % 7, &mut obs); trace.extend_from_slice(&obs); }
            (env.layout(), trace)
        };
        prop_assert_eq!(play(), play());
    }
}

#[test]
fn truncation_exactly_at_max_steps() {
    let mut env = doorkey(5, 1);
    let mut obs = vec![0u8; VIEW_LEN];
    env.reset(Some(3), &mut obs);
    assert_eq!(env.max_steps(), 250);
    for t in 1..=250 {
        let step = env.step(Action::Left as usize, &mut obs);
        assert_eq!(step.truncated, t == 250, "step {t}");
        assert!(!step.terminated);
    }
}

/// Wilson–Hilferty upper quantile of χ²(df) at p = 0.001 (z = 3.09).
fn chi2_critical(df: f64) -> f64 {
    let a = 2.0 / (9.0 * df);
    df * (1.0 - a + 3.09 * a.sqrt()).powi(3)
}

fn chi2(observed: &[f64], expected: &[f64]) -> f64 {
    observed
        .iter()
        .zip(expected)
        .filter(|(_, e)| **e > 0.0)
        .map(|(o, e)| (o - e) * (o - e) / e)
        .sum()
}

#[test]
fn layouts_follow_minigrid_distribution() {
    // MiniGrid DoorKey-8x8: split ∈ [2,5], door_y ∈ [1,5], heading ∈ [0,3] uniform; agent
    // uniform over the left room's cells; key uniform over the left cells other than the agent's.
    const N: usize = 20_000;
    let (w, h) = (8usize, 8usize);
    let mut env = doorkey(w, 1);
    let mut obs = vec![0u8; VIEW_LEN];
    env.reset(Some(12345), &mut obs);
    let mut split_n = [0.0; 8];
    let mut door_n = [0.0; 8];
    let mut dir_n = [0.0; 4];
    let mut agent_n = vec![0.0; w * w * h];
    let mut agent_e = vec![0.0; w * w * h];
    let mut key_n = vec![0.0; w * w * h];
    let mut key_e = vec![0.0; w * w * h];
    for _ in 0..N {
        env.reset(None, &mut obs);
        let split = split_of(&env);
        let door_y = (0..h as i64)
            .find(|&y| env.cell(split as i64, y).object == DOOR)
            .unwrap();
        let (ax, ay) = env.agent_pos();
        split_n[split] += 1.0;
        door_n[door_y as usize] += 1.0;
        dir_n[env.agent_dir() as usize] += 1.0;
        let room: Vec<(usize, usize)> = (1..split)
            .flat_map(|x| (1..h - 1).map(move |y| (x, y)))
            .collect();
        let bin = |x: usize, y: usize| (split * w + x) * h + y;
        agent_n[bin(ax, ay)] += 1.0;
        let mut key = None;
        for &(x, y) in &room {
            agent_e[bin(x, y)] += 1.0 / room.len() as f64;
            if (x, y) != (ax, ay) {
                key_e[bin(x, y)] += 1.0 / (room.len() - 1) as f64;
            }
            if env.cell(x as i64, y as i64).object == KEY {
                key = Some((x, y));
            }
        }
        let (kx, ky) = key.expect("key in the left room");
        key_n[bin(kx, ky)] += 1.0;
    }
    let uniform = |n: usize| vec![N as f64 / n as f64; n];
    let cases: [(&str, Vec<f64>, Vec<f64>); 5] = [
        ("wall column", split_n[2..=5].to_vec(), uniform(4)),
        ("door row", door_n[1..=5].to_vec(), uniform(5)),
        ("heading", dir_n.to_vec(), uniform(4)),
        ("agent cell | wall column", agent_n, agent_e),
        ("key cell | wall column, agent", key_n, key_e),
    ];
    for (name, observed, expected) in cases {
        let bins = expected.iter().filter(|e| **e > 0.0).count();
        // Degrees of freedom: bins less one per conditioning group (4 wall columns).
        let df = if name.contains('|') {
            bins - 4
        } else {
            bins - 1
        } as f64;
        let stat = chi2(&observed, &expected);
        assert!(
            stat < chi2_critical(df),
            "{name}: chi2 {stat:.1} over {df} df exceeds {:.1}",
            chi2_critical(df)
        );
        let total: f64 = observed.iter().sum();
        assert_eq!(total as usize, N, "{name}: every reset counted");
    }
}

/// A 5x5 world: wall column at x = 2, door at (2, 1), goal at (3, 3).
fn small_layout(door: Cell, agent: (usize, usize), dir: u8, carrying: Option<Cell>) -> Layout {
    let (w, h) = (5, 5);
    let mut cells = vec![Cell::EMPTY; w * h];
    for y in 0..h {
        for x in 0..w {
            if x == 0 || y == 0 || x == w - 1 || y == h - 1 || x == 2 {
                cells[y * w + x] = Cell::WALL;
            }
        }
    }
    cells[w + 2] = door;
    cells[3 * w + 3] = Cell::GOAL;
    Layout {
        width: w,
        height: h,
        cells,
        agent_pos: agent,
        agent_dir: dir,
        carrying,
    }
}

fn run(layout: Layout, actions: &[Action]) -> (DoorKey, Vec<srdqn_env::Step>) {
    let mut env = DoorKey::from_layout(DoorKeyConfig::default(), layout).unwrap();
    let mut obs = vec![0u8; VIEW_LEN];
    env.reset(None, &mut obs);
    let steps = actions
        .iter()
        .map(|&a| env.step_minigrid(a, &mut obs))
        .collect();
    (env, steps)
}

#[test]
fn locked_door_opens_only_with_its_key() {
    let locked = Cell::door(YELLOW, LOCKED);
    // Facing the door (+x) from (1, 1).
    let (env, _) = run(small_layout(locked, (1, 1), 0, None), &[Action::Toggle]);
    assert_eq!(env.cell(2, 1), locked, "no key: nothing happens");
    let (env, _) = run(
        small_layout(locked, (1, 1), 0, Some(Cell::key(RED))),
        &[Action::Toggle],
    );
    assert_eq!(env.cell(2, 1), locked, "wrong colour: nothing happens");
    let (env, _) = run(
        small_layout(locked, (1, 1), 0, Some(Cell::key(YELLOW))),
        &[Action::Toggle],
    );
    assert_eq!(env.cell(2, 1), Cell::door(YELLOW, OPEN), "right key opens");
    assert_eq!(
        env.carrying(),
        Some(Cell::key(YELLOW)),
        "the key stays carried"
    );
}

#[test]
fn unlocked_door_flips_and_blocks_when_closed() {
    let closed = Cell::door(YELLOW, CLOSED);
    let (env, _) = run(
        small_layout(closed, (1, 1), 0, None),
        &[Action::Forward, Action::Toggle, Action::Forward],
    );
    assert_eq!(
        env.agent_pos(),
        (2, 1),
        "blocked while closed, then through"
    );
    assert_eq!(env.cell(2, 1), Cell::door(YELLOW, OPEN));
    let (env, _) = run(
        small_layout(closed, (1, 1), 0, None),
        &[Action::Toggle, Action::Toggle, Action::Forward],
    );
    assert_eq!(env.cell(2, 1), Cell::door(YELLOW, CLOSED), "open → closed");
    assert_eq!(env.agent_pos(), (1, 1));
}

#[test]
fn pickup_and_drop_follow_minigrid() {
    let mut layout = small_layout(Cell::door(YELLOW, LOCKED), (1, 1), 1, None);
    layout.cells[2 * 5 + 1] = Cell::key(YELLOW); // key at (1, 2), in front (heading +y)
    let (env, _) = run(layout.clone(), &[Action::Forward, Action::Pickup]);
    assert_eq!(env.agent_pos(), (1, 1), "keys block");
    assert_eq!(env.carrying(), Some(Cell::key(YELLOW)));
    assert_eq!(env.cell(1, 2), Cell::EMPTY);
    // Drop needs an empty front cell; a wall in front keeps the key.
    let (env, _) = run(
        layout.clone(),
        &[Action::Pickup, Action::Left, Action::Drop],
    );
    assert_eq!(
        env.carrying(),
        Some(Cell::key(YELLOW)),
        "no drop onto a wall"
    );
    let (env, _) = run(layout.clone(), &[Action::Pickup, Action::Drop]);
    assert_eq!((env.carrying(), env.cell(1, 2)), (None, Cell::key(YELLOW)));
    // Pickup while carrying does nothing.
    layout.carrying = Some(Cell::key(RED));
    let (env, _) = run(layout, &[Action::Pickup]);
    assert_eq!(
        (env.carrying(), env.cell(1, 2)),
        (Some(Cell::key(RED)), Cell::key(YELLOW))
    );
}

#[test]
fn goal_reward_and_simultaneous_truncation() {
    let open = Cell::door(YELLOW, OPEN);
    let mut layout = small_layout(open, (3, 2), 1, None); // right room, facing the goal at (3, 3)
    layout.cells[2 * 5 + 2] = Cell::WALL;
    let mut env = DoorKey::from_layout(
        DoorKeyConfig {
            max_steps: Some(3),
            ..DoorKeyConfig::default()
        },
        layout,
    )
    .unwrap();
    let mut obs = vec![0u8; VIEW_LEN];
    env.reset(None, &mut obs);
    env.step_minigrid(Action::Left, &mut obs);
    env.step_minigrid(Action::Right, &mut obs);
    let step = env.step_minigrid(Action::Forward, &mut obs);
    assert!(step.terminated && step.truncated, "both on the last step");
    assert!((step.reward - (1.0 - 0.9 * 3.0 / 3.0)).abs() < 1e-12);
    assert_eq!(env.agent_pos(), (3, 3), "the agent enters the goal");
}

#[test]
fn paper_action_set_maps_to_minigrid_ids() {
    let set = ActionSet::Paper.actions();
    assert_eq!(
        set,
        &[
            Action::Left,
            Action::Right,
            Action::Forward,
            Action::Pickup,
            Action::Toggle
        ]
    );
    let env = DoorKey::new(DoorKeyConfig {
        actions: ActionSet::Paper,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    assert_eq!(
        env.spec().action_names,
        vec!["left", "right", "forward", "pickup", "toggle"]
    );
    // Paper id 4 is MiniGrid's toggle: it opens the door for a carried key.
    let layout = small_layout(
        Cell::door(YELLOW, LOCKED),
        (1, 1),
        0,
        Some(Cell::key(YELLOW)),
    );
    let mut env = DoorKey::from_layout(
        DoorKeyConfig {
            actions: ActionSet::Paper,
            ..DoorKeyConfig::default()
        },
        layout,
    )
    .unwrap();
    let mut obs = vec![0u8; VIEW_LEN];
    env.reset(None, &mut obs);
    env.step(4, &mut obs);
    assert_eq!(env.cell(2, 1).state, OPEN);
}

#[test]
fn full_observation_is_fully_obs_wrapper() {
    let layout = small_layout(Cell::door(YELLOW, LOCKED), (1, 3), 3, None);
    let mut env = DoorKey::from_layout(
        DoorKeyConfig {
            observation: Observation::Full,
            ..DoorKeyConfig::default()
        },
        layout.clone(),
    )
    .unwrap();
    assert_eq!(env.spec().obs_shape, vec![5, 5, 3]);
    let mut obs = vec![0u8; 75];
    env.reset(None, &mut obs);
    for x in 0..5 {
        for y in 0..5 {
            let at = (x * 5 + y) * 3;
            let want = if (x, y) == (1, 3) {
                [10, 0, 3]
            } else {
                layout.cells[y * 5 + x].encode()
            };
            assert_eq!(obs[at..at + 3], want, "cell ({x},{y})");
        }
    }
}

#[test]
fn bad_configs_and_layouts_are_rejected_with_reasons() {
    let err = |c: DoorKeyConfig| DoorKey::new(c).unwrap_err();
    let small = err(DoorKeyConfig {
        size: 4,
        ..DoorKeyConfig::default()
    });
    assert!(
        matches!(small, DoorKeyError::TooSmall { width: 4, .. }),
        "{small}"
    );
    let many = err(DoorKeyConfig {
        size: 5,
        n_keys: 3,
        ..DoorKeyConfig::default()
    });
    assert!(
        matches!(many, DoorKeyError::TooManyKeys { max: 2, .. }),
        "{many}"
    );
    assert!(many.to_string().contains("at most 2"), "{many}");
    assert!(matches!(
        err(DoorKeyConfig {
            n_keys: 0,
            ..DoorKeyConfig::default()
        }),
        DoorKeyError::NoKeys
    ));

    let good = small_layout(Cell::door(YELLOW, LOCKED), (1, 1), 0, None);
    let reject = |l: Layout| DoorKey::from_layout(DoorKeyConfig::default(), l).unwrap_err();

    let mut no_goal = good.clone();
    no_goal.cells[3 * 5 + 3] = Cell::EMPTY;
    assert_eq!(reject(no_goal), DoorKeyError::NoGoal);

    let in_wall = Layout {
        agent_pos: (2, 2),
        ..good.clone()
    };
    let e = reject(in_wall);
    assert!(
        matches!(e, DoorKeyError::AgentBlocked { x: 2, y: 2, .. }),
        "{e}"
    );
    assert!(
        e.to_string().contains("(2,2)") && e.to_string().contains("wall"),
        "{e}"
    );

    let mut colour = good.clone();
    colour.cells[5 + 2] = Cell::door(9, LOCKED);
    let e = reject(colour);
    assert!(
        matches!(
            e,
            DoorKeyError::UnknownColor {
                x: 2,
                y: 1,
                code: 9
            }
        ),
        "{e}"
    );

    let mut object = good.clone();
    object.cells[2 * 5 + 1] = Cell::new(6, 0, 0);
    assert!(matches!(
        reject(object),
        DoorKeyError::UnknownObject {
            x: 1,
            y: 2,
            code: 6
        }
    ));

    let tiny = Layout {
        width: 4,
        height: 4,
        cells: vec![Cell::WALL; 16],
        ..good.clone()
    };
    assert!(matches!(reject(tiny), DoorKeyError::TooSmall { .. }));

    let short = Layout {
        cells: vec![Cell::EMPTY; 3],
        ..good.clone()
    };
    assert!(matches!(
        reject(short),
        DoorKeyError::CellCount {
            got: 3,
            expected: 25,
            ..
        }
    ));

    let border = Layout {
        agent_pos: (0, 2),
        ..good.clone()
    };
    assert!(matches!(reject(border), DoorKeyError::AgentOutside { .. }));

    let dir = Layout {
        agent_dir: 4,
        ..good.clone()
    };
    assert_eq!(reject(dir), DoorKeyError::BadDirection(4));

    let mut state = good;
    state.cells[3 * 5 + 3] = Cell::new(GOAL, 1, 2);
    assert!(matches!(
        reject(state),
        DoorKeyError::BadState { x: 3, y: 3, .. }
    ));
}

#[test]
fn multikey_layouts_are_solvable_without_other_keys() {
    // Independent check: breadth-first search where every key but the matching one is a wall.
    for (size, keys) in [(5, 2), (6, 4), (8, 4), (16, 4)] {
        let mut env = doorkey(size, keys);
        let mut obs = vec![0u8; VIEW_LEN];
        env.reset(Some(size as u64), &mut obs);
        for _ in 0..300 {
            env.reset(None, &mut obs);
            let l = env.layout();
            let w = l.width;
            let split = split_of(&env);
            let door_y = (0..w)
                .find(|&y| l.cells[y * w + split].object == DOOR)
                .unwrap();
            let door = l.cells[door_y * w + split];
            let key = (0..l.cells.len())
                .find(|&i| l.cells[i] == Cell::key(door.color))
                .unwrap();
            let free =
                |i: usize, key_free: bool| l.cells[i].can_overlap() || (key_free && i == key);
            let reach = |key_free: bool| {
                let mut seen = vec![false; l.cells.len()];
                let mut stack = vec![l.agent_pos.1 * w + l.agent_pos.0];
                while let Some(i) = stack.pop() {
                    if std::mem::replace(&mut seen[i], true) {
                        continue;
                    }
                    for j in [i - 1, i + 1, i - w, i + w] {
                        if free(j, key_free) && !seen[j] {
                            stack.push(j);
                        }
                    }
                }
                seen
            };
            let before = reach(false);
            assert!(
                [key - 1, key + 1, key - w, key + w]
                    .iter()
                    .any(|&j| before[j]),
                "{size}x{size} {keys} keys: matching key unreachable\n{env}"
            );
            assert!(
                reach(true)[door_y * w + split - 1],
                "{size}x{size} {keys} keys: door unreachable\n{env}"
            );
        }
    }
}

#[test]
fn render_gives_every_key_colour_its_own_letter() {
    // Six keys: all of MiniGrid's colours, green and grey among them.
    let mut env = doorkey(16, 6);
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(3), &mut obs);
    let text = env.render();
    let mut keys: Vec<&str> = text
        .lines()
        .flat_map(|l| {
            (0..l.len() / 2)
                .map(move |i| &l[2 * i..2 * i + 2])
                .filter(|t| t.starts_with('K'))
        })
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys, ["Ka", "Kb", "Kg", "Kp", "Kr", "Ky"], "{text}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// A one-hot encoding sizes itself from `EnvSpec::highs`: no observation may exceed them.
    #[test]
    fn observations_stay_within_the_spec_highs(
        size in 5usize..=10,
        keys in 1usize..=4,
        full in any::<bool>(),
        seed in any::<u64>(),
        actions in proptest::collection::vec(0usize..7, 0..300),
    ) {
        let mut env = DoorKey::new(DoorKeyConfig {
            size,
            n_keys: keys.min(max_keys(size)),
            observation: if full { Observation::Full } else { Observation::Partial },
            ..DoorKeyConfig::default()
        })
        .unwrap();
        let highs = env.spec().highs();
        prop_assert_eq!(highs.len(), env.spec().obs_len());
        let mut obs = vec![0u8; env.spec().obs_len()];
        env.reset(Some(seed), &mut obs);
        let mut actions = actions.into_iter();
        loop {
            for (e, (&v, &h)) in obs.iter().zip(&highs).enumerate() {
                prop_assert!(v <= h, "entry {} is {} above {}", e, v, h);
            }
            match actions.next() {
                Some(a) if !env.step(a, &mut obs).terminated => {}
                _ => break,
            }
        }
    }
}

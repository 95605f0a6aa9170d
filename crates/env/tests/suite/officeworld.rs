//! OfficeWorld: walls and openings, shortest solutions of every task (hand-checked lengths),
//! decoration termination, rewards, observations and random maps.

use std::collections::{HashSet, VecDeque};

use srdqn_env::officeworld::{
    CELLS, HEIGHT, MapSource, OfficeMap, OfficeObservation, OfficeTask, WIDTH, blocked,
};
use srdqn_env::{Environment, OfficeWorld, OfficeWorldConfig};

/// The openings as the fact sheet states them, written independently of the crate's rule.
fn oracle_open(from: (i32, i32), to: (i32, i32)) -> bool {
    let (x, y) = from;
    let (nx, ny) = to;
    if nx < 0 || ny < 0 || nx >= 12 || ny >= 9 {
        return false;
    }
    if y == ny {
        let boundary = x.min(nx);
        if [2, 5, 8].contains(&boundary) {
            return y == 1 || y == 7;
        }
        true
    } else {
        let boundary = y.min(ny);
        match boundary {
            2 => x == 1 || x == 10,
            5 => [1, 4, 7, 10].contains(&x),
            _ => true,
        }
    }
}

#[test]
fn every_opening_and_blocked_move() {
    let moves = [(0, 1), (1, 0), (0, -1), (-1, 0)];
    let mut blocked_inner = 0;
    for x in 0..WIDTH {
        for y in 0..HEIGHT {
            for (a, (dx, dy)) in moves.iter().enumerate() {
                let to = (x as i32 + dx, y as i32 + dy);
                let open = oracle_open((x as i32, y as i32), to);
                assert_eq!(blocked((x, y), a), !open, "({x},{y}) action {a}");
                let inside = to.0 >= 0 && to.1 >= 0 && to.0 < 12 && to.1 < 9;
                blocked_inner += (inside && !open) as usize;
            }
        }
    }
    // Vertical walls: 3 boundaries × 7 rows; horizontal: 10 + 8 columns; both directions.
    assert_eq!(blocked_inner, 2 * (3 * 7 + 10 + 8));
}

fn env(task: OfficeTask, map: MapSource) -> OfficeWorld {
    OfficeWorld::new(OfficeWorldConfig {
        task,
        map,
        ..OfficeWorldConfig::default()
    })
    .unwrap()
}

/// Breadth-first search over (position, flags) through real `step`s, never entering a
/// decoration: the length of the shortest successful episode.
fn shortest_solution(mut start: OfficeWorld) -> Option<usize> {
    let mut obs = vec![0u8; start.spec().obs_len()];
    start.reset(None, &mut obs);
    let key = |e: &OfficeWorld| (e.agent_pos(), e.has_coffee(), e.has_mail(), e.visited());
    let mut seen = HashSet::from([key(&start)]);
    let mut queue = VecDeque::from([(start, 0usize)]);
    while let Some((state, depth)) = queue.pop_front() {
        for action in 0..4 {
            let mut next = state.clone();
            let step = next.step(action, &mut obs);
            if step.terminated && step.reward > 0.0 {
                return Some(depth + 1);
            }
            if !step.terminated && seen.insert(key(&next)) {
                queue.push_back((next, depth + 1));
            }
        }
    }
    None
}

#[test]
fn shortest_solutions_on_the_paper_map() {
    // Hand-checked on the drawn map (decorations at (4,1), (7,1), (4,7), (7,7), (1,4), (10,4)):
    // coffee (3,6) is 12 steps up the left side, the office 3 more through (4,6), (4,5);
    // the mail (7,4) is entered only from (7,6): 20 steps, then 9 to the office; the coffee at
    // (3,6) lies on a shortest way to the mail; A is 1 step, B 13 more along y = 1 with two
    // 2-step detours, C 8 more around (10,4), D 13 more along y = 7.
    let expected = [
        (OfficeTask::DeliverCoffee, 15),
        (OfficeTask::DeliverMail, 29),
        (OfficeTask::DeliverCoffeeAndMail, 29),
        (OfficeTask::PatrolAB, 14),
        (OfficeTask::PatrolABC, 22),
        (OfficeTask::PatrolABCD, 35),
    ];
    for (task, length) in expected {
        assert_eq!(
            shortest_solution(env(task, MapSource::Paper)),
            Some(length),
            "{task:?}"
        );
    }
}

#[test]
fn decoration_ends_the_episode_with_nothing() {
    let mut e = env(OfficeTask::PatrolAB, MapSource::Paper);
    let mut obs = vec![0u8; e.spec().obs_len()];
    e.reset(None, &mut obs);
    assert_eq!(e.agent_pos(), (2, 1));
    let s = e.step(1, &mut obs); // right to (3,1)
    assert!(!s.terminated && s.reward == 0.0);
    let s = e.step(1, &mut obs); // right onto the decoration at (4,1)
    assert!(s.terminated && !s.truncated);
    assert_eq!(s.reward, 0.0);
    // Also from the last pre-goal state (the reward-machines quirk would pay 1 here).
    let mut e = env(OfficeTask::DeliverCoffee, MapSource::Paper);
    e.reset(None, &mut obs);
    // To the coffee at (8,2), then down to (8,1) and left onto the decoration (7,1).
    for a in [1, 0, 1, 1, 2, 1, 0, 1, 1] {
        assert!(!e.step(a, &mut obs).terminated);
    }
    assert!(e.has_coffee());
    e.step(2, &mut obs);
    let s = e.step(3, &mut obs);
    assert_eq!(e.agent_pos(), (7, 1));
    assert!(s.terminated && s.reward == 0.0);
}

#[test]
fn reward_decays_with_steps_and_walls_hold_the_agent() {
    let mut e = env(OfficeTask::PatrolAB, MapSource::Paper);
    let mut obs = vec![0u8; e.spec().obs_len()];
    e.reset(None, &mut obs);
    // Bump into the wall below? (2,1) → (2,0) is open; (2,0) → down leaves the map.
    e.step(2, &mut obs);
    assert_eq!(e.agent_pos(), (2, 0));
    e.step(2, &mut obs);
    assert_eq!(e.agent_pos(), (2, 0), "off the map: stays");
    e.step(0, &mut obs);
    e.step(1, &mut obs); // (3,1)
    e.step(3, &mut obs); // (2,1)
    e.step(3, &mut obs); // A (1,1)
    assert_eq!(e.visited(), [true, false, false, false]);
    // A to B along y = 1 with detours at (4,1) and (7,1): 13 steps.
    let route = [1, 1, 0, 1, 1, 2, 1, 0, 1, 1, 2, 1, 1];
    let mut last = None;
    for (k, a) in route.iter().enumerate() {
        let s = e.step(*a, &mut obs);
        assert_eq!(s.terminated, k + 1 == route.len(), "step {k}");
        last = Some(s);
    }
    let t = 6 + route.len();
    let s = last.unwrap();
    assert!((s.reward - (1.0 - 0.9 * t as f64 / 250.0)).abs() < 1e-12);
}

#[test]
fn truncation_at_max_steps_and_observation_layout() {
    let mut e = OfficeWorld::new(OfficeWorldConfig {
        max_steps: 5,
        ..OfficeWorldConfig::default()
    })
    .unwrap();
    assert_eq!(e.spec().obs_len(), CELLS + 6);
    let mut obs = vec![0u8; CELLS + 6];
    e.reset(None, &mut obs);
    assert_eq!(obs.iter().map(|&v| v as usize).sum::<usize>(), 1);
    assert_eq!(obs[12 + 2], 1, "one-hot at y·12 + x for (2,1)");
    for t in 1..=5 {
        let s = e.step(2, &mut obs); // down, down, then held by the map edge
        assert_eq!(s.truncated, t == 5);
    }
    let mut p = OfficeWorld::new(OfficeWorldConfig {
        observation: OfficeObservation::Position,
        ..OfficeWorldConfig::default()
    })
    .unwrap();
    assert_eq!(p.spec().obs_len(), CELLS);
    let mut obs = vec![0u8; CELLS];
    p.reset(None, &mut obs);
    assert_eq!(obs[14], 1);
}

#[test]
fn patrol_flags_follow_the_order() {
    let mut e = env(OfficeTask::PatrolABC, MapSource::Paper);
    let mut obs = vec![0u8; e.spec().obs_len()];
    e.reset(None, &mut obs);
    // Walk to B first (right along y = 1): B is not flagged before A.
    for a in [1, 0, 1, 1, 2, 1, 0, 1, 1, 2, 1, 1] {
        e.step(a, &mut obs);
    }
    assert_eq!(e.agent_pos(), (10, 1));
    assert_eq!(e.visited(), [false; 4]);
    assert_eq!(&obs[CELLS + 2..], &[0, 0, 0, 0]);
}

#[test]
fn random_maps_follow_isa_rules_and_are_solvable() {
    for seed in 0..50 {
        let map = OfficeMap::random(seed);
        assert_eq!(map, OfficeMap::random(seed), "deterministic");
        map.validate().unwrap();
        assert_eq!(map.coffees.len(), 2);
        assert_ne!(map.coffees[0], map.coffees[1]);
        assert_eq!(map.decorations.len(), 6);
        let specials: Vec<_> = map.rooms.iter().chain(&map.decorations).collect();
        for (i, a) in specials.iter().enumerate() {
            for b in &specials[i + 1..] {
                assert_ne!(a, b, "seed {seed}: rooms and decorations share no cell");
                let touching = a.0.abs_diff(b.0) <= 1 && a.1.abs_diff(b.1) <= 1;
                let walled = a.0.abs_diff(b.0) + a.1.abs_diff(b.1) == 1 && {
                    let action = if b.0 > a.0 {
                        1
                    } else if b.0 < a.0 {
                        3
                    } else if b.1 > a.1 {
                        0
                    } else {
                        2
                    };
                    blocked(**a, action)
                };
                assert!(!touching || walled, "seed {seed}: {a:?} next to {b:?}");
            }
        }
        for task in OfficeTask::ALL {
            assert!(
                shortest_solution(env(task, MapSource::Random(seed))).is_some(),
                "seed {seed}: {task:?} unsolvable"
            );
        }
    }
    assert_ne!(OfficeMap::random(1), OfficeMap::random(2));
}

#[test]
fn invalid_maps_are_rejected() {
    let mut map = OfficeMap::paper();
    map.decorations[0] = map.mail;
    let err = OfficeWorld::new(OfficeWorldConfig {
        map: MapSource::Given(map),
        ..OfficeWorldConfig::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("(7,4)"), "{err}");
    let mut map = OfficeMap::paper();
    map.office = (12, 0);
    let err = OfficeWorld::new(OfficeWorldConfig {
        map: MapSource::Given(map),
        ..OfficeWorldConfig::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("outside"), "{err}");
}

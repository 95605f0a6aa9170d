//! Behaviour of the family beyond the recorded traces: ids and geometry as MiniGrid registers
//! them, missions, object identity through boxes, pickups and drops, the action sets, rendering.

use std::collections::VecDeque;

use srdqn_env::family::{FamilyEnv, FamilyError, MiniGridId, Mission};
use srdqn_env::minigrid::{Action, BALL, BOX, Cell, DOOR, KEY, OPEN};
use srdqn_env::{ActionSet, Environment, Step};

#[test]
fn ids_round_trip_through_their_names_and_others_are_refused() {
    for id in MiniGridId::ALL {
        assert_eq!(MiniGridId::from_name(id.name()), Ok(id));
        assert_eq!(FamilyEnv::new(id).spec().name, id.name());
    }
    assert_eq!(
        MiniGridId::from_name("MiniGrid-KeyCorridorS4R1-v0"),
        Err(FamilyError::UnknownId("MiniGrid-KeyCorridorS4R1-v0".into()))
    );
    assert!(FamilyEnv::from_name("MiniGrid-DoorKey-8x8-v0", ActionSet::Minigrid).is_err());
}

#[test]
fn geometry_and_step_limits_are_minigrids() {
    let expected = [
        (MiniGridId::Unlock, 11, 6, 288),
        (MiniGridId::UnlockPickup, 11, 6, 288),
        (MiniGridId::BlockedUnlockPickup, 11, 6, 576),
        (MiniGridId::KeyCorridorS3R1, 7, 3, 270),
        (MiniGridId::KeyCorridorS3R2, 7, 5, 270),
        (MiniGridId::KeyCorridorS3R3, 7, 7, 270),
        (MiniGridId::KeyCorridorS4R3, 10, 10, 480),
        (MiniGridId::KeyCorridorS5R3, 13, 13, 750),
        (MiniGridId::KeyCorridorS6R3, 16, 16, 1080),
        (MiniGridId::ObstructedMaze1Dl, 11, 6, 288),
        (MiniGridId::ObstructedMaze1Dlh, 11, 6, 288),
        (MiniGridId::ObstructedMaze1Dlhb, 11, 6, 288),
    ];
    for (id, w, h, max) in expected {
        let env = FamilyEnv::new(id);
        assert_eq!(
            (env.width(), env.height(), env.max_steps()),
            (w, h, max),
            "{id}"
        );
        assert_eq!(env.spec().obs_shape, [7, 7, 3]);
        assert_eq!(env.spec().num_actions(), 7);
    }
}

#[test]
fn mission_texts() {
    for color in 0..6 {
        for object in [BOX, BALL] {
            let text = Mission::PickUp { object, color }.text();
            assert!(
                text.starts_with("pick up the ") && !text.contains('?'),
                "{text}"
            );
        }
    }
    assert_eq!(Mission::OpenTheDoor.text(), "open the door");
    let ball = Mission::PickUp {
        object: BALL,
        color: 3,
    };
    assert_eq!(ball.text(), "pick up the purple ball");
    assert_eq!((ball.object(), ball.color()), (BALL, Some(3)));
    assert_eq!(Mission::OpenTheDoor.object(), DOOR);
    assert_eq!(
        Mission::PickUp {
            object: BOX,
            color: 5
        }
        .text(),
        "pick up the grey box"
    );
}

#[test]
fn key_corridor_s3r1_is_a_fixed_strip() {
    // Fact sheet: agent (3, 1), key (1, 1), ball (5, 1), locked door (4, 1), connect_all's door
    // (2, 1); only colours and heading vary, and the heading is never 0.
    let mut env = FamilyEnv::new(MiniGridId::KeyCorridorS3R1);
    let mut obs = vec![0u8; 147];
    for seed in 0..200 {
        env.reset(Some(seed), &mut obs);
        assert_eq!(env.agent_pos(), (3, 1));
        assert_ne!(env.agent_dir(), 0);
        assert_eq!(env.cell(1, 1).object, KEY);
        assert_eq!(env.cell(5, 1).object, BALL);
        assert_eq!(env.cell(4, 1), Cell::door(env.cell(1, 1).color, 2));
        assert_eq!(env.cell(2, 1).encode()[..], [DOOR, env.cell(2, 1).color, 1]);
        assert_eq!(env.target_pos(), Some((5, 1)));
    }
}

/// Turns and walks (left, right, forward through enterable cells) until the agent faces
/// `target`, by breadth-first search over poses. Panics if it cannot.
fn face(env: &mut FamilyEnv, target: (usize, usize), obs: &mut [u8]) {
    const DIRS: [(i64, i64); 4] = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    let key = |(x, y): (usize, usize), d: u8| (y * env.width() + x) * 4 + d as usize;
    let start = (env.agent_pos(), env.agent_dir());
    let mut came: Vec<Option<(usize, Action)>> = vec![None; env.width() * env.height() * 4];
    let mut queue = VecDeque::from([start]);
    came[key(start.0, start.1)] = Some((usize::MAX, Action::Done));
    let mut goal = None;
    while let Some((pos, dir)) = queue.pop_front() {
        let (dx, dy) = DIRS[dir as usize];
        let front = ((pos.0 as i64 + dx) as usize, (pos.1 as i64 + dy) as usize);
        if front == target {
            goal = Some((pos, dir));
            break;
        }
        let mut next = vec![
            (pos, (dir + 3) % 4, Action::Left),
            (pos, (dir + 1) % 4, Action::Right),
        ];
        if env.cell(front.0 as i64, front.1 as i64).can_overlap() {
            next.push((front, dir, Action::Forward));
        }
        for (p, d, a) in next {
            if came[key(p, d)].is_none() {
                came[key(p, d)] = Some((key(pos, dir), a));
                queue.push_back((p, d));
            }
        }
    }
    let (pos, dir) = goal.expect("target reachable");
    let mut actions = Vec::new();
    let mut at = key(pos, dir);
    while let Some((from, action)) = came[at] {
        if from == usize::MAX {
            break;
        }
        actions.push(action);
        at = from;
    }
    for action in actions.into_iter().rev() {
        assert!(!env.step_minigrid(action, obs).done());
    }
}

/// Turns until the cell in front is empty, then drops.
fn drop_here(env: &mut FamilyEnv, obs: &mut [u8]) {
    for _ in 0..4 {
        let (x, y) = env.agent_pos();
        let (dx, dy) = [(1, 0), (0, 1), (-1, 0), (0, -1)][env.agent_dir() as usize];
        if env.cell(x as i64 + dx, y as i64 + dy).is_empty() {
            env.step_minigrid(Action::Drop, obs);
            assert_eq!(env.carrying(), None);
            return;
        }
        env.step_minigrid(Action::Left, obs);
    }
    panic!("nowhere to drop");
}

fn find(env: &FamilyEnv, object: u8) -> (usize, usize) {
    (0..env.height())
        .flat_map(|y| (0..env.width()).map(move |x| (x, y)))
        .find(|&(x, y)| env.cell(x as i64, y as i64).object == object)
        .expect("object on the map")
}

#[test]
fn obstructed_maze_1dlh_solved_through_a_carried_dropped_and_toggled_box() {
    let mut env = FamilyEnv::new(MiniGridId::ObstructedMaze1Dlh);
    let mut obs = vec![0u8; 147];
    env.reset(Some(0), &mut obs);
    let (bx, by) = find(&env, BOX);
    let key = env
        .contents(bx as i64, by as i64)
        .expect("the box holds the key");
    assert_eq!(key.object, KEY);
    let box_id = env.object_id(bx as i64, by as i64);
    face(&mut env, (bx, by), &mut obs);
    // Picked up, the box keeps its contents; dropped, it is the same box again.
    env.step_minigrid(Action::Pickup, &mut obs);
    assert_eq!(env.carrying(), Some(Cell::box_of(5)));
    assert_eq!(env.carrying_id(), box_id);
    assert_eq!(env.carrying_contents(), Some(key));
    assert_eq!(
        &obs[(3 * 7 + 6) * 3..][..3],
        &[BOX, 5, 0],
        "carried at view cell (3, 6)"
    );
    env.step_minigrid(Action::Drop, &mut obs);
    assert_eq!(env.object_id(bx as i64, by as i64), box_id);
    assert_eq!(env.contents(bx as i64, by as i64), Some(key));
    // Toggled, it becomes the key: another object.
    env.step_minigrid(Action::Toggle, &mut obs);
    assert_eq!(env.cell(bx as i64, by as i64), key);
    let key_id = env.object_id(bx as i64, by as i64);
    assert!(key_id != 0 && key_id != box_id);
    env.step_minigrid(Action::Pickup, &mut obs);
    assert_eq!(env.carrying_id(), key_id);
    let door = find(&env, DOOR);
    face(&mut env, door, &mut obs);
    env.step_minigrid(Action::Toggle, &mut obs);
    assert_eq!(env.cell(door.0 as i64, door.1 as i64).state, OPEN);
    assert_eq!(env.carrying(), Some(key), "the key stays carried");
    // The target cannot be picked up with full hands.
    let target = env.target_pos().unwrap();
    drop_here(&mut env, &mut obs);
    face(&mut env, target, &mut obs);
    let step = env.step_minigrid(Action::Pickup, &mut obs);
    let expected = 1.0 - 0.9 * (f64::from(env.step_count()) / 288.0);
    assert_eq!(
        step,
        Step {
            reward: expected,
            terminated: true,
            truncated: false
        }
    );
    assert_eq!(env.target_pos(), None, "carried");
}

/// UnlockPickup's target box is empty: toggling it deletes it, and the episode can only run
/// out; picking it up instead succeeds.
#[test]
fn unlock_pickup_target_box_toggled_away_or_picked_up() {
    for toggle_it in [true, false] {
        let mut env = FamilyEnv::new(MiniGridId::UnlockPickup);
        let mut obs = vec![0u8; 147];
        env.reset(Some(7), &mut obs);
        let target = env.target_pos().unwrap();
        assert_eq!(env.contents(target.0 as i64, target.1 as i64), None);
        let key = find(&env, KEY);
        face(&mut env, key, &mut obs);
        env.step_minigrid(Action::Pickup, &mut obs);
        let door = find(&env, DOOR);
        face(&mut env, door, &mut obs);
        env.step_minigrid(Action::Toggle, &mut obs);
        drop_here(&mut env, &mut obs);
        face(&mut env, target, &mut obs);
        if toggle_it {
            env.step_minigrid(Action::Toggle, &mut obs);
            assert!(env.cell(target.0 as i64, target.1 as i64).is_empty());
            assert_eq!(env.target_pos(), None);
            let mut last = env.step_minigrid(Action::Pickup, &mut obs);
            while !last.done() {
                last = env.step_minigrid(Action::Pickup, &mut obs);
            }
            assert_eq!(
                last,
                Step {
                    reward: 0.0,
                    terminated: false,
                    truncated: true
                }
            );
            assert_eq!(env.step_count(), 288);
        } else {
            let step = env.step_minigrid(Action::Pickup, &mut obs);
            assert!(step.terminated && step.reward > 0.0);
        }
    }
}

#[test]
fn unlock_succeeds_on_opening_the_door() {
    let mut env = FamilyEnv::new(MiniGridId::Unlock);
    let mut obs = vec![0u8; 147];
    env.reset(Some(3), &mut obs);
    assert_eq!(env.mission().text(), "open the door");
    let door = env.target_pos().unwrap();
    assert_eq!(env.cell(door.0 as i64, door.1 as i64).state, 2);
    face(&mut env, door, &mut obs);
    // Without the key the locked door stays shut.
    assert_eq!(env.step_minigrid(Action::Toggle, &mut obs).reward, 0.0);
    let key = find(&env, KEY);
    face(&mut env, key, &mut obs);
    env.step_minigrid(Action::Pickup, &mut obs);
    face(&mut env, door, &mut obs);
    let step = env.step_minigrid(Action::Toggle, &mut obs);
    assert!(step.terminated && step.reward > 0.9);
}

#[test]
fn the_paper_action_set_maps_to_minigrid_actions() {
    let mut paper = FamilyEnv::with_actions(MiniGridId::BlockedUnlockPickup, ActionSet::Paper);
    let mut full = FamilyEnv::new(MiniGridId::BlockedUnlockPickup);
    assert_eq!(
        paper.spec().action_names,
        ["left", "right", "forward", "pickup", "toggle"]
    );
    let (mut a, mut b) = (vec![0u8; 147], vec![0u8; 147]);
    paper.reset(Some(5), &mut a);
    full.reset(Some(5), &mut b);
    for i in 0..500usize {
        let action = i * 7 % 5;
        let sa = paper.step(action, &mut a);
        let sb = full.step([0, 1, 2, 3, 5][action], &mut b);
        assert_eq!((sa, &a), (sb, &b));
    }
}

#[test]
fn observations_stay_within_the_spec_highs_and_render_shows_balls_and_boxes() {
    let mut env = FamilyEnv::new(MiniGridId::BlockedUnlockPickup);
    let highs = env.spec().highs();
    let mut obs = vec![0u8; 147];
    env.reset(Some(1), &mut obs);
    let text = env.render();
    assert!(text.contains('A') && text.contains('B'), "{text}");
    assert!(
        text.ends_with(&format!("mission: {}\n", env.mission())),
        "{text}"
    );
    for i in 0..3000usize {
        let step = env.step(i * 13 % 7, &mut obs);
        assert!(obs.iter().zip(&highs).all(|(v, h)| v <= h));
        if step.done() {
            env.reset(None, &mut obs);
        }
    }
}

/// With the mission in the observation: the view unchanged, then `[verb, object, colour]` of
/// the mission (the target door's colour for "open the door"), within the spec's highs.
#[test]
fn the_mission_observation_is_the_view_then_the_missions_cell() {
    use srdqn_env::family::{FamilyObservation, MISSION_OPEN, MISSION_PICK_UP};
    for id in MiniGridId::ALL {
        let mut image = FamilyEnv::new(id);
        let mut both = FamilyEnv::new(id).with_observation(FamilyObservation::ImageAndMission);
        assert_eq!(both.spec().obs_shape, vec![50, 3]);
        let highs = both.spec().highs();
        assert_eq!(highs.len(), 150);
        let (mut a, mut b) = (vec![0u8; 147], vec![0u8; 150]);
        for seed in 0..20 {
            image.reset(Some(seed), &mut a);
            both.reset(Some(seed), &mut b);
            for k in 0..30usize {
                assert_eq!(a[..], b[..147], "{id:?} seed {seed}");
                let expected = match both.mission() {
                    Mission::OpenTheDoor => {
                        let (x, y) = both.target_pos().expect("the door stays");
                        [MISSION_OPEN, DOOR, both.cell(x as i64, y as i64).color]
                    }
                    Mission::PickUp { object, color } => [MISSION_PICK_UP, object, color],
                };
                assert_eq!(b[147..], expected, "{id:?} seed {seed}");
                assert!(b.iter().zip(&highs).all(|(v, h)| v <= h));
                let action = (seed as usize * 7 + k * 3) % 7;
                let (s1, s2) = (image.step(action, &mut a), both.step(action, &mut b));
                assert_eq!(s1, s2);
                if s1.done() {
                    break;
                }
            }
        }
    }
}

/// The labels along UnlockPickup's solution: none at the start, `k` with the key, `k`+`o` once
/// the locked door is open, `o` after the key is dropped, `o`+`t` on picking up the box.
#[test]
fn labels_follow_the_key_the_locked_door_and_the_target() {
    use srdqn_env::{Labelled, label_bit};
    let (k, o, t) = (label_bit('k'), label_bit('o'), label_bit('t'));
    let mut env = FamilyEnv::new(MiniGridId::UnlockPickup);
    assert_eq!(
        env.propositions()
            .iter()
            .map(|p| p.letter)
            .collect::<String>(),
        "kot"
    );
    let mut obs = vec![0u8; 147];
    env.reset(Some(7), &mut obs);
    assert_eq!(env.labels(), 0);
    let key = find(&env, KEY);
    face(&mut env, key, &mut obs);
    env.step_minigrid(Action::Pickup, &mut obs);
    assert_eq!(env.labels(), k);
    let door = find(&env, DOOR);
    face(&mut env, door, &mut obs);
    env.step_minigrid(Action::Toggle, &mut obs);
    assert_eq!(env.labels(), k | o);
    drop_here(&mut env, &mut obs);
    assert_eq!(env.labels(), o);
    let target = env.target_pos().unwrap();
    face(&mut env, target, &mut obs);
    assert!(env.step_minigrid(Action::Pickup, &mut obs).terminated);
    assert_eq!(env.labels(), o | t);
}

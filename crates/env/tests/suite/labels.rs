//! Labels for reward machines (`Labelled`): the propositions true after each step along
//! hand-chosen action sequences, on the paper's OfficeWorld map, a hand-made one with shared
//! cells, and hand-made and generated DoorKey layouts.

use srdqn_env::doorkey::Layout;
use srdqn_env::minigrid::{Action, Cell, DOOR, GOAL, KEY, LOCKED, OPEN, RED, VIEW_LEN, WALL};
use srdqn_env::officeworld::{MapSource, OfficeMap, OfficeTask};
use srdqn_env::{
    DoorKey, DoorKeyConfig, Environment, Labelled, OfficeWorld, OfficeWorldConfig, label_bit,
};

/// MiniGrid's blue.
const BLUE: u8 = 2;

/// The letters of a label set, alphabetical.
fn letters(bits: u32) -> String {
    (0..26u8)
        .filter(|i| bits & (1 << i) != 0)
        .map(|i| (b'a' + i) as char)
        .collect()
}

#[test]
fn bit_i_is_letter_a_plus_i() {
    assert_eq!(label_bit('a'), 1);
    assert_eq!(label_bit('g'), 1 << 6);
    assert_eq!(label_bit('n'), 1 << 13);
    assert_eq!(label_bit('z'), 1 << 25);
    assert_eq!(label_bit('A'), 0);
    assert_eq!(letters(label_bit('k') | label_bit('o')), "ko");
}

#[test]
fn propositions_are_listed_alphabetically_with_their_meaning() {
    let office = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let names: String = office.propositions().iter().map(|p| p.letter).collect();
    assert_eq!(names, "abcdefgn");
    let doorkey = DoorKey::new(DoorKeyConfig::default()).unwrap();
    let names: String = doorkey.propositions().iter().map(|p| p.letter).collect();
    assert_eq!(names, "gko");
    assert!(
        doorkey.propositions()[1]
            .meaning
            .contains("key that opens the door")
    );
}

/// OfficeWorld on `map`, reset; then the letters after each action.
fn office_labels(map: MapSource, actions: &[usize]) -> (String, Vec<String>) {
    let mut env = OfficeWorld::new(OfficeWorldConfig {
        task: OfficeTask::DeliverCoffee,
        map,
        ..OfficeWorldConfig::default()
    })
    .unwrap();
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(None, &mut obs);
    let first = letters(env.labels());
    let after = actions
        .iter()
        .map(|&a| {
            env.step(a, &mut obs);
            letters(env.labels())
        })
        .collect();
    (first, after)
}

#[test]
fn officeworld_paper_map_coffee_then_office() {
    // 0 up, 1 right, 2 down, 3 left. From (2,1): A (1,1), up the left side around the
    // decoration at (1,4), through D (1,7), to the coffee (3,6), then the office (4,4).
    let (start, labels) = office_labels(
        MapSource::Paper,
        &[3, 0, 0, 1, 0, 0, 3, 0, 0, 1, 1, 2, 1, 2, 2],
    );
    assert_eq!(start, "");
    assert_eq!(
        labels,
        [
            "a", "", "", "", "", "", "", "", "d", "", "", "f", "", "", "g"
        ]
    );
}

#[test]
fn officeworld_paper_map_coffee_b_and_a_decoration() {
    // To the coffee at (8,2), on to B (10,1), back onto the decoration at (7,1).
    let (_, labels) = office_labels(
        MapSource::Paper,
        &[1, 0, 1, 1, 2, 1, 0, 1, 1, 2, 1, 1, 3, 3, 3],
    );
    assert_eq!(
        labels,
        [
            "", "", "", "", "", "", "", "", "f", "", "", "b", "", "", "n"
        ]
    );
    // The mail at (7,4): up the left side to (3,7), along y = 8 past the decoration at (4,7),
    // down at x = 5, around the decoration at (7,7) and in from (7,6): 20 steps.
    let (_, labels) = office_labels(
        MapSource::Paper,
        &[3, 0, 0, 1, 0, 0, 3, 0, 0, 1, 1, 0, 1, 1, 2, 1, 2, 1, 2, 2],
    );
    assert_eq!(
        labels,
        [
            "a", "", "", "", "", "", "", "", "d", "", "", "", "", "", "", "", "", "", "", "e"
        ]
    );
}

#[test]
fn officeworld_shared_cells_give_several_labels_and_reset_has_labels() {
    // The agent starts on a coffee; the office holds another coffee; the mail lies in room A.
    let mut map = OfficeMap::paper();
    map.agent = (2, 1);
    map.coffees = vec![(2, 1), (3, 1)];
    map.office = (3, 1);
    map.mail = (1, 1);
    let (start, labels) = office_labels(MapSource::Given(map), &[3, 1, 1]);
    assert_eq!(start, "f", "the start cell's labels, valid after reset");
    assert_eq!(labels, ["ae", "f", "fg"]);
}

/// A 7×5 DoorKey: wall column x = 3 with a locked blue door at (3, 2), the goal at (5, 3), a red
/// key at (2, 1) and a blue key at (2, 3); the agent at (2, 2) facing the door.
fn two_key_layout() -> Layout {
    let (w, h) = (7, 5);
    let mut cells = vec![Cell::EMPTY; w * h];
    for y in 0..h {
        for x in 0..w {
            if x == 0 || y == 0 || x == w - 1 || y == h - 1 || x == 3 {
                cells[y * w + x] = Cell::WALL;
            }
        }
    }
    cells[2 * w + 3] = Cell::door(BLUE, LOCKED);
    cells[3 * w + 5] = Cell::GOAL;
    cells[w + 2] = Cell::key(RED);
    cells[3 * w + 2] = Cell::key(BLUE);
    Layout {
        width: w,
        height: h,
        cells,
        agent_pos: (2, 2),
        agent_dir: 0,
        carrying: None,
    }
}

fn doorkey_labels(layout: Layout, actions: &[Action]) -> Vec<String> {
    let mut env = DoorKey::from_layout(DoorKeyConfig::default(), layout).unwrap();
    let mut obs = vec![0u8; VIEW_LEN];
    env.reset(None, &mut obs);
    let mut out = vec![letters(env.labels())];
    for &a in actions {
        env.step_minigrid(a, &mut obs);
        out.push(letters(env.labels()));
    }
    out
}

#[test]
fn doorkey_only_the_matching_key_is_k() {
    use Action::*;
    let labels = doorkey_labels(
        two_key_layout(),
        &[
            Left, Pickup, // the red key: no k
            Right, Toggle, // the red key does not open the blue door
            Left, Drop, // red key back
            Left, Left, Pickup, // the blue key: k
            Left, Toggle, // open: k, o
            Toggle, Toggle, // closed (unlocked) and open again
            Forward, Forward, Right, Forward, Left, Forward, // through the door to the goal
        ],
    );
    assert_eq!(
        labels,
        [
            "", "", "", "", "", "", "", "", "", "k", "k", "ko", "k", "ko", "ko", "ko", "ko", "ko",
            "ko", "gko"
        ]
    );
}

#[test]
fn doorkey_dropping_the_key_after_opening_keeps_o() {
    use Action::*;
    let labels = doorkey_labels(
        two_key_layout(),
        &[Left, Left, Left, Pickup, Left, Toggle, Right, Drop],
    );
    assert_eq!(labels, ["", "", "", "", "k", "k", "ko", "ko", "o"]);
}

#[test]
fn doorkey_without_a_door_has_no_k_or_o() {
    let mut layout = two_key_layout();
    layout.cells[2 * 7 + 3] = Cell::WALL;
    layout.carrying = Some(Cell::key(BLUE));
    assert_eq!(doorkey_labels(layout, &[Action::Toggle]), ["", ""]);
}

#[test]
fn doorkey_generated_multikey_labels_agree_with_the_public_state() {
    // Random play on generated 8x8 layouts with 3 keys: k, o and g as read from the grid.
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys: 3,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    let mut obs = vec![0u8; VIEW_LEN];
    let mut state = 7u64;
    let mut seen = [0usize; 8];
    for episode in 0..200 {
        env.reset(Some(episode), &mut obs);
        for _ in 0..300 {
            let door = (0..8)
                .flat_map(|y| (0..8).map(move |x| (x, y)))
                .map(|(x, y)| env.cell(x, y))
                .find(|c| c.object == DOOR)
                .unwrap();
            let (ax, ay) = env.agent_pos();
            let k = env
                .carrying()
                .is_some_and(|c| c.object == KEY && c.color == door.color);
            let o = door.state == OPEN;
            let g = env.cell(ax as i64, ay as i64).object == GOAL;
            let expected =
                label_bit('k') * k as u32 + label_bit('o') * o as u32 + label_bit('g') * g as u32;
            assert_eq!(env.labels(), expected, "episode {episode}");
            seen[k as usize + 2 * o as usize + 4 * g as usize] += 1;
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Bias towards pickup and toggle so that keys and the door change often.
            let action = [0, 1, 2, 2, 3, 3, 4, 5, 5][(state >> 33) as usize % 9];
            if env.step(action, &mut obs).done() {
                break;
            }
        }
    }
    // The random play reached carrying the matching key, and the open door, many times.
    assert!(seen[1] > 100 && seen[3] > 100, "{seen:?}");
    assert_eq!(env.cell(0, 0).object, WALL);
}

#[test]
fn label_sets_are_every_cells_labels() {
    // The paper's map: one letter per cell, or none.
    let office = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let sets: Vec<String> = office.label_sets().into_iter().map(letters).collect();
    assert_eq!(sets, ["", "a", "b", "c", "d", "e", "f", "g", "n"]);
    // A map with shared cells: coffee in room A, coffee on the office, mail in room B.
    let mut map = OfficeMap::paper();
    map.coffees = vec![(1, 1), (4, 4)];
    map.mail = (10, 1);
    let office = OfficeWorld::new(OfficeWorldConfig {
        map: MapSource::Given(map),
        ..OfficeWorldConfig::default()
    })
    .unwrap();
    let mut sets: Vec<String> = office.label_sets().into_iter().map(letters).collect();
    sets.sort();
    assert_eq!(sets, ["", "af", "be", "c", "d", "fg", "n"]);
    // DoorKey: every subset of its three propositions (the default).
    let doorkey = DoorKey::new(DoorKeyConfig::default()).unwrap();
    let mut sets: Vec<String> = doorkey.label_sets().into_iter().map(letters).collect();
    sets.sort();
    assert_eq!(sets, ["", "g", "gk", "gko", "go", "k", "ko", "o"]);
}

//! `MiniGridFeatures`: the paper's DoorKey advice step for step against `DoorKeyFeatures`, its
//! new facts on hand-made views (balls, boxes, door states, the carried object, the mission,
//! the memory), the shapes `check` accepts, the signature against the facts, and the example
//! policies of `docs/minigrid-facts.md`.

mod support;

use std::cell::Cell as Counter;
use std::collections::HashMap;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use rand::{RngExt, SeedableRng};
use srdqn_advisor::{
    Advisor, DoorKeyFeatures, Facts, FeatureMap, MiniGridFeatures, Mode, Signature, rules,
};
use srdqn_dqn::Guidance;
use srdqn_env::minigrid::{
    Action, BALL, BOX, CLOSED, Cell, DOOR, FLOOR, GOAL, KEY, LAVA, LOCKED, OPEN, VIEW_LEN,
};
use srdqn_env::{
    ActionSet, DoorKey, DoorKeyConfig, EnvSpec, Environment, FrameStack, ObjectMemory,
};
use support::follow;

const RED: u8 = 0;
const GREEN: u8 = 1;
const BLUE: u8 = 2;
const YELLOW: u8 = 4;
const GREY: u8 = 5;

fn paper_rules() -> [(&'static str, &'static str); 2] {
    [
        ("policy.lp", rules::DOORKEY_POLICY),
        ("action_map.lp", rules::DOORKEY_ACTION_MAP),
    ]
}

/// An advisor with the paper's DoorKey rules, as the crate's own tests build them.
fn paper_advisor<F: FeatureMap>(features: F, spec: &EnvSpec) -> Advisor<F> {
    Advisor::new(features, &paper_rules(), spec, 0.8, Mode::Both).unwrap()
}

/// Facts as clingo prints them, in the order written, keeping those whose predicate `keep`
/// accepts.
fn facts_text(
    reasoner: &srdqn_asp::Reasoner,
    facts: &Facts,
    keep: impl Fn(&str) -> bool,
) -> Vec<String> {
    facts
        .iter()
        .filter_map(|(p, args)| {
            let (name, _) = reasoner.signature(p);
            if !keep(name) {
                return None;
            }
            let args: Vec<String> = args
                .iter()
                .map(|&s| reasoner.symbols().display(s).to_string())
                .collect();
            Some(if args.is_empty() {
                name.to_string()
            } else {
                format!("{name}({})", args.join(","))
            })
        })
        .collect()
}

/// The names of the actions suggested last.
fn advice<F: FeatureMap>(adv: &Advisor<F>, spec: &EnvSpec) -> Vec<&'static str> {
    adv.suggested().map(|a| spec.action_names[a]).collect()
}

// ---------------------------------------------------------------------------------------------
// Equivalence with DoorKeyFeatures on DoorKey.

/// What a walk compared: steps, and the states with advice (by suggested action).
#[derive(Debug, Default)]
struct Coverage {
    steps: usize,
    advised: usize,
    by_action: HashMap<&'static str, usize>,
    carrying: usize,
    unlocked: usize,
    /// Memo misses (states reasoned about) of DoorKey's map and of this one.
    misses: (u64, u64),
}

/// Plays `steps` steps of `env`, half of the actions drawn from the advice and half uniformly,
/// asserting at every step that `MiniGridFeatures::new()` and `DoorKeyFeatures` with the
/// paper's rules suggest the same actions (with the memo off, and with it on) and write the
/// same facts for DoorKey's predicates, in the same order.
fn compare_on(env: &mut impl Environment, steps: usize, seed: u64, cov: &mut Coverage) {
    let spec = env.spec().clone();
    let mut dk = paper_advisor(DoorKeyFeatures::new(), &spec);
    let mut mg = paper_advisor(MiniGridFeatures::new(), &spec);
    let mut dk_memo = paper_advisor(DoorKeyFeatures::new(), &spec);
    let mut mg_memo = paper_advisor(MiniGridFeatures::new(), &spec);
    dk.set_memo(false);
    mg.set_memo(false);
    let doorkey_preds: Vec<&str> = DoorKeyFeatures::new()
        .inputs()
        .iter()
        .map(|(n, _)| *n)
        .collect();
    let n = spec.num_actions();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut obs = vec![0u8; spec.obs_len()];
    let mut w = vec![0.0; n];
    env.reset(Some(seed), &mut obs);
    for adv in [&mut dk, &mut dk_memo] {
        adv.on_reset(&obs);
    }
    for adv in [&mut mg, &mut mg_memo] {
        adv.on_reset(&obs);
    }
    for step in 0..steps {
        dk.advise(&obs);
        mg.advise(&obs);
        dk_memo.advise(&obs);
        mg_memo.advise(&obs);
        let want = advice(&dk, &spec);
        assert_eq!(
            advice(&mg, &spec),
            want,
            "{} step {step}: advice",
            spec.name
        );
        assert_eq!(advice(&dk_memo, &spec), want, "{} step {step}", spec.name);
        assert_eq!(advice(&mg_memo, &spec), want, "{} step {step}", spec.name);
        let dk_facts = facts_text(dk.reasoner(), dk.facts(), |_| true);
        let mg_facts = facts_text(mg.reasoner(), mg.facts(), |p| doorkey_preds.contains(&p));
        assert_eq!(mg_facts, dk_facts, "{} step {step}: facts", spec.name);
        cov.steps += 1;
        cov.advised += usize::from(!want.is_empty());
        for a in &want {
            *cov.by_action.entry(a).or_default() += 1;
        }
        cov.carrying += usize::from(dk_facts.iter().any(|f| f.starts_with("carrying(")));
        cov.unlocked += usize::from(dk_facts.iter().any(|f| f == "unlocked"));
        let a = if rng.random::<f64>() < 0.5 && dk.exploration_weights(&mut w) {
            let advised: Vec<usize> = (0..n).filter(|&a| w[a] > 0.5).collect();
            advised[rng.random_range(0..advised.len())]
        } else {
            rng.random_range(0..n)
        };
        if env.step(a, &mut obs).done() {
            env.reset(None, &mut obs);
            for adv in [&mut dk, &mut dk_memo] {
                adv.on_reset(&obs);
            }
            for adv in [&mut mg, &mut mg_memo] {
                adv.on_reset(&obs);
            }
        }
    }
    cov.misses.0 += dk_memo.memo_stats().1;
    cov.misses.1 += mg_memo.memo_stats().1;
}

#[test]
fn doorkey_advice_and_facts_equal_doorkey_features_step_for_step() {
    let mut cov = Coverage::default();
    let mut configs = 0;
    for size in [5, 8, 16] {
        for n_keys in [1, 2, 4] {
            if n_keys > srdqn_env::doorkey::max_keys(size) {
                continue; // 4 keys do not fit DoorKey-5x5 (its left room has 3 cells)
            }
            for actions in [ActionSet::Paper, ActionSet::Minigrid] {
                let mut env = DoorKey::new(DoorKeyConfig {
                    size,
                    n_keys,
                    actions,
                    ..DoorKeyConfig::default()
                })
                .unwrap();
                compare_on(&mut env, 4_000, (size * 10 + n_keys) as u64, &mut cov);
                configs += 1;
            }
        }
    }
    // The comparison had material: 8 worlds (5x5 with 1 and 2 keys, 8x8 and 16x16 with 1, 2
    // and 4) under both action sets, and at a good share of the steps the rules advised
    // something, every action of the DoorKey action map among them, with keys carried and
    // doors open.
    assert_eq!((configs, cov.steps), (16, 64_000));
    assert!(cov.advised > cov.steps / 10, "{cov:?}");
    for a in ["left", "right", "forward", "pickup", "toggle"] {
        assert!(
            cov.by_action.get(a).copied().unwrap_or(0) > 200,
            "{a}: {cov:?}"
        );
    }
    assert!(cov.carrying > 2_000 && cov.unlocked > 2_000, "{cov:?}");
    eprintln!("{cov:?}");
}

#[test]
fn stacked_views_and_object_memory_are_read_as_doorkey_reads_them() {
    let config = DoorKeyConfig {
        n_keys: 2,
        actions: ActionSet::Paper,
        ..DoorKeyConfig::default()
    };
    let doorkey = || DoorKey::new(config.clone()).unwrap();
    let mut cov = Coverage::default();
    compare_on(
        &mut FrameStack::new(doorkey(), 3).unwrap(),
        3_000,
        1,
        &mut cov,
    );
    let stacked = FrameStack::new(doorkey(), 2).unwrap();
    compare_on(
        &mut ObjectMemory::new(stacked, 49).unwrap(),
        3_000,
        2,
        &mut cov,
    );
    assert!(cov.advised > 600, "{cov:?}");
    eprintln!("{cov:?}");
}

// ---------------------------------------------------------------------------------------------
// Hand-made views.

/// A view of empty cells, carrying nothing.
fn empty_view() -> Vec<u8> {
    Cell::EMPTY.encode().repeat(VIEW_LEN / 3)
}

/// Puts `cell` `dx` columns to the agent's right (negative: left) and `dy` rows ahead.
fn put(view: &mut [u8], dx: i32, dy: i32, cell: Cell) {
    let (i, j) = ((3 + dx) as usize, (6 - dy) as usize);
    let at = (i * 7 + j) * 3;
    view[at..at + 3].copy_from_slice(&cell.encode());
}

/// `view` followed by the mission `[verb, object, colour]`.
fn with_mission(view: &[u8], mission: [u8; 3]) -> Vec<u8> {
    let mut obs = view.to_vec();
    obs.extend_from_slice(&mission);
    obs
}

/// A spec of MiniGrid's seven actions and observations of `shape`.
fn spec(shape: &[usize]) -> EnvSpec {
    EnvSpec {
        name: format!("hand-made{shape:?}"),
        obs_shape: shape.to_vec(),
        obs_high: 10,
        obs_highs: Vec::new(),
        action_names: Action::ALL.iter().map(|a| a.name()).collect(),
    }
}

/// An advisor with `sources` (the paper's DoorKey rules when empty), without answer reuse, so
/// that its facts are always those of the state advised last.
fn hand_advisor(
    features: MiniGridFeatures,
    sources: &[(&str, &str)],
    shape: &[usize],
) -> Advisor<MiniGridFeatures> {
    let paper = paper_rules();
    let sources = if sources.is_empty() {
        &paper[..]
    } else {
        sources
    };
    let mut adv = Advisor::new(features, sources, &spec(shape), 0.8, Mode::Both).unwrap();
    adv.set_memo(false);
    adv
}

/// Advises `obs` and returns its facts, sorted.
fn facts_of(adv: &mut Advisor<MiniGridFeatures>, obs: &[u8]) -> Vec<String> {
    adv.advise(obs);
    let mut facts = facts_text(adv.reasoner(), adv.facts(), |_| true);
    facts.sort();
    facts
}

#[test]
fn a_box_and_a_ball_in_view_are_named_by_kind_and_colour() {
    let mut adv = hand_advisor(MiniGridFeatures::new(), &[], &[7, 7, 3]);
    let mut view = empty_view();
    put(&mut view, 0, 1, Cell::new(BALL, BLUE, 0)); // in front
    put(&mut view, -1, 0, Cell::new(BOX, GREY, 0)); // level, to the left
    put(&mut view, 2, 3, Cell::key(BLUE)); // ahead to the right
    put(&mut view, -2, 4, Cell::door(BLUE, CLOSED)); // ahead to the left
    adv.on_reset(&view);
    assert_eq!(
        facts_of(&mut adv, &view),
        [
            "ball(ball_blue)",
            "blocked",
            "box(box_grey)",
            "closed(door_blue)",
            "door(door_blue)",
            "front(ball_blue)",
            "key(key_blue)",
            "notcarrying",
            // Ahead and the way ahead blocked (by the ball): turning is the way to them.
            "on_left(box_grey)",
            "on_left(door_blue)",
            "on_right(key_blue)",
            // Keys with doors only: the blue ball and the blue key share no samecolor.
            "samecolor(door_blue,key_blue)",
            "samecolor(key_blue,door_blue)",
            "seen(ball_blue)",
            "seen(box_grey)",
            "seen(door_blue)",
            "seen(key_blue)",
            "straight(door_blue)",
            "straight(key_blue)",
        ]
    );
}

#[test]
fn two_objects_of_one_kind_and_colour_share_a_name() {
    let mut adv = hand_advisor(MiniGridFeatures::new(), &[], &[7, 7, 3]);
    let mut view = empty_view();
    put(&mut view, 0, 1, Cell::key(RED));
    put(&mut view, 2, 0, Cell::key(RED));
    adv.on_reset(&view);
    assert_eq!(
        facts_of(&mut adv, &view),
        [
            "blocked",
            "front(key_red)",
            "key(key_red)",
            "key(key_red)",
            "notcarrying",
            "on_right(key_red)",
            "seen(key_red)",
        ]
    );
}

#[test]
fn open_closed_and_locked_doors_and_the_memory_of_them() {
    let mut adv = hand_advisor(MiniGridFeatures::new(), &[], &[7, 7, 3]);
    let mut view = empty_view();
    put(&mut view, -2, 2, Cell::door(RED, OPEN));
    put(&mut view, 1, 3, Cell::door(GREEN, CLOSED));
    put(&mut view, 2, 1, Cell::door(YELLOW, LOCKED));
    adv.on_reset(&view);
    assert_eq!(
        facts_of(&mut adv, &view),
        [
            "closed(door_green)",
            "door(door_green)",
            "door(door_red)",
            "door(door_yellow)",
            "front_empty",
            "isopen(door_red)",
            "locked(door_yellow)",
            "notcarrying",
            "seen(door_green)",
            "seen(door_red)",
            "seen(door_yellow)",
            "seen_locked(door_yellow)",
            "straight(door_green)",
            "straight(door_red)",
            "straight(door_yellow)",
            "unlocked",
        ]
    );
    // Turned away (a wall ahead): the doors are out of view, the memory keeps them.
    let mut away = empty_view();
    put(&mut away, 0, 1, Cell::WALL);
    assert_eq!(
        facts_of(&mut adv, &away),
        [
            "blocked",
            "notcarrying",
            "seen(door_green)",
            "seen(door_red)",
            "seen(door_yellow)",
            "seen_locked(door_yellow)",
            "unlocked",
        ]
    );
    adv.on_reset(&away);
    assert_eq!(facts_of(&mut adv, &away), ["blocked", "notcarrying"]);
}

#[test]
fn a_carried_ball_is_carried_and_has_no_place() {
    let mut adv = hand_advisor(MiniGridFeatures::new(), &[], &[7, 7, 3]);
    let mut view = empty_view();
    put(&mut view, 0, 0, Cell::new(BALL, BLUE, 0)); // the agent's cell shows what it carries
    put(&mut view, 0, 2, Cell::door(BLUE, LOCKED));
    adv.on_reset(&view);
    assert_eq!(
        facts_of(&mut adv, &view),
        [
            "ball(ball_blue)",
            "carrying(ball_blue)",
            "door(door_blue)",
            "front_empty",
            "locked(door_blue)",
            // No samecolor: a ball opens no door.
            "seen(ball_blue)",
            "seen(door_blue)",
            "seen_locked(door_blue)",
            "straight(door_blue)",
        ]
    );
    // A carried key of the door's colour: DoorKey's samecolor, as with a key in view.
    put(&mut view, 0, 0, Cell::key(BLUE));
    let facts = facts_of(&mut adv, &view);
    for f in [
        "carrying(key_blue)",
        "key(key_blue)",
        "samecolor(key_blue,door_blue)",
        "samecolor(door_blue,key_blue)",
    ] {
        assert!(facts.contains(&f.to_string()), "{f}: {facts:?}");
    }
    assert_eq!(
        advice(&adv, &spec(&[7, 7, 3])),
        ["forward"],
        "on to the door"
    );
}

#[test]
fn the_mission_names_the_wanted_object_and_its_verb() {
    let mut adv = hand_advisor(MiniGridFeatures::with_mission(), &[], &[150]);
    let mut view = empty_view();
    put(&mut view, 1, 2, Cell::new(BALL, BLUE, 0));
    let obs = with_mission(&view, [MiniGridFeatures::VERB_PICK_UP, BALL, BLUE]);
    adv.on_reset(&obs);
    let facts = facts_of(&mut adv, &obs);
    assert!(
        facts.contains(&"wanted(ball_blue)".to_string()),
        "{facts:?}"
    );
    assert!(facts.contains(&"mission_pickup".to_string()), "{facts:?}");
    assert!(!facts.contains(&"mission_open".to_string()), "{facts:?}");
    // "open the door": the door's colour; the door need not be in view.
    let obs = with_mission(&view, [MiniGridFeatures::VERB_OPEN, DOOR, YELLOW]);
    let facts = facts_of(&mut adv, &obs);
    assert!(
        facts.contains(&"wanted(door_yellow)".to_string()),
        "{facts:?}"
    );
    assert!(facts.contains(&"mission_open".to_string()), "{facts:?}");
    assert!(!facts.iter().any(|f| f.starts_with("door(")), "{facts:?}");
    // A frame stack: the newest frame's mission, at bytes 147..150.
    let mut stack = two_frames(&view);
    let mut stacked = hand_advisor(MiniGridFeatures::with_mission(), &[], &[2, 150]);
    stacked.on_reset(&stack);
    let facts = facts_of(&mut stacked, &stack);
    assert!(facts.contains(&"wanted(box_red)".to_string()), "{facts:?}");
    assert!(
        !facts.contains(&"wanted(ball_green)".to_string()),
        "{facts:?}"
    );
    stack[147] = MiniGridFeatures::VERB_OPEN;
    assert!(facts_of(&mut stacked, &stack).contains(&"mission_open".to_string()));
    // Without a mission there are no mission facts, and a rule that reads one is reported.
    let rules = [("p.lp", "do(pickup) :- wanted(X), front(X).")];
    let mut plain = hand_advisor(MiniGridFeatures::new(), &rules, &[150]);
    let notes: Vec<String> = plain.diagnostics().map(|d| d.to_string()).collect();
    assert!(
        notes.iter().any(|n| n.contains("wanted")),
        "a rule reading wanted without a mission: {notes:?}"
    );
    plain.on_reset(&obs);
    let facts = facts_of(&mut plain, &obs);
    assert!(
        !facts
            .iter()
            .any(|f| f.starts_with("wanted") || f.starts_with("mission"))
    );
}

/// Two frames, newest first: the newest asks for the red box, the older for the green ball.
fn two_frames(view: &[u8]) -> Vec<u8> {
    let mut obs = with_mission(view, [MiniGridFeatures::VERB_PICK_UP, BOX, RED]);
    obs.extend(with_mission(
        view,
        [MiniGridFeatures::VERB_PICK_UP, BALL, GREEN],
    ));
    obs
}

#[test]
fn seen_survives_leaving_the_view_and_is_cleared_by_reset() {
    let mut adv = hand_advisor(MiniGridFeatures::new(), &[], &[7, 7, 3]);
    let mut with_key = empty_view();
    put(&mut with_key, -3, 5, Cell::key(RED));
    put(&mut with_key, 3, 6, Cell::GOAL);
    let empty = empty_view();
    adv.on_reset(&empty);
    assert!(
        !facts_of(&mut adv, &empty)
            .iter()
            .any(|f| f.starts_with("seen"))
    );
    let facts = facts_of(&mut adv, &with_key);
    assert!(facts.contains(&"key(key_red)".to_string()), "{facts:?}");
    let later = facts_of(&mut adv, &empty);
    assert!(!later.contains(&"key(key_red)".to_string()), "out of view");
    assert!(later.contains(&"seen(key_red)".to_string()), "{later:?}");
    assert!(later.contains(&"seen(goal)".to_string()), "{later:?}");
    adv.on_reset(&empty);
    assert!(
        !facts_of(&mut adv, &empty)
            .iter()
            .any(|f| f.starts_with("seen"))
    );
}

#[test]
fn check_accepts_exactly_the_documented_shapes() {
    let accepts = |features: MiniGridFeatures, shape: &[usize]| {
        Advisor::new(features, &paper_rules(), &spec(shape), 0.8, Mode::Both).is_ok()
    };
    let views: &[&[usize]] = &[&[7, 7, 3], &[4, 7, 7, 3], &[49, 3], &[55, 3], &[104, 3]];
    let missions: &[&[usize]] = &[
        &[150],
        &[3, 150],
        &[50, 3],
        &[2, 50, 3],
        &[56, 3],
        &[106, 3],
    ];
    let neither: &[&[usize]] = &[&[147], &[13, 13, 3], &[48, 3], &[0, 150], &[151], &[2, 147]];
    for s in views {
        assert!(accepts(MiniGridFeatures::new(), s), "new {s:?}");
        assert!(
            !accepts(MiniGridFeatures::with_mission(), s),
            "mission {s:?}"
        );
        assert!(!MiniGridFeatures::mission_in(&spec(s)));
    }
    for s in missions {
        assert!(accepts(MiniGridFeatures::new(), s), "new {s:?}");
        assert!(
            accepts(MiniGridFeatures::with_mission(), s),
            "mission {s:?}"
        );
        assert!(MiniGridFeatures::mission_in(&spec(s)));
    }
    for s in neither {
        assert!(!accepts(MiniGridFeatures::new(), s), "new {s:?}");
        assert!(
            !accepts(MiniGridFeatures::with_mission(), s),
            "mission {s:?}"
        );
    }
    // The error says what is read.
    let err = Advisor::new(
        MiniGridFeatures::with_mission(),
        &paper_rules(),
        &spec(&[7, 7, 3]),
        0.8,
        Mode::Both,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(err.contains("[150], [50, 3]"), "{err}");
}

// ---------------------------------------------------------------------------------------------
// The signature.

/// Contents of the cells that vary in the property test: empty, a wall, and objects of two
/// colours (so that names repeat), every door state.
const SLOT_CELLS: [Cell; 12] = [
    Cell::EMPTY,
    Cell::EMPTY,
    Cell::WALL,
    Cell::new(KEY, RED, 0),
    Cell::new(KEY, GREEN, 0),
    Cell::new(DOOR, RED, LOCKED),
    Cell::new(DOOR, RED, OPEN),
    Cell::new(DOOR, GREEN, CLOSED),
    Cell::new(BALL, RED, 0),
    Cell::new(BOX, GREEN, 0),
    Cell::new(GOAL, GREEN, 0),
    Cell::new(BOX, RED, 0),
];
/// Contents of the other cells: none is named, but they change `blocked` ahead.
const FILLER: [Cell; 5] = [
    Cell::new(0, 0, 0),
    Cell::EMPTY,
    Cell::WALL,
    Cell::new(FLOOR, BLUE, 0),
    Cell::new(LAVA, RED, 0),
];
const CARRIED: [Cell; 4] = [
    Cell::EMPTY,
    Cell::new(KEY, RED, 0),
    Cell::new(BALL, GREEN, 0),
    Cell::new(BOX, RED, 0),
];
const MISSIONS: [[u8; 3]; 3] = [[0, BALL, RED], [1, DOOR, RED], [0, BOX, GREEN]];

/// The view cell index `i·7 + j` of the `n`-th cell that is not the agent's (0..48).
fn non_agent_cell(n: usize) -> usize {
    if n < 27 { n } else { n + 1 }
}

/// One state of the property test: an earlier view (memory) and the current one.
#[derive(Clone, Debug)]
struct State {
    slots: Vec<u8>,
    filler: Vec<u8>,
    carried: u8,
    history: u8,
    mission: u8,
}

fn state() -> impl Strategy<Value = State> {
    (
        proptest::collection::vec(0u8..SLOT_CELLS.len() as u8, 5),
        proptest::collection::vec(0u8..FILLER.len() as u8, 49),
        0u8..CARRIED.len() as u8,
        0u8..3,
        0u8..MISSIONS.len() as u8,
    )
        .prop_map(|(slots, filler, carried, history, mission)| State {
            slots,
            filler,
            carried,
            history,
            mission,
        })
}

/// A change of one part of a state; often it changes nothing the facts show (a filler cell, a
/// slot to an equivalent content), often it does.
#[derive(Clone, Debug)]
enum Change {
    Filler(Vec<u8>),
    Slot(usize, u8),
    Carried(u8),
    History(u8),
    Mission(u8),
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        proptest::collection::vec(0u8..FILLER.len() as u8, 49).prop_map(Change::Filler),
        (0usize..5, 0u8..SLOT_CELLS.len() as u8).prop_map(|(i, v)| Change::Slot(i, v)),
        (0u8..CARRIED.len() as u8).prop_map(Change::Carried),
        (0u8..3).prop_map(Change::History),
        (0u8..MISSIONS.len() as u8).prop_map(Change::Mission),
    ]
}

impl State {
    fn changed(&self, change: &Change) -> State {
        let mut s = self.clone();
        match change {
            Change::Filler(f) => s.filler = f.clone(),
            Change::Slot(i, v) => s.slots[*i] = *v,
            Change::Carried(c) => s.carried = *c,
            Change::History(h) => s.history = *h,
            Change::Mission(m) => s.mission = *m,
        }
        s
    }
}

/// The observations of `state` with its slots at view cells `at`: (earlier, current).
fn observations(state: &State, at: &[usize]) -> (Vec<u8>, Vec<u8>) {
    let mission = MISSIONS[state.mission as usize];
    let mut view = Vec::with_capacity(VIEW_LEN);
    for f in &state.filler {
        view.extend_from_slice(&FILLER[*f as usize].encode());
    }
    for (&k, &s) in at.iter().zip(&state.slots) {
        view[3 * k..3 * k + 3].copy_from_slice(&SLOT_CELLS[s as usize].encode());
    }
    view[3 * 27..3 * 27 + 3].copy_from_slice(&CARRIED[state.carried as usize].encode());
    let mut earlier = empty_view();
    match state.history {
        1 => {
            put(&mut earlier, -1, 2, Cell::key(GREEN));
            put(&mut earlier, 2, 2, Cell::door(RED, LOCKED));
        }
        2 => {
            put(&mut earlier, 0, 3, Cell::door(GREEN, OPEN));
            put(&mut earlier, 0, 0, Cell::new(BALL, RED, 0));
        }
        _ => {}
    }
    (
        with_mission(&earlier, mission),
        with_mission(&view, mission),
    )
}

/// Facts in the order written, as (predicate, arguments) words.
fn fact_words(facts: &Facts) -> Vec<(u32, Vec<u32>)> {
    facts
        .iter()
        .map(|(p, a)| (p.0, a.iter().map(|s| s.0).collect()))
        .collect()
}

#[test]
fn signatures_are_equal_exactly_when_the_facts_are() {
    // Per case: five view cells that vary (anywhere but the agent's, the cell ahead among
    // them), two random states, and twenty changes of one of them; every pair of the twenty
    // has equal signatures exactly when it has equal facts (in the order written, memory of an
    // earlier view and mission included).
    let base = hand_advisor(MiniGridFeatures::with_mission(), &[], &[150]);
    let features = base.features().clone();
    let (equal, different) = (Counter::new(0usize), Counter::new(0usize));
    let config = Config {
        cases: 300,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let batch = (
        proptest::collection::vec(0usize..48, 5),
        proptest::collection::vec(state(), 2),
        proptest::collection::vec((0usize..2, change()), 20),
    );
    runner
        .run(&batch, |(at, bases, changes)| {
            let at: Vec<usize> = at.into_iter().map(non_agent_cell).collect();
            let mut keys = Vec::new();
            for (b, c) in &changes {
                let (earlier, now) = observations(&bases[*b].changed(c), &at);
                let (mut sig, mut facts) = (Signature::default(), Facts::default());
                let mut signer = features.clone();
                signer.reset();
                prop_assert!(signer.signature(&earlier, &mut sig));
                sig.clear();
                prop_assert!(signer.signature(&now, &mut sig));
                prop_assert!(sig.words().len() <= signer.max_signature_words());
                // The same view again: the memory is as one call left it.
                let mut again = Signature::default();
                signer.signature(&now, &mut again);
                prop_assert_eq!(again.words(), sig.words());
                let mut writer = features.clone();
                writer.reset();
                writer.write(&earlier, &mut facts);
                facts.clear();
                writer.write(&now, &mut facts);
                let written = fact_words(&facts);
                // Signature then write on each view, and each view written twice, give the
                // facts of one write: the memory's update is idempotent.
                let mut both = features.clone();
                both.reset();
                for obs in [&earlier, &now] {
                    both.signature(obs, &mut Signature::default());
                    facts.clear();
                    both.write(obs, &mut facts);
                    facts.clear();
                    both.write(obs, &mut facts);
                }
                prop_assert_eq!(&fact_words(&facts), &written);
                keys.push((sig.words().to_vec(), written));
            }
            for (i, a) in keys.iter().enumerate() {
                for b in &keys[i + 1..] {
                    prop_assert_eq!(a.0 == b.0, a.1 == b.1, "signatures {:?} {:?}", a.0, b.0);
                    let c = if a.0 == b.0 { &equal } else { &different };
                    c.set(c.get() + 1);
                }
            }
            Ok(())
        })
        .unwrap();
    // Both sides of the equivalence were exercised: pairs of distinct views with one signature
    // (and the same facts), and pairs with different ones.
    let (equal, different) = (equal.get(), different.get());
    eprintln!("{equal} pairs equal, {different} different");
    assert!(
        equal > 1_000 && different > 10_000,
        "{equal} equal, {different} different"
    );
}

// ---------------------------------------------------------------------------------------------
// The example policies of docs/minigrid-facts.md.

/// The ```prolog block of docs/minigrid-facts.md whose first line starts with `title`.
fn doc_policy(title: &str) -> &'static str {
    include_str!("../../../docs/minigrid-facts.md")
        .split("```prolog\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .find(|block| block.starts_with(title))
        .unwrap_or_else(|| panic!("no ```prolog block starting with {title:?}"))
}

/// The shipped family policies are the page's examples, verbatim.
#[test]
fn the_shipped_family_policies_are_the_docs_examples() {
    assert_eq!(rules::MINIGRID_UNLOCK, doc_policy("% Unlock"));
    assert_eq!(rules::MINIGRID_KEYCORRIDOR, doc_policy("% KeyCorridor"));
}

#[test]
fn doc_policies_advise_on_hand_made_views() {
    let shape = [150];
    let names = |adv: &Advisor<MiniGridFeatures>| advice(adv, &spec(&shape));
    let build = |title| {
        let sources = [
            ("policy.lp", doc_policy(title)),
            ("action_map.lp", rules::DOORKEY_ACTION_MAP),
        ];
        let adv = hand_advisor(MiniGridFeatures::with_mission(), &sources, &shape);
        let notes: Vec<String> = adv.diagnostics().map(|d| d.to_string()).collect();
        assert!(notes.is_empty(), "{title}: {notes:?}");
        adv
    };
    let at = |cells: &[(i32, i32, Cell)], mission: [u8; 3]| {
        let mut view = empty_view();
        for &(dx, dy, c) in cells {
            put(&mut view, dx, dy, c);
        }
        with_mission(&view, mission)
    };
    let advise = |adv: &mut Advisor<MiniGridFeatures>, obs: &[u8], reset: bool| {
        if reset {
            adv.on_reset(obs);
        }
        adv.advise(obs);
    };

    let mut unlock = build("% Unlock");
    let open_red = [MiniGridFeatures::VERB_OPEN, DOOR, RED];
    advise(&mut unlock, &at(&[(0, 1, Cell::key(RED))], open_red), true);
    assert_eq!(names(&unlock), ["pickup"], "the wanted door's key in front");
    advise(&mut unlock, &at(&[(-1, 0, Cell::key(RED))], open_red), true);
    assert_eq!(names(&unlock), ["left"], "the key to the left");
    advise(
        &mut unlock,
        &at(&[(0, 1, Cell::key(GREEN))], open_red),
        true,
    );
    assert!(names(&unlock).is_empty(), "a key of another colour");
    let carrying = (0, 0, Cell::key(RED));
    let door = Cell::door(RED, LOCKED);
    advise(&mut unlock, &at(&[carrying, (0, 1, door)], open_red), true);
    assert_eq!(
        names(&unlock),
        ["toggle"],
        "the door in front, its key in hand"
    );
    advise(&mut unlock, &at(&[carrying, (0, 3, door)], open_red), true);
    assert_eq!(names(&unlock), ["forward"], "on to the door");

    let mut corridor = build("% KeyCorridor");
    let blue_ball = [MiniGridFeatures::VERB_PICK_UP, BALL, BLUE];
    let ball = Cell::new(BALL, BLUE, 0);
    advise(&mut corridor, &at(&[(0, 1, ball)], blue_ball), true);
    assert_eq!(names(&corridor), ["pickup"], "the wanted ball in front");
    let key = (0, 0, Cell::key(YELLOW));
    advise(&mut corridor, &at(&[key, (1, 2, ball)], blue_ball), true);
    assert_eq!(
        names(&corridor),
        ["drop"],
        "the ball in view, a key in hand"
    );
    let yellow_door = Cell::door(YELLOW, LOCKED);
    advise(
        &mut corridor,
        &at(&[key, (0, 1, yellow_door)], blue_ball),
        true,
    );
    assert_eq!(
        names(&corridor),
        ["toggle"],
        "the locked door, its key in hand"
    );
    // The key of a door seen locked earlier: the door first, then (turned away) the key.
    let key_right = at(&[(2, 0, Cell::key(YELLOW))], blue_ball);
    advise(&mut corridor, &key_right, true);
    assert!(names(&corridor).is_empty(), "no locked door seen yet");
    advise(&mut corridor, &at(&[(-1, 3, yellow_door)], blue_ball), true);
    advise(&mut corridor, &key_right, false);
    assert_eq!(
        names(&corridor),
        ["right"],
        "the key of the door seen locked"
    );
    let beside_ball = at(&[(2, 0, Cell::key(YELLOW)), (-1, 0, ball)], blue_ball);
    advise(&mut corridor, &beside_ball, false);
    assert_eq!(
        names(&corridor),
        ["left"],
        "the ball, not the key, once the ball is seen"
    );
}

/// On the family's own observations with the mission (`FamilyObservation::ImageAndMission`),
/// `with_mission` accepts the spec and `wanted(X)` names the mission's target, for every id,
/// step after step; the verb follows the mission.
#[test]
fn the_family_mission_observation_gives_the_wanted_target() {
    use srdqn_env::family::{FamilyEnv, FamilyObservation, MiniGridId, Mission};
    let colours = ["red", "green", "blue", "purple", "yellow", "grey"];
    for id in MiniGridId::ALL {
        let mut env = FamilyEnv::new(id).with_observation(FamilyObservation::ImageAndMission);
        assert!(MiniGridFeatures::mission_in(env.spec()), "{id:?}");
        let mut adv = Advisor::new(
            MiniGridFeatures::with_mission(),
            &paper_rules(),
            env.spec(),
            0.8,
            Mode::Both,
        )
        .unwrap();
        adv.set_memo(false);
        let mut obs = vec![0u8; env.spec().obs_len()];
        for seed in 0..5 {
            env.reset(Some(seed), &mut obs);
            adv.on_reset(&obs);
            let (wanted, verb) = match env.mission() {
                Mission::OpenTheDoor => {
                    let (x, y) = env.target_pos().unwrap();
                    let c = env.cell(x as i64, y as i64).color as usize;
                    (format!("wanted(door_{})", colours[c]), "mission_open")
                }
                Mission::PickUp { object, color } => {
                    let kind = if object == BOX { "box" } else { "ball" };
                    (
                        format!("wanted({kind}_{})", colours[color as usize]),
                        "mission_pickup",
                    )
                }
            };
            for k in 0..20usize {
                let facts = facts_of(&mut adv, &obs);
                assert!(facts.contains(&wanted), "{id:?} seed {seed}: {facts:?}");
                assert!(
                    facts.contains(&verb.to_string()),
                    "{id:?} seed {seed}: {facts:?}"
                );
                if env.step(k * 5 % 7, &mut obs).done() {
                    break;
                }
            }
        }
    }
}

/// The shipped family policies, followed alone (a random suggested action, else a random
/// action), against a random agent, on 100 layouts of each id (seeded throughout): the wins,
/// as docs/minigrid-facts.md reports them. Where a policy does not help yet (KeyCorridorS3R1,
/// whose key must be dropped before the corridor of doors, and S5R3), this says so.
#[test]
fn the_shipped_family_policies_followed_alone_against_random_actions() {
    use srdqn_env::family::{FamilyEnv, FamilyObservation, MiniGridId};
    let policy = |id: MiniGridId| match id {
        MiniGridId::Unlock => rules::MINIGRID_UNLOCK,
        MiniGridId::KeyCorridorS3R1
        | MiniGridId::KeyCorridorS3R2
        | MiniGridId::KeyCorridorS3R3
        | MiniGridId::KeyCorridorS4R3
        | MiniGridId::KeyCorridorS5R3
        | MiniGridId::KeyCorridorS6R3 => rules::MINIGRID_KEYCORRIDOR,
        _ => rules::MINIGRID_PICKUP,
    };
    let mut table = Vec::new();
    for id in MiniGridId::ALL {
        let mut env = FamilyEnv::new(id).with_observation(FamilyObservation::ImageAndMission);
        let sources = [
            ("policy.lp", policy(id)),
            ("action_map.lp", rules::DOORKEY_ACTION_MAP),
        ];
        let mut advised = Advisor::new(
            MiniGridFeatures::with_mission(),
            &sources,
            env.spec(),
            0.8,
            Mode::Both,
        )
        .unwrap();
        let notes: Vec<String> = advised.diagnostics().map(|d| d.to_string()).collect();
        assert!(notes.is_empty(), "{id:?}: {notes:?}");
        // No rule derives anything: the same agent with no advice, i.e. random actions.
        let none = [
            ("policy.lp", "nothing :- goal(nothing_at_all)."),
            ("action_map.lp", rules::DOORKEY_ACTION_MAP),
        ];
        let mut random = Advisor::new(
            MiniGridFeatures::with_mission(),
            &none,
            env.spec(),
            0.8,
            Mode::Both,
        )
        .unwrap();
        let with = follow(&mut env, &mut advised, 100, 1);
        let without = follow(&mut env, &mut random, 100, 1);
        table.push((id.name(), with, without));
    }
    let measured = [
        ("MiniGrid-Unlock-v0", 100, 3),
        ("MiniGrid-UnlockPickup-v0", 33, 0),
        ("MiniGrid-BlockedUnlockPickup-v0", 4, 1),
        ("MiniGrid-KeyCorridorS3R1-v0", 0, 3),
        ("MiniGrid-KeyCorridorS3R2-v0", 38, 2),
        ("MiniGrid-KeyCorridorS3R3-v0", 28, 0),
        ("MiniGrid-KeyCorridorS4R3-v0", 17, 0),
        ("MiniGrid-KeyCorridorS5R3-v0", 0, 0),
        ("MiniGrid-KeyCorridorS6R3-v0", 4, 0),
        ("MiniGrid-ObstructedMaze-1Dl-v0", 32, 0),
        ("MiniGrid-ObstructedMaze-1Dlh-v0", 35, 0),
        ("MiniGrid-ObstructedMaze-1Dlhb-v0", 3, 0),
    ];
    assert_eq!(table, measured, "wins of 100 (with the policy, without)");
}

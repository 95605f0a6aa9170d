//! The advisor: DoorKey and OfficeWorld feature maps on hand-built states, suggestions,
//! Eq. 3's rescaling, and agents that follow only the advice.

mod support;

use rand::{RngExt, SeedableRng};
use srdqn_advisor::{
    Advisor, DoorKeyFeatures, Facts, FeatureMap, Mode, OfficeFeatures, Rescale, Signature, rules,
};
use srdqn_dqn::Guidance;
use srdqn_env::doorkey::Layout;
use srdqn_env::minigrid::{Cell, LOCKED, OPEN, YELLOW};
use srdqn_env::{
    ActionSet, DoorKey, DoorKeyConfig, Environment, OfficeTask, OfficeWorld, OfficeWorldConfig,
};
use support::follow;

const RED: u8 = 0;

fn doorkey_advisor(env: &DoorKey, rho: f64, mode: Mode) -> Advisor<DoorKeyFeatures> {
    let rules = [
        ("policy.lp", rules::DOORKEY_POLICY),
        ("action_map.lp", rules::DOORKEY_ACTION_MAP),
    ];
    Advisor::new(DoorKeyFeatures::new(), &rules, env.spec(), rho, mode).unwrap()
}

fn paper() -> DoorKeyConfig {
    DoorKeyConfig {
        actions: ActionSet::Paper,
        ..DoorKeyConfig::default()
    }
}

/// An 8x8 world: wall at x = 4, door at (4, 3), goal (6, 6); extra cells as given.
fn layout(
    agent: (usize, usize),
    dir: u8,
    door: Cell,
    extra: &[((usize, usize), Cell)],
    carrying: Option<Cell>,
) -> Layout {
    let w = 8;
    let mut cells = vec![Cell::EMPTY; w * w];
    for y in 0..w {
        for x in 0..w {
            if x == 0 || y == 0 || x == w - 1 || y == w - 1 || x == 4 {
                cells[y * w + x] = Cell::WALL;
            }
        }
    }
    cells[3 * w + 4] = door;
    cells[6 * w + 6] = Cell::GOAL;
    for &((x, y), c) in extra {
        cells[y * w + x] = c;
    }
    Layout {
        width: w,
        height: w,
        cells,
        agent_pos: agent,
        agent_dir: dir,
        carrying,
    }
}

/// The world of `layout` and an advisor (ρ = 0.8, both mechanisms) that has advised its
/// first state.
fn advised(layout: Layout) -> (DoorKey, Advisor<DoorKeyFeatures>) {
    let mut env = DoorKey::from_layout(paper(), layout).unwrap();
    let mut adv = doorkey_advisor(&env, 0.8, Mode::Both);
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(None, &mut obs);
    adv.on_reset(&obs);
    adv.advise(&obs);
    (env, adv)
}

/// The names of the actions the advisor suggests in `layout`.
fn advice(layout: Layout) -> Vec<&'static str> {
    let (env, adv) = advised(layout);
    adv.suggested()
        .map(|a| env.spec().action_names[a])
        .collect()
}

#[test]
fn matching_key_in_front_is_picked_up() {
    // Agent at (2, 4) facing up (dir 3); yellow key at (2, 3); the yellow door at (4, 3) is
    // in view (ahead-right).
    let l = layout(
        (2, 4),
        3,
        Cell::door(YELLOW, LOCKED),
        &[((2, 3), Cell::key(YELLOW))],
        None,
    );
    assert_eq!(advice(l), ["pickup"]);
}

/// The facts the advisor wrote for its last state, as clingo would print them, sorted.
fn facts_text<F: FeatureMap>(adv: &Advisor<F>) -> Vec<String> {
    let r = adv.reasoner();
    let mut out: Vec<String> = adv
        .facts()
        .iter()
        .map(|(p, args)| {
            let (name, _) = r.signature(p);
            let args: Vec<String> = args
                .iter()
                .map(|&s| r.symbols().display(s).to_string())
                .collect();
            if args.is_empty() {
                name.to_string()
            } else {
                format!("{name}({})", args.join(","))
            }
        })
        .collect();
    out.sort();
    out
}

#[test]
fn facts_of_a_hand_built_view() {
    // As in `matching_key_in_front_is_picked_up`: the key in front, the locked door ahead to
    // the right, the goal beyond the wall out of view.
    let l = layout(
        (2, 4),
        3,
        Cell::door(YELLOW, LOCKED),
        &[((2, 3), Cell::key(YELLOW))],
        None,
    );
    let (_, adv) = advised(l);
    assert_eq!(
        facts_text(&adv),
        [
            "blocked",
            "door(door_yellow)",
            "front(key_yellow)",
            "key(key_yellow)",
            "locked(door_yellow)",
            "notcarrying",
            // Ahead to the right with the cell ahead blocked: turning is the way to it.
            "on_right(door_yellow)",
            "samecolor(door_yellow,key_yellow)",
            "samecolor(key_yellow,door_yellow)",
            "straight(door_yellow)",
        ]
    );
    assert_eq!(adv.facts().len(), 10);
}

#[test]
fn key_of_the_wrong_colour_is_never_suggested() {
    let l = layout(
        (2, 4),
        3,
        Cell::door(YELLOW, LOCKED),
        &[((2, 3), Cell::key(RED))],
        None,
    );
    assert!(!advice(l).contains(&"pickup"), "red key, yellow door");
    // With both keys in view, the advice leads to the yellow one only: the red one is in
    // front, the yellow one to the left (level with the agent).
    let l = layout(
        (2, 4),
        3,
        Cell::door(YELLOW, LOCKED),
        &[((2, 3), Cell::key(RED)), ((1, 4), Cell::key(YELLOW))],
        None,
    );
    assert_eq!(advice(l), ["left"]);
}

#[test]
fn carrying_the_matching_key_leads_to_the_door() {
    let key = Some(Cell::key(YELLOW));
    // Facing the door from (3, 3): toggle.
    let l = layout((3, 3), 0, Cell::door(YELLOW, LOCKED), &[], key);
    assert_eq!(advice(l), ["toggle"]);
    // Door two cells ahead: forward.
    let l = layout((2, 3), 0, Cell::door(YELLOW, LOCKED), &[], key);
    assert_eq!(advice(l), ["forward"]);
    // Door level with the agent on its right (agent faces up at (3, 3)): turn right.
    let l = layout((3, 3), 3, Cell::door(YELLOW, LOCKED), &[], key);
    assert_eq!(advice(l), ["right"]);
    // The wrong key carried: nothing to open.
    let l = layout(
        (3, 3),
        0,
        Cell::door(YELLOW, LOCKED),
        &[],
        Some(Cell::key(RED)),
    );
    assert!(advice(l).is_empty());
}

#[test]
fn open_door_unlocks_and_leads_to_the_goal() {
    // Facing the open door from (3, 3): it has been seen open, the way ahead is free.
    let l = layout(
        (3, 3),
        0,
        Cell::door(YELLOW, OPEN),
        &[],
        Some(Cell::key(YELLOW)),
    );
    let through = advice(l);
    assert_eq!(
        through,
        ["forward"],
        "the goal shows through the open door, ahead-right"
    );
    // Goal in front: forward enters it.
    let l = layout((6, 5), 1, Cell::door(YELLOW, OPEN), &[], None);
    let mut env = DoorKey::from_layout(paper(), l).unwrap();
    let mut adv = doorkey_advisor(&env, 0.8, Mode::Both);
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(None, &mut obs);
    adv.on_reset(&obs);
    adv.advise(&obs);
    // The door is behind the agent: `unlocked` needs the door seen open in this episode.
    assert_eq!(adv.suggested().count(), 0);
    env.step(0, &mut obs); // turn left: faces +x, the door is out of view still
    env.step(0, &mut obs); // faces up: the open door at (4, 3) is in view
    adv.advise(&obs);
    env.step(1, &mut obs);
    env.step(1, &mut obs); // faces the goal again
    adv.advise(&obs);
    let names: Vec<_> = adv
        .suggested()
        .map(|a| env.spec().action_names[a])
        .collect();
    assert_eq!(names, ["forward"], "episode memory: unlocked");
    adv.on_reset(&obs);
    adv.advise(&obs);
    assert_eq!(adv.suggested().count(), 0, "memory cleared at reset");
}

#[test]
fn exploration_weights_and_rescaling_follow_eq3() {
    let l = layout(
        (2, 4),
        3,
        Cell::door(YELLOW, LOCKED),
        &[((2, 3), Cell::key(YELLOW))],
        None,
    );
    let mut env = DoorKey::from_layout(paper(), l).unwrap();
    let mut adv = doorkey_advisor(&env, 0.8, Mode::Both);
    let mut obs = vec![0u8; 147];
    env.reset(None, &mut obs);
    adv.on_reset(&obs);
    adv.advise(&obs); // A_π = {pickup} (id 3)
    let mut w = [0.0; 5];
    assert!(adv.exploration_weights(&mut w));
    for (a, want) in w.iter().zip([0.2, 0.2, 0.2, 0.8, 0.2]) {
        assert!((a - want).abs() < 1e-12, "{w:?}");
    }
    let mut q = [1.0f32, 2.0, 3.0, 2.5, -1.0];
    adv.rescale_q(0.5, &mut q);
    let expect = [1.1, 2.2, 3.3, 2.5 * 1.4, -1.1]; // Q·(1 + 0.5·w)
    for (a, b) in q.iter().zip(expect) {
        assert!((*a as f64 - b).abs() < 1e-6, "{q:?}");
    }
    assert_eq!(
        q.iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0,
        3,
        "boosted pickup wins"
    );
    // Mode switches.
    let mut only_explore = doorkey_advisor(&env, 0.8, Mode::Exploration);
    only_explore.advise(&obs);
    let mut q2 = [1.0f32; 5];
    only_explore.rescale_q(0.5, &mut q2);
    assert_eq!(q2, [1.0; 5]);
    let mut only_exploit = doorkey_advisor(&env, 0.8, Mode::Exploitation);
    only_exploit.advise(&obs);
    assert!(!only_exploit.exploration_weights(&mut w));
    assert!(!doorkey_advisor(&env, 0.8, Mode::None).active());
    // ρ out of range.
    let rules = [
        ("p.lp", rules::DOORKEY_POLICY),
        ("a.lp", rules::DOORKEY_ACTION_MAP),
    ];
    for rho in [1.0, -0.1] {
        assert!(Advisor::new(DoorKeyFeatures::new(), &rules, env.spec(), rho, Mode::Both).is_err());
    }
}

#[test]
fn shifted_rescaling_lifts_the_advice_also_where_q_is_negative() {
    // A_π = {pickup} (id 3), as above; an untrained network's Q, all negative.
    let l = layout(
        (2, 4),
        3,
        Cell::door(YELLOW, LOCKED),
        &[((2, 3), Cell::key(YELLOW))],
        None,
    );
    let mut env = DoorKey::from_layout(paper(), l).unwrap();
    let mut obs = vec![0u8; 147];
    env.reset(None, &mut obs);
    let q0 = [-0.5f32, -0.6, -0.4, -0.45, -0.7];
    let gap = |q: &[f32; 5]| q[3] - q[2]; // pickup against the best other action (forward)
    let rescaled = |rescale: Rescale, q: [f32; 5]| {
        let mut adv = doorkey_advisor(&env, 0.8, Mode::Both);
        adv.set_rescale(rescale);
        adv.on_reset(&obs);
        adv.advise(&obs);
        let mut q = q;
        adv.rescale_q(1.0, &mut q);
        q
    };
    // The paper's Q·(1 + ε·w) pushes the advised action further down...
    let paper_q = rescaled(Rescale::Paper, q0);
    assert!(gap(&paper_q) < gap(&q0), "{paper_q:?}");
    // ...the shifted one lifts it: m + (Q − m)(1 + ε·w), m = min Q = −0.7.
    let shifted = rescaled(Rescale::Shifted, q0);
    let expect = [-0.46, -0.58, -0.34, -0.7 + 0.25 * 1.8, -0.7];
    for (a, b) in shifted.iter().zip(expect) {
        assert!((a - b).abs() < 1e-6, "{shifted:?}");
    }
    assert!(gap(&shifted) > gap(&q0), "{shifted:?}");
    // Shift-invariant: Q + c rescales to the same values + c.
    let moved = rescaled(Rescale::Shifted, q0.map(|v| v + 10.0));
    for (a, b) in moved.iter().zip(shifted) {
        assert!((a - (b + 10.0)).abs() < 1e-4, "{moved:?}");
    }
}

#[test]
fn advisor_alone_solves_166_of_200_doorkey_8x8_layouts() {
    let mut env = DoorKey::new(DoorKeyConfig { size: 8, ..paper() }).unwrap();
    let mut adv = doorkey_advisor(&env, 0.8, Mode::Both);
    // Seeded throughout (MiniGrid's layouts, the agent's draws): the README's 83.0% is
    // exactly this.
    let wins = follow(&mut env, &mut adv, 200, 1);
    assert_eq!(
        wins, 166,
        "advisor-only wins on DoorKey-8x8 (1 key), of 200"
    );
}

#[test]
fn advisor_alone_solves_every_deliver_coffee_episode() {
    let mut env = OfficeWorld::new(OfficeWorldConfig {
        task: OfficeTask::DeliverCoffee,
        ..OfficeWorldConfig::default()
    })
    .unwrap();
    let rules = [
        ("p.lp", rules::OFFICE_DELIVER_COFFEE),
        ("a.lp", rules::OFFICE_ACTION_MAP),
    ];
    let mut adv = Advisor::new(
        OfficeFeatures::new(env.map()),
        &rules,
        env.spec(),
        0.8,
        Mode::Both,
    )
    .unwrap();
    // Seeded throughout: the README's 100%.
    let wins = follow(&mut env, &mut adv, 200, 1);
    assert_eq!(
        wins, 200,
        "advisor-only wins on OfficeWorld DeliverCoffee, of 200"
    );
}

/// Walks `steps` steps, following the advice with probability `follow` (else uniform),
/// asserting that the advisor with the memo suggests what the one without it does; returns
/// the memo's (hits, misses).
fn assert_memo_matches_fresh<E: Environment, F: FeatureMap>(
    env: &mut E,
    mut fresh: Advisor<F>,
    mut memo: Advisor<F>,
    steps: usize,
    follow: f64,
) -> (u64, u64) {
    fresh.set_memo(false);
    let n = env.spec().num_actions();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(9);
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut w = vec![0.0; n];
    env.reset(Some(3), &mut obs);
    fresh.on_reset(&obs);
    memo.on_reset(&obs);
    for _ in 0..steps {
        fresh.advise(&obs);
        memo.advise(&obs);
        assert_eq!(
            fresh.suggested().collect::<Vec<_>>(),
            memo.suggested().collect::<Vec<_>>()
        );
        let a = if rng.random::<f64>() < follow && fresh.exploration_weights(&mut w) {
            (0..n).find(|&a| w[a] > 0.5).unwrap()
        } else {
            rng.random_range(0..n)
        };
        if env.step(a, &mut obs).done() {
            env.reset(None, &mut obs);
            fresh.on_reset(&obs);
            memo.on_reset(&obs);
        }
    }
    memo.memo_stats()
}

#[test]
fn memoised_answers_equal_fresh_ones() {
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys: 2,
        ..paper()
    })
    .unwrap();
    let fresh = doorkey_advisor(&env, 0.8, Mode::Both);
    let memo = doorkey_advisor(&env, 0.8, Mode::Both);
    // Follow the advice half the time, so doors get opened and memory matters.
    let (hits, misses) = assert_memo_matches_fresh(&mut env, fresh, memo, 20_000, 0.5);
    assert!(hits > misses, "hits {hits}, misses {misses}");
}

#[test]
fn doorkey_signature_determines_the_facts() {
    // The memo keys DoorKey answers by the signature: two states with one signature must have
    // the same facts. Checked along a walk that follows the advice half the time.
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 8,
        n_keys: 2,
        ..paper()
    })
    .unwrap();
    let mut adv = doorkey_advisor(&env, 0.8, Mode::Both);
    let (mut signer, mut writer) = (adv.features().clone(), adv.features().clone());
    let (mut sig, mut facts) = (Signature::default(), Facts::default());
    let mut seen: std::collections::HashMap<Vec<u32>, Vec<(u32, Vec<u32>)>> = Default::default();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(4);
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut w = vec![0.0; 5];
    env.reset(Some(8), &mut obs);
    for f in [&mut signer, &mut writer] {
        f.reset();
    }
    adv.on_reset(&obs);
    for _ in 0..30_000 {
        sig.clear();
        assert!(signer.signature(&obs, &mut sig));
        facts.clear();
        writer.write(&obs, &mut facts);
        let mut list: Vec<(u32, Vec<u32>)> = facts
            .iter()
            .map(|(p, a)| (p.0, a.iter().map(|s| s.0).collect()))
            .collect();
        list.sort();
        let earlier = seen
            .entry(sig.words().to_vec())
            .or_insert_with(|| list.clone());
        assert_eq!(*earlier, list, "signature {:?}", sig.words());
        adv.advise(&obs);
        let a = if rng.random::<f64>() < 0.5 && adv.exploration_weights(&mut w) {
            (0..5).find(|&a| w[a] > 0.5).unwrap()
        } else {
            rng.random_range(0..5)
        };
        if env.step(a, &mut obs).done() {
            env.reset(None, &mut obs);
            signer.reset();
            writer.reset();
            adv.on_reset(&obs);
        }
    }
    // The check had material: 30 000 steps over 1296 distinct signatures, so 28 704 steps
    // compared their facts with those of an earlier state of the same signature. The walk is seeded (layouts,
    // the agent's draws), so the count is exact; it changes only if the signature, the feature
    // map or the rules change, and then a look at the new count says whether the check still
    // compares many repeats.
    assert_eq!(seen.len(), 1296, "distinct signatures in 30 000 steps");
}

#[test]
fn officeworld_memoised_answers_equal_fresh_ones() {
    // Patrol: rooms get visited, so the flags (part of the signature) change within episodes.
    let mut env = OfficeWorld::new(OfficeWorldConfig {
        task: OfficeTask::PatrolAB,
        ..OfficeWorldConfig::default()
    })
    .unwrap();
    let rules = [
        ("p.lp", rules::OFFICE_VISIT_AB),
        ("a.lp", rules::OFFICE_ACTION_MAP),
    ];
    let build = |env: &OfficeWorld| {
        let features = OfficeFeatures::new(env.map());
        Advisor::new(features, &rules, env.spec(), 0.8, Mode::Both).unwrap()
    };
    let (fresh, memo) = (build(&env), build(&env));
    let (hits, misses) = assert_memo_matches_fresh(&mut env, fresh, memo, 20_000, 0.7);
    assert!(hits > 10 * misses, "hits {hits}, misses {misses}");
}

#[test]
fn rules_that_cannot_act_are_reported() {
    let env = DoorKey::new(paper()).unwrap();
    let notes = |sources: &[(&str, &str)]| -> Vec<String> {
        Advisor::new(DoorKeyFeatures::new(), sources, env.spec(), 0.8, Mode::Both)
            .unwrap()
            .diagnostics()
            .map(|d| d.to_string())
            .collect()
    };
    let shipped = [
        ("policy.lp", rules::DOORKEY_POLICY),
        ("action_map.lp", rules::DOORKEY_ACTION_MAP),
    ];
    assert_eq!(notes(&shipped), Vec::<String>::new());
    let typo = rules::DOORKEY_POLICY.replace("notcarrying.", "notcarying.");
    let map = format!(
        "do(jump) :- goto(X), goal(X).\n{}",
        rules::DOORKEY_ACTION_MAP
    );
    let found = notes(&[("policy.lp", &typo), ("action_map.lp", &map)]);
    assert!(
        found
            .iter()
            .any(|n| n.contains("atom does not occur in any rule head: notcarying")),
        "{found:?}"
    );
    assert!(
        found.contains(
            &"action_map.lp:1:1: info: do(jump) names no action of DoorKey-8x8 \
                         (left, right, forward, pickup, toggle): it is never suggested"
                .to_string()
        ),
        "{found:?}"
    );
    assert_eq!(found.len(), 2, "{found:?}");
    let none = notes(&[
        ("policy.lp", rules::DOORKEY_POLICY),
        ("map.lp", "go :- goal(goal)."),
    ]);
    assert_eq!(
        none,
        ["map.lp:1:1: info: no rule derives do/1: the advisor never suggests an action"]
    );
}

/// The paper's OfficeWorld rules (`rules/officeworld/paper/`) or the shipped ones, for `task`.
fn office_rules(task: OfficeTask, paper: bool) -> [(&'static str, &'static str); 2] {
    use rules::paper as p;
    match (task, paper) {
        (OfficeTask::PatrolAB, true) => {
            [("p.lp", p::OFFICE_VISIT_AB), ("a.lp", p::OFFICE_ACTION_MAP)]
        }
        (OfficeTask::PatrolAB, false) => [
            ("p.lp", rules::OFFICE_VISIT_AB),
            ("a.lp", rules::OFFICE_ACTION_MAP),
        ],
        (_, true) => [
            ("p.lp", p::OFFICE_DELIVER_COFFEE),
            ("a.lp", p::OFFICE_ACTION_MAP),
        ],
        (_, false) => [
            ("p.lp", rules::OFFICE_DELIVER_COFFEE),
            ("a.lp", rules::OFFICE_ACTION_MAP),
        ],
    }
}

fn office_env(task: OfficeTask) -> OfficeWorld {
    OfficeWorld::new(OfficeWorldConfig {
        task,
        ..OfficeWorldConfig::default()
    })
    .unwrap()
}

fn office_advisor(env: &OfficeWorld, paper: bool) -> Advisor<OfficeFeatures> {
    let rules = office_rules(env.task(), paper);
    let adv = Advisor::new(
        OfficeFeatures::new(env.map()),
        &rules,
        env.spec(),
        0.8,
        Mode::Both,
    )
    .unwrap();
    assert_eq!(
        adv.diagnostics().count(),
        0,
        "the rules read only what the map writes"
    );
    adv
}

/// A hand-built OfficeWorld observation: the agent at `pos`, the six flags (has coffee, has
/// mail, visited A, B, C, D) as the bits of `flags`.
fn office_obs(pos: (usize, usize), flags: u8) -> Vec<u8> {
    use srdqn_env::officeworld::{CELLS, index};
    let mut obs = vec![0u8; CELLS + 6];
    obs[index(pos)] = 1;
    for k in 0..6 {
        obs[CELLS + k] = (flags >> k) & 1;
    }
    obs
}

/// A_π of a hand-built state, as move names.
fn office_advice(adv: &mut Advisor<OfficeFeatures>, obs: &[u8]) -> Vec<&'static str> {
    adv.on_reset(obs);
    adv.advise(obs);
    adv.suggested()
        .map(|a| srdqn_env::officeworld::ACTION_NAMES[a])
        .collect()
}

#[test]
fn officeworld_facts_name_no_visited_room_and_decorations_per_move() {
    let env = office_env(OfficeTask::PatrolAB);
    let mut adv = office_advisor(&env, true);
    adv.set_memo(false);
    // At (3,1), west of the decoration (4,1), nothing visited yet.
    office_advice(&mut adv, &office_obs((3, 1), 0));
    let facts = facts_text(&adv);
    assert!(facts.contains(&"visited(none)".to_string()), "{facts:?}");
    assert!(
        facts.contains(&"decoration(right)".to_string()),
        "{facts:?}"
    );
    // hittingDecoration is per move: never a fact of the state.
    assert!(!facts.iter().any(|f| f == "hittingDecoration"), "{facts:?}");
    assert!(adv.features().per_action_holds(1), "right enters (4,1)");
    for a in [0, 2, 3] {
        assert!(!adv.features().per_action_holds(a), "move {a}");
    }
    // Room A visited: visited(a), no visited(none).
    office_advice(&mut adv, &office_obs((3, 1), 0b100));
    let facts = facts_text(&adv);
    assert!(facts.contains(&"visited(a)".to_string()), "{facts:?}");
    assert!(!facts.contains(&"visited(none)".to_string()), "{facts:?}");
}

#[test]
fn paper_deliver_coffee_rules_agree_with_the_shipped_ones_in_every_state() {
    // The paper's `not hittingDecoration`, per candidate move, refuses exactly the moves the
    // shipped action map's `not decoration(D)` refuses; the paths are decoration-avoiding
    // anyway. So A_π is the same in every state: every cell, with and without coffee, with
    // any room flags.
    let env = office_env(OfficeTask::DeliverCoffee);
    let (mut paper, mut shipped) = (office_advisor(&env, true), office_advisor(&env, false));
    let mut next_to_decoration = 0;
    for at in 0..srdqn_env::officeworld::CELLS {
        let pos = (
            at % srdqn_env::officeworld::WIDTH,
            at / srdqn_env::officeworld::WIDTH,
        );
        for flags in [0b00_0000, 0b00_0001, 0b01_0100, 0b11_1101] {
            let obs = office_obs(pos, flags);
            let p = office_advice(&mut paper, &obs);
            assert_eq!(
                p,
                office_advice(&mut shipped, &obs),
                "{pos:?} flags {flags:b}"
            );
            next_to_decoration += (0..4).any(|a| paper.features().per_action_holds(a)) as u32;
        }
    }
    // Next to a decoration the other moves are still advised: a single `hittingDecoration`
    // for the state ("some move hits one") would silence the advice there.
    assert_eq!(
        next_to_decoration,
        4 * 24,
        "cells beside one of the 6 decorations, 4 flag sets"
    );
    let mut adv = office_advisor(&env, true);
    assert_eq!(
        office_advice(&mut adv, &office_obs((3, 1), 0)),
        ["up", "down"]
    );
}

#[test]
fn paper_visit_ab_rules_differ_from_the_shipped_ones_only_after_another_room() {
    // Shipped: goto(a) :- not visited(a).  goto(b) :- visited(a), not visited(b).
    // Paper:   goto(a) :- visited(none).   goto(b) :- visited(a).
    // They differ where a room other than A is flagged before A (the paper then advises
    // nothing) and where A and B are both flagged (the paper still leads to B; the episode
    // has ended by then). Everywhere else A_π is the same.
    let env = office_env(OfficeTask::PatrolAB);
    let (mut paper, mut shipped) = (office_advisor(&env, true), office_advisor(&env, false));
    let (mut differ, mut other_room_first) = (0, 0);
    for at in 0..srdqn_env::officeworld::CELLS {
        let pos = (
            at % srdqn_env::officeworld::WIDTH,
            at / srdqn_env::officeworld::WIDTH,
        );
        for rooms in 0u8..16 {
            let obs = office_obs(pos, rooms << 2);
            let (p, s) = (
                office_advice(&mut paper, &obs),
                office_advice(&mut shipped, &obs),
            );
            let (a, b) = (rooms & 1 != 0, rooms & 2 != 0);
            let may_differ = (!a && rooms != 0) || (a && b);
            if p != s {
                assert!(
                    may_differ,
                    "{pos:?} rooms {rooms:04b}: paper {p:?}, shipped {s:?}"
                );
                differ += 1;
                if !a {
                    assert!(p.is_empty() && !s.is_empty(), "{pos:?} {rooms:04b}");
                    other_room_first += 1;
                }
            } else if may_differ {
                // Only where the target is reached already (A_π empty both ways).
                assert!(p.is_empty(), "{pos:?} rooms {rooms:04b}: {p:?}");
            }
        }
    }
    // 7 flag sets without A but with another room, times the 107 cells off room A; 4 flag
    // sets with A and B, times the 107 cells off room B.
    assert_eq!((differ, other_room_first), (11 * 107, 7 * 107));
}

/// `follow` with the shipped or the paper's rules on `task`, 200 episodes, seed 1.
fn office_wins(task: OfficeTask, paper: bool) -> u64 {
    let mut env = office_env(task);
    let mut adv = office_advisor(&env, paper);
    follow(&mut env, &mut adv, 200, 1)
}

#[test]
fn advisor_alone_with_the_papers_rules_solves_every_deliver_coffee_episode() {
    // Seeded throughout, as `advisor_alone_solves_every_deliver_coffee_episode`.
    assert_eq!(office_wins(OfficeTask::DeliverCoffee, true), 200);
}

#[test]
fn advisor_alone_on_patrol_ab_with_either_rule_set() {
    let (shipped, paper) = (
        office_wins(OfficeTask::PatrolAB, false),
        office_wins(OfficeTask::PatrolAB, true),
    );
    assert_eq!(
        (shipped, paper),
        (200, 200),
        "advisor-only wins on PatrolAB, of 200"
    );
}

#[test]
fn officeworld_signature_determines_the_facts_and_the_per_move_atoms() {
    // As `doorkey_signature_determines_the_facts`, for OfficeWorld with the paper's rules:
    // the facts (now with visited(none)) and hittingDecoration for each move must be the
    // same for every state of one signature.
    let mut distinct = Vec::new();
    for task in [OfficeTask::PatrolAB, OfficeTask::DeliverCoffee] {
        let mut env = office_env(task);
        let mut adv = office_advisor(&env, true);
        let (mut signer, mut writer) = (adv.features().clone(), adv.features().clone());
        let (mut sig, mut facts) = (Signature::default(), Facts::default());
        let mut seen: std::collections::HashMap<Vec<u32>, Vec<(u32, Vec<u32>)>> =
            Default::default();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        let mut obs = vec![0u8; env.spec().obs_len()];
        let mut w = vec![0.0; 4];
        env.reset(Some(0), &mut obs);
        adv.on_reset(&obs);
        for _ in 0..20_000 {
            sig.clear();
            assert!(signer.signature(&obs, &mut sig));
            facts.clear();
            writer.write(&obs, &mut facts);
            let mut list: Vec<(u32, Vec<u32>)> = facts
                .iter()
                .map(|(p, a)| (p.0, a.iter().map(|s| s.0).collect()))
                .collect();
            list.sort();
            list.extend((0..4).map(|a| (u32::MAX, vec![writer.per_action_holds(a) as u32])));
            let earlier = seen
                .entry(sig.words().to_vec())
                .or_insert_with(|| list.clone());
            assert_eq!(*earlier, list, "{task:?} signature {:?}", sig.words());
            adv.advise(&obs);
            let a = if rng.random::<f64>() < 0.3 && adv.exploration_weights(&mut w) {
                (0..4).find(|&a| w[a] > 0.5).unwrap()
            } else {
                rng.random_range(0..4)
            };
            if env.step(a, &mut obs).done() {
                env.reset(None, &mut obs);
                adv.on_reset(&obs);
            }
        }
        distinct.push(seen.len());
    }
    // Seeded walks, so the counts are exact: 20 000 steps each over this many signatures,
    // the rest compared with an earlier state of the same signature.
    assert_eq!(
        distinct,
        [78, 408],
        "distinct signatures (PatrolAB, DeliverCoffee)"
    );
}

#[test]
fn officeworld_paper_rules_memoised_answers_equal_fresh_ones() {
    for task in [OfficeTask::PatrolAB, OfficeTask::DeliverCoffee] {
        let mut env = office_env(task);
        let (fresh, memo) = (office_advisor(&env, true), office_advisor(&env, true));
        let (hits, misses) = assert_memo_matches_fresh(&mut env, fresh, memo, 20_000, 0.7);
        assert!(hits > 10 * misses, "{task:?}: hits {hits}, misses {misses}");
    }
}

#[test]
fn a_stack_of_views_or_views_with_memory_is_advised_by_its_newest_view() {
    use srdqn_env::{FrameStack, ObjectMemory};
    let config = DoorKeyConfig {
        n_keys: 2,
        ..paper()
    };
    let doorkey = || DoorKey::new(config.clone()).unwrap();
    advised_by_the_newest_view(FrameStack::new(doorkey(), 3).unwrap(), &config);
    let stacked = FrameStack::new(doorkey(), 2).unwrap();
    advised_by_the_newest_view(ObjectMemory::new(stacked, 49).unwrap(), &config);
}

/// Played side by side, the advisor of `wrapped` (DoorKey with `config` inside) suggests at
/// every step what the advisor of the view alone does.
fn advised_by_the_newest_view(mut wrapped: impl Environment, config: &DoorKeyConfig) {
    let mut alone = DoorKey::new(config.clone()).unwrap();
    let mut a = doorkey_advisor(&alone, 0.8, Mode::Both);
    let rules = [
        ("policy.lp", rules::DOORKEY_POLICY),
        ("action_map.lp", rules::DOORKEY_ACTION_MAP),
    ];
    let mut b = Advisor::new(
        DoorKeyFeatures::new(),
        &rules,
        wrapped.spec(),
        0.8,
        Mode::Both,
    )
    .unwrap();
    let mut view = vec![0u8; alone.spec().obs_len()];
    let mut obs = vec![0u8; wrapped.spec().obs_len()];
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(4);
    let mut advised = 0;
    for episode in 0..20 {
        alone.reset(Some(episode), &mut view);
        wrapped.reset(Some(episode), &mut obs);
        a.on_reset(&view);
        b.on_reset(&obs);
        for _ in 0..100 {
            a.advise(&view);
            b.advise(&obs);
            let (sa, sb): (Vec<usize>, Vec<usize>) =
                (a.suggested().collect(), b.suggested().collect());
            assert_eq!(sa, sb, "{}", wrapped.spec().name);
            advised += usize::from(!sa.is_empty());
            let action = rng.random_range(0..alone.spec().num_actions());
            let done = alone.step(action, &mut view).done();
            wrapped.step(action, &mut obs);
            if done {
                break;
            }
        }
    }
    assert!(advised > 50, "only {advised} states had advice");
}

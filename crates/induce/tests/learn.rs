//! The learner recovers policies whose examples it is given: a do/1 policy on hand-made
//! states, and the paper's DoorKey policy (through DoorKey's action map) from the actions it
//! entails on random DoorKey-vocabulary states, judged on held-out states.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_induce::metrics::suggestions;
use srdqn_induce::trace::{Step, examples};
use srdqn_induce::{Bias, evaluate, learn};

const POLICY: &str = include_str!("../../../rules/doorkey/policy.lp");
const ACTION_MAP: &str = include_str!("../../../rules/doorkey/action_map.lp");
const ACTIONS: [&str; 5] = ["left", "right", "forward", "pickup", "toggle"];

fn names() -> Vec<String> {
    ACTIONS.iter().map(|s| s.to_string()).collect()
}

/// A random state in DoorKey's vocabulary: a key and a door of two colours, where each is
/// relative to the agent, what it carries, and whether the door is locked.
fn random_state(rng: &mut Pcg64Mcg) -> Vec<String> {
    let colours = ["red", "blue"];
    let key = colours[rng.random_range(0..2)];
    let door = colours[rng.random_range(0..2)];
    let mut facts = vec![format!("door(door_{door})")];
    let carrying = rng.random_range(0..3) == 0;
    if carrying {
        facts.push(format!("carrying(key_{key})"));
        facts.push(format!("key(key_{key})"));
    } else {
        facts.push("notcarrying".into());
        if rng.random_range(0..4) > 0 {
            facts.push(format!("key(key_{key})"));
            let place = ["front", "on_left", "on_right", "straight"][rng.random_range(0..4)];
            facts.push(format!("{place}(key_{key})"));
        }
    }
    if key == door && facts.iter().any(|f| f.starts_with("key(")) {
        facts.push(format!("samecolor(key_{key},door_{door})"));
        facts.push(format!("samecolor(door_{door},key_{key})"));
    }
    if rng.random_range(0..3) > 0 {
        facts.push(format!("locked(door_{door})"));
    } else {
        facts.push("unlocked".into());
        facts.push("goal(goal)".into());
        let place = ["front", "on_left", "on_right", "straight"][rng.random_range(0..4)];
        facts.push(format!("{place}(goal)"));
    }
    let place = ["front", "on_left", "on_right", "straight"][rng.random_range(0..4)];
    facts.push(format!("{place}(door_{door})"));
    if rng.random_range(0..2) == 0 {
        facts.push("blocked".into());
    }
    facts
}

/// Steps whose action is one the paper's policy entails in the state (states where it
/// entails none are left out), each episode one step of return 1.
fn steps_of_the_paper_policy(n: usize, seed: u64) -> Vec<Step> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut out = Vec::new();
    let actions = names();
    let mut episode = 0;
    while out.len() < n {
        let facts = random_state(&mut rng);
        let one = examples(
            &[Step {
                episode: 0,
                step: 0,
                facts: facts.clone(),
                action: "left".into(),
                reward: 0.0,
                ret: 1.0,
                file: 0,
            }],
            &actions,
            true,
        )
        .unwrap();
        let bits = suggestions(
            &[("policy.lp", POLICY), ("action_map.lp", ACTION_MAP)],
            &one,
        )
        .unwrap()[0];
        if bits == 0 {
            continue;
        }
        let suggested: Vec<usize> = (0..5).filter(|a| bits & (1 << a) != 0).collect();
        let a = suggested[rng.random_range(0..suggested.len())];
        out.push(Step {
            episode,
            step: 0,
            facts,
            action: ACTIONS[a].into(),
            reward: 1.0,
            ret: 1.0,
            file: 0,
        });
        episode += 1;
    }
    out
}

#[test]
fn do_rules_are_found_on_hand_made_states() {
    let bias = Bias::parse(
        r#"
heads = ["do(action)"]
body = ["key(obj)", "front(obj)", "on_left(obj)", "on_right(obj)"]
[constants]
action = ["left", "right", "forward", "pickup", "toggle"]
"#,
        "bias.toml",
    )
    .unwrap();
    let mut steps = Vec::new();
    for (i, (place, action)) in [
        ("front", "pickup"),
        ("on_left", "left"),
        ("on_right", "right"),
    ]
    .iter()
    .cycle()
    .take(60)
    .enumerate()
    {
        let k = format!("key_{}", ["red", "blue", "grey"][i % 3]);
        steps.push(Step {
            episode: i as u64,
            step: 0,
            facts: vec![format!("key({k})"), format!("{place}({k})")],
            action: action.to_string(),
            reward: 1.0,
            ret: 1.0,
            file: 0,
        });
    }
    let ex = examples(&steps, &names(), false).unwrap();
    let learned = learn(&ex, &bias, None).unwrap();
    let text = learned.text("test");
    let scores = evaluate(&[("learned.lp", &text)], &ex).unwrap();
    for s in scores.iter().filter(|s| s.taken > 0) {
        assert_eq!(s.precision(), Some(1.0), "{text}");
        assert_eq!(s.recall(), Some(1.0), "{text}");
    }
    assert_eq!(learned.rules.len(), 3, "{text}");
}

#[test]
fn the_paper_policy_is_recovered_from_its_own_actions_on_held_out_states() {
    let bias = Bias::parse(
        r#"
heads = ["pickup(obj)", "open(obj)", "goto(obj)"]
action_map = "action_map.lp"
body = ["key(obj)", "door(obj)", "goal(obj)", "locked(obj)", "samecolor(obj,obj)",
        "carrying(obj)", "notcarrying", "unlocked"]
"#,
        "bias.toml",
    )
    .unwrap();
    let train = steps_of_the_paper_policy(2000, 1);
    let held_out = steps_of_the_paper_policy(1000, 2);
    let ex = examples(&train, &names(), true).unwrap();
    let learned = learn(&ex, &bias, Some(("action_map.lp", ACTION_MAP))).unwrap();
    let text = learned.text("test");
    let test = examples(&held_out, &names(), true).unwrap();
    let ours = suggestions(
        &[("learned.lp", &text), ("action_map.lp", ACTION_MAP)],
        &test,
    )
    .unwrap();
    let paper = suggestions(
        &[("policy.lp", POLICY), ("action_map.lp", ACTION_MAP)],
        &test,
    )
    .unwrap();
    let same = ours.iter().zip(&paper).filter(|(a, b)| a == b).count();
    // Shown with --nocapture: what was learned, beside the paper's rules.
    eprintln!(
        "{same} of {} held-out states advised alike; learned:\n{text}",
        test.states.len()
    );
    assert!(
        same as f64 >= 0.95 * test.states.len() as f64,
        "{same} of {} held-out states advised alike:\n{text}",
        test.states.len()
    );
}

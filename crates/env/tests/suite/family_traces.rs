//! Differential test, step for step: the 144 episodes recorded from the real MiniGrid 3.2.0
//! (`tests/data/family_traces.jsonl.gz`, 12 seeds of each of the 12 family ids; format in
//! `tests/data/minigrid_traces_README.md`) replay through `FamilyEnv` built by
//! `reset(Some(seed))` alone: the initial grid, box contents, target, pose, mission and image,
//! then every step's image, heading, position, carried object, reward and flags.

use std::io::{BufRead, BufReader};

use serde::Deserialize;
use srdqn_env::Environment;
use srdqn_env::family::{FamilyEnv, MiniGridId};
use srdqn_env::minigrid::{Action, BOX};

#[derive(Deserialize)]
struct Trace {
    env: String,
    seed: u64,
    mission: String,
    width: usize,
    height: usize,
    max_steps: u32,
    grid: Vec<[u8; 3]>,
    contains: Vec<[i64; 4]>,
    target: Option<[usize; 2]>,
    agent_pos: [usize; 2],
    agent_dir: u8,
    carrying: Option<Vec<u8>>,
    image: Vec<u8>,
    actions: Vec<u8>,
    steps: Vec<TraceStep>,
}

#[derive(Deserialize)]
struct TraceStep {
    image: Vec<u8>,
    dir: u8,
    pos: [usize; 2],
    carrying: Option<Vec<u8>>,
    reward: f64,
    terminated: bool,
    truncated: bool,
}

fn traces() -> Vec<Trace> {
    let file = std::fs::File::open(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/family_traces.jsonl.gz"
    ))
    .expect("family_traces.jsonl.gz is in tests/data");
    BufReader::new(flate2::read::GzDecoder::new(file))
        .lines()
        .map(|l| serde_json::from_str(&l.expect("gzip reads")).expect("trace line parses"))
        .collect()
}

/// The carried object as the traces write it: `[object, colour]` (a third number would be a
/// state, which keys, balls and boxes do not have).
fn carried(env: &FamilyEnv) -> Option<Vec<u8>> {
    env.carrying().map(|c| vec![c.object, c.color])
}

fn trimmed(c: &Option<Vec<u8>>) -> Option<Vec<u8>> {
    c.as_ref().map(|v| v[..2].to_vec())
}

/// Builds the env of `t` with `seed` and an action offset (0 = the recorded actions), checks
/// the initial world, replays; `Err` names the first difference, `Ok` counts the steps.
fn replay(t: &Trace, seed: u64, action_shift: u8) -> Result<usize, String> {
    let id = MiniGridId::from_name(&t.env).map_err(|e| e.to_string())?;
    let what = format!("{} seed {}", t.env, t.seed);
    let mut env = FamilyEnv::new(id);
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(seed), &mut obs);
    let check = |ok: bool, field: &str| {
        if ok {
            Ok(())
        } else {
            Err(format!("{what}: {field} differs"))
        }
    };
    check(
        (env.width(), env.height(), env.max_steps()) == (t.width, t.height, t.max_steps),
        "size or max_steps",
    )?;
    assert_eq!(t.grid.len(), t.width * t.height, "{what}: grid length");
    for (index, codes) in t.grid.iter().enumerate() {
        let (x, y) = ((index % t.width) as i64, (index / t.width) as i64);
        check(
            env.cell(x, y).encode() == *codes,
            &format!("cell ({x},{y})"),
        )?;
        let listed = t.contains.iter().find(|c| (c[0], c[1]) == (x, y));
        let expected = listed.map(|c| [c[2] as u8, c[3] as u8, 0]);
        check(
            env.contents(x, y).map(|c| c.encode()) == expected,
            &format!("contents of ({x},{y})"),
        )?;
        if listed.is_some() {
            assert_eq!(codes[0], BOX, "{what}: contents listed for a box");
        }
    }
    check(env.target_pos().map(|(x, y)| [x, y]) == t.target, "target")?;
    check(
        (env.agent_pos(), env.agent_dir()) == ((t.agent_pos[0], t.agent_pos[1]), t.agent_dir),
        "agent pose",
    )?;
    check(env.mission().text() == t.mission, "mission")?;
    check(carried(&env) == trimmed(&t.carrying), "carrying")?;
    check(obs == t.image, "initial image")?;
    assert_eq!(
        t.actions.len(),
        t.steps.len(),
        "{what}: one step per action"
    );
    for (k, (&a, s)) in t.actions.iter().zip(&t.steps).enumerate() {
        let action = Action::from_id((a + action_shift) % 7).expect("action id");
        let step = env.step_minigrid(action, &mut obs);
        let at = |field: &str| format!("step {} (action {a}): {field}", k + 1);
        check(obs == s.image, &at("image"))?;
        check(env.agent_dir() == s.dir, &at("dir"))?;
        check(env.agent_pos() == (s.pos[0], s.pos[1]), &at("pos"))?;
        check(carried(&env) == trimmed(&s.carrying), &at("carrying"))?;
        check((step.reward - s.reward).abs() < 1e-9, &at("reward"))?;
        check(step.terminated == s.terminated, &at("terminated"))?;
        check(step.truncated == s.truncated, &at("truncated"))?;
    }
    Ok(t.steps.len())
}

#[test]
fn all_144_minigrid_family_episodes_replay_identically_from_their_seed() {
    let traces = traces();
    assert_eq!(traces.len(), 144);
    let mut steps = 0;
    for t in &traces {
        steps += replay(t, t.seed, 0).unwrap_or_else(|e| panic!("{e}"));
    }
    assert_eq!(steps, 24_446, "every recorded step replayed");
    for id in MiniGridId::ALL {
        let n = traces.iter().filter(|t| t.env == id.name()).count();
        assert_eq!(n, 12, "{id}: 12 episodes");
    }
}

/// The replay compares for real: another seed's layout, or other actions, are caught.
#[test]
fn the_replay_catches_a_wrong_layout_or_wrong_dynamics() {
    let traces = traces();
    let wrong_seed = traces
        .iter()
        .filter(|t| replay(t, t.seed + 1000, 0).is_err())
        .count();
    // KeyCorridorS3R1 has few layouts: another seed may give the same world, never for all.
    assert!(wrong_seed >= 140, "only {wrong_seed} of 144 caught");
    let wrong_actions = traces
        .iter()
        .filter(|t| !t.steps.is_empty() && replay(t, t.seed, 1).is_err())
        .count();
    assert!(wrong_actions >= 140, "only {wrong_actions} of 144 caught");
}

#[test]
fn family_traces_cover_every_behaviour() {
    let traces = traces();
    let steps = || traces.iter().flat_map(|t| t.steps.iter());
    assert!(steps().any(|s| s.terminated && s.reward > 0.0), "a success");
    assert!(
        steps().any(|s| s.terminated && s.truncated),
        "success on the last step"
    );
    assert!(
        steps().any(|s| s.truncated && !s.terminated),
        "a truncation"
    );
    let carried_kinds: Vec<u8> = steps()
        .filter_map(|s| s.carrying.as_ref().map(|c| c[0]))
        .collect();
    for kind in [5, 6, 7] {
        assert!(carried_kinds.contains(&kind), "object {kind} carried");
    }
    assert!(
        traces.iter().any(|t| !t.contains.is_empty()),
        "a box holding a key"
    );
}

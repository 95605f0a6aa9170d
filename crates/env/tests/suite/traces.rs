//! Differential test: the 88 episodes recorded from the real MiniGrid 3.2.0
//! (`tests/data/doorkey_traces.jsonl`, format in `tests/data/minigrid_traces_README.md`) replay
//! through our DoorKey with every observation, pose, carried object, reward and flag identical.

use serde::Deserialize;
use srdqn_env::doorkey::Layout;
use srdqn_env::minigrid::{Action, Cell};
use srdqn_env::{DoorKey, DoorKeyConfig, Environment, Layouts};

#[derive(Deserialize)]
struct Trace {
    size: usize,
    n_keys: usize,
    seed: u64,
    width: usize,
    height: usize,
    max_steps: u32,
    grid: Vec<[u8; 3]>,
    agent_pos: [usize; 2],
    agent_dir: u8,
    carrying: Option<[u8; 2]>,
    image: Vec<u8>,
    actions: Vec<u8>,
    steps: Vec<TraceStep>,
}

#[derive(Deserialize)]
struct TraceStep {
    image: Vec<u8>,
    dir: u8,
    pos: [usize; 2],
    carrying: Option<[u8; 2]>,
    reward: f64,
    terminated: bool,
    truncated: bool,
}

const TRACES: &str = include_str!("../data/doorkey_traces.jsonl");

fn traces() -> Vec<Trace> {
    TRACES
        .lines()
        .map(|l| serde_json::from_str(l).expect("trace line parses"))
        .collect()
}

fn layout(t: &Trace) -> Layout {
    Layout {
        width: t.width,
        height: t.height,
        cells: t.grid.iter().map(|c| Cell::new(c[0], c[1], c[2])).collect(),
        agent_pos: (t.agent_pos[0], t.agent_pos[1]),
        agent_dir: t.agent_dir,
        carrying: t.carrying.map(|c| Cell::new(c[0], c[1], 0)),
    }
}

#[test]
fn all_88_minigrid_episodes_replay_identically() {
    let traces = traces();
    assert_eq!(traces.len(), 88);
    let mut steps_checked = 0;
    for t in &traces {
        let what = format!("trace size {} keys {} seed {}", t.size, t.n_keys, t.seed);
        let config = DoorKeyConfig {
            max_steps: Some(t.max_steps),
            ..DoorKeyConfig::default()
        };
        let mut env = DoorKey::from_layout(config, layout(t)).expect(&what);
        assert_eq!(env.max_steps(), 10 * (t.size * t.size) as u32, "{what}");
        let mut obs = vec![0u8; env.spec().obs_len()];
        env.reset(None, &mut obs);
        assert_eq!(obs, t.image, "{what}: initial image");
        assert_eq!(t.actions.len(), t.steps.len(), "{what}");
        for (k, (&a, s)) in t.actions.iter().zip(&t.steps).enumerate() {
            let step = env.step_minigrid(Action::from_id(a).unwrap(), &mut obs);
            let at = format!("{what}, step {} (action {a})", k + 1);
            assert_eq!(obs, s.image, "{at}: image");
            assert_eq!(env.agent_dir(), s.dir, "{at}: dir");
            assert_eq!(env.agent_pos(), (s.pos[0], s.pos[1]), "{at}: pos");
            assert_eq!(
                env.carrying().map(|c| [c.object, c.color]),
                s.carrying,
                "{at}: carrying"
            );
            assert!(
                (step.reward - s.reward).abs() < 1e-9,
                "{at}: reward {} vs {}",
                step.reward,
                s.reward
            );
            assert_eq!(step.terminated, s.terminated, "{at}: terminated");
            assert_eq!(step.truncated, s.truncated, "{at}: truncated");
            steps_checked += 1;
        }
    }
    assert!(steps_checked > 1000, "only {steps_checked} steps checked");
}

/// With one key, `reset(Some(seed))` builds the layout MiniGrid built for that seed (NumPy's
/// generator, [`Layouts::MiniGrid`]); the recorded multi-key layouts are MiniGrid's recoloured
/// (the fixture's README), which no seed of ours reproduces.
#[test]
fn one_key_layouts_equal_minigrids_for_the_same_seed() {
    let mut compared = 0;
    for t in traces().iter().filter(|t| t.n_keys == 1) {
        let mut env = DoorKey::new(DoorKeyConfig {
            size: t.size,
            ..DoorKeyConfig::default()
        })
        .unwrap();
        let mut obs = vec![0u8; env.spec().obs_len()];
        env.reset(Some(t.seed), &mut obs);
        let what = format!("DoorKey-{0}x{0} seed {1}", t.size, t.seed);
        let ours = env.layout();
        assert_eq!(ours.cells, layout(t).cells, "{what}: grid");
        assert_eq!(
            ours.agent_pos,
            (t.agent_pos[0], t.agent_pos[1]),
            "{what}: pos"
        );
        assert_eq!(ours.agent_dir, t.agent_dir, "{what}: dir");
        assert_eq!(obs, t.image, "{what}: image");
        compared += 1;
    }
    assert!(compared >= 20, "only {compared} one-key layouts");
    // srdqn's own generator draws the same distribution, but other layouts per seed.
    let t = traces().into_iter().find(|t| t.n_keys == 1).unwrap();
    let mut ours = DoorKey::new(DoorKeyConfig {
        size: t.size,
        layouts: Layouts::Srdqn,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    let mut minigrid = DoorKey::new(DoorKeyConfig {
        size: t.size,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    let mut obs = vec![0u8; ours.spec().obs_len()];
    let differ = (0..20).any(|seed| {
        ours.reset(Some(seed), &mut obs);
        minigrid.reset(Some(seed), &mut obs);
        ours.layout() != minigrid.layout()
    });
    assert!(differ, "the two generators give other layouts");
}

#[test]
fn traces_cover_every_behaviour() {
    // The fixture must exercise what the replay test claims to check.
    let traces = traces();
    let steps = || traces.iter().flat_map(|t| t.steps.iter());
    assert!(
        steps().any(|s| s.terminated && s.reward > 0.0),
        "a goal entry"
    );
    assert!(steps().any(|s| s.truncated), "a truncation");
    assert!(steps().any(|s| s.carrying.is_some()), "a pickup");
    let drops = traces.iter().any(|t| {
        t.steps
            .windows(2)
            .any(|w| w[0].carrying.is_some() && w[1].carrying.is_none())
    });
    assert!(drops, "a drop");
    for (size, keys) in [(5, 1), (8, 1), (16, 1), (8, 2), (8, 4)] {
        assert!(
            traces.iter().any(|t| t.size == size && t.n_keys == keys),
            "size {size} with {keys} keys"
        );
    }
}

//! Differential test, seed for seed: MiniGrid 3.2.0's layouts for seeds 0–999 of every family id
//! (`tests/data/minigrid_layouts.jsonl.gz`, made by `tools/minigrid_layouts.py`) equal
//! `FamilyEnv::reset(Some(seed))`'s — full grid, box contents, agent pose, mission, target —
//! and so do the layouts of three unseeded resets after seeds 0–19 (the stream goes on).
//!
//! The same file holds MiniGrid's DoorKey layouts (5×5, 6×6, 8×8, 16×16), which one-key
//! `DoorKey` with MiniGrid's layouts (the default) equals seed for seed.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};

use serde::Deserialize;
use srdqn_env::family::{FamilyEnv, MiniGridId};
use srdqn_env::minigrid::{BOX, Cell};
use srdqn_env::{DoorKey, DoorKeyConfig, Environment};

#[derive(Deserialize)]
struct Line {
    env: String,
    seed: u64,
    /// The k-th `reset()` without a seed after `reset(seed=seed)`; absent for a seeded reset.
    continued: Option<u32>,
    width: usize,
    height: usize,
    grid: String,
    contains: Vec<[u8; 4]>,
    agent: [usize; 3],
    mission: String,
    target: Option<[usize; 2]>,
}

impl Line {
    /// The grid's cells, row-major, from three decimal digits each.
    fn cells(&self) -> Vec<Cell> {
        let digits = self.grid.as_bytes();
        assert_eq!(
            digits.len(),
            3 * self.width * self.height,
            "{} seed {}",
            self.env,
            self.seed
        );
        digits
            .chunks_exact(3)
            .map(|d| Cell::new(d[0] - b'0', d[1] - b'0', d[2] - b'0'))
            .collect()
    }
}

fn lines() -> Vec<Line> {
    let file = std::fs::File::open(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/minigrid_layouts.jsonl.gz"
    ))
    .expect("minigrid_layouts.jsonl.gz is in tests/data");
    BufReader::new(flate2::read::GzDecoder::new(file))
        .lines()
        .map(|l| serde_json::from_str(&l.expect("gzip reads")).expect("layout line parses"))
        .collect()
}

/// `Err` names the first difference between the env's current layout and the line's.
fn compare(env: &FamilyEnv, line: &Line) -> Result<(), String> {
    let what = match line.continued {
        None => format!("{} seed {}", line.env, line.seed),
        Some(k) => format!("{} seed {} then {k} unseeded resets", line.env, line.seed),
    };
    if (env.width(), env.height()) != (line.width, line.height) {
        return Err(format!("{what}: size"));
    }
    for (index, cell) in line.cells().into_iter().enumerate() {
        let (x, y) = ((index % line.width) as i64, (index / line.width) as i64);
        if env.cell(x, y) != cell {
            return Err(format!(
                "{what}: cell ({x},{y}) is {}, MiniGrid has {}",
                env.cell(x, y).describe(),
                cell.describe()
            ));
        }
        let listed = line
            .contains
            .iter()
            .find(|c| (i64::from(c[0]), i64::from(c[1])) == (x, y))
            .map(|c| Cell::new(c[2], c[3], 0));
        if env.contents(x, y) != listed {
            return Err(format!("{what}: contents of ({x},{y})"));
        }
        if listed.is_some() && cell.object != BOX {
            return Err(format!("{what}: contents listed for a non-box"));
        }
    }
    let pose = (
        env.agent_pos().0,
        env.agent_pos().1,
        env.agent_dir() as usize,
    );
    if pose != (line.agent[0], line.agent[1], line.agent[2]) {
        return Err(format!("{what}: agent {pose:?}, MiniGrid {:?}", line.agent));
    }
    if env.mission().text() != line.mission {
        return Err(format!(
            "{what}: mission {:?}, MiniGrid {:?}",
            env.mission().text(),
            line.mission
        ));
    }
    if env.target_pos().map(|(x, y)| [x, y]) != line.target {
        return Err(format!(
            "{what}: target {:?}, MiniGrid {:?}",
            env.target_pos(),
            line.target
        ));
    }
    Ok(())
}

#[test]
fn every_family_layout_of_seeds_0_to_999_equals_minigrids() {
    let lines = lines();
    let mut envs: HashMap<&str, (FamilyEnv, Vec<u8>)> = HashMap::new();
    let mut seeds_checked: HashMap<&str, Vec<u64>> = HashMap::new();
    let mut continued_checked = 0;
    for line in lines.iter().filter(|l| !l.env.contains("DoorKey")) {
        let id = MiniGridId::from_name(&line.env).expect("a family id");
        let (env, obs) = envs.entry(id.name()).or_insert_with(|| {
            let env = FamilyEnv::new(id);
            let obs = vec![0u8; env.spec().obs_len()];
            (env, obs)
        });
        env.reset(Some(line.seed), obs);
        match line.continued {
            None => seeds_checked.entry(id.name()).or_default().push(line.seed),
            Some(k) => {
                for _ in 0..k {
                    env.reset(None, obs);
                }
                continued_checked += 1;
            }
        }
        compare(env, line).unwrap_or_else(|e| panic!("{e}"));
    }
    for id in MiniGridId::ALL {
        let seeds = &seeds_checked[id.name()];
        assert_eq!(
            *seeds,
            (0..1000).collect::<Vec<u64>>(),
            "{id}: seeds 0..999"
        );
    }
    assert_eq!(continued_checked, 12 * 20 * 3, "unseeded resets");
}

/// The comparison compares: each line against the next seed's layout fails (but for a few
/// KeyCorridorS3R1 seeds, which has at most 648 layouts).
#[test]
fn the_layout_comparison_catches_another_seeds_layout() {
    let lines = lines();
    let mut caught = 0;
    let mut tried = 0;
    for id in MiniGridId::ALL {
        let mut env = FamilyEnv::new(id);
        let mut obs = vec![0u8; env.spec().obs_len()];
        for line in lines
            .iter()
            .filter(|l| l.env == id.name() && l.continued.is_none() && l.seed < 100)
        {
            env.reset(Some(line.seed + 1), &mut obs);
            tried += 1;
            caught += usize::from(compare(&env, line).is_err());
        }
    }
    assert_eq!(tried, 1200);
    assert!(
        caught >= 1190,
        "only {caught} of {tried} wrong layouts caught"
    );
}

/// One-key DoorKey with MiniGrid's layouts ([`Layouts::MiniGrid`], the default): the layout of
/// `reset(Some(seed))`, and of the resets without a seed after it, equals MiniGrid's.
#[test]
fn doorkey_layouts_equal_minigrids_for_1000_seeds_of_each_size() {
    let lines = lines();
    let mut checked: HashMap<usize, usize> = HashMap::new();
    for line in lines.iter().filter(|l| l.env.contains("DoorKey")) {
        let size = line.width;
        let mut env = DoorKey::new(DoorKeyConfig {
            size,
            ..DoorKeyConfig::default()
        })
        .unwrap();
        let mut obs = vec![0u8; env.spec().obs_len()];
        env.reset(Some(line.seed), &mut obs);
        for _ in 0..line.continued.unwrap_or(0) {
            env.reset(None, &mut obs);
        }
        let what = format!(
            "{} seed {} continued {:?}",
            line.env, line.seed, line.continued
        );
        let layout = env.layout();
        assert_eq!(layout.cells, line.cells(), "{what}: grid");
        let (x, y) = layout.agent_pos;
        assert_eq!(
            [x, y, layout.agent_dir as usize],
            line.agent,
            "{what}: agent"
        );
        assert_eq!(
            line.mission,
            "use the key to open the door and then get to the goal"
        );
        assert_eq!(line.target, None);
        *checked.entry(size).or_default() += 1;
    }
    for size in [5, 6, 8, 16] {
        assert_eq!(checked[&size], 1000 + 60, "DoorKey-{size}x{size}");
    }
}

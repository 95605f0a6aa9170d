//! Differential test, seed for seed: MiniGrid 3.2.0's layouts for seeds 0–999 of every family id
//! (`tests/data/minigrid_layouts.jsonl.gz`, made by `tools/minigrid_layouts.py`) equal
//! `FamilyEnv::reset(Some(seed))`'s — full grid, box contents, agent pose, mission, target —
//! and so do the layouts of three unseeded resets after seeds 0–19 (the stream goes on).
//!
//! The same file holds MiniGrid's DoorKey layouts (5×5, 6×6, 8×8, 16×16). Our `DoorKey` draws
//! from another generator today; [`doorkey_in_minigrid_order`] shows what switching it would
//! take: DoorKey's `_gen_grid` on [`Pcg64`] reproduces all of them.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};

use serde::Deserialize;
use srdqn_env::Environment;
use srdqn_env::family::{FamilyEnv, MiniGridId};
use srdqn_env::minigrid::{BOX, Cell, LOCKED, YELLOW};
use srdqn_env::np_random::Pcg64;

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

/// MiniGrid's DoorKey `_gen_grid` in its order of draws, on NumPy's generator: border walls,
/// the goal at (W−2, H−2), `splitIdx = _rand_int(2, W−2)` and a wall column there,
/// `place_agent(size=(splitIdx, H))` (x then y until the cell is empty, then the heading
/// `_rand_int(0, 4)`), `doorIdx = _rand_int(1, H−2)` with a yellow locked door, and a yellow key
/// by `place_obj` on the left side (not on the agent). Returns the row-major cells, the pose.
fn doorkey_in_minigrid_order(rng: &mut Pcg64, size: usize) -> (Vec<Cell>, [usize; 3]) {
    let (w, h) = (size, size);
    let mut cells = vec![Cell::EMPTY; w * h];
    for y in 0..h {
        for x in 0..w {
            if x == 0 || y == 0 || x == w - 1 || y == h - 1 {
                cells[y * w + x] = Cell::WALL;
            }
        }
    }
    cells[(h - 2) * w + w - 2] = Cell::GOAL;
    let split = rng.integers(2, w as i64 - 2) as usize;
    for y in 0..h {
        cells[y * w + split] = Cell::WALL;
    }
    let place = |rng: &mut Pcg64, cells: &[Cell], agent: (usize, usize)| loop {
        let x = rng.integers(0, split as i64) as usize;
        let y = rng.integers(0, h as i64) as usize;
        if cells[y * w + x].is_empty() && (x, y) != agent {
            return (x, y);
        }
    };
    let agent = place(rng, &cells, (usize::MAX, usize::MAX));
    let dir = rng.integers(0, 4) as usize;
    let door = rng.integers(1, h as i64 - 2) as usize;
    cells[door * w + split] = Cell::door(YELLOW, LOCKED);
    let (kx, ky) = place(rng, &cells, agent);
    cells[ky * w + kx] = Cell::key(YELLOW);
    (cells, [agent.0, agent.1, dir])
}

#[test]
fn doorkey_in_minigrid_order_on_numpys_generator_equals_minigrids_layouts() {
    let lines = lines();
    let mut checked: HashMap<usize, usize> = HashMap::new();
    for line in lines.iter().filter(|l| l.env.contains("DoorKey")) {
        let size = line.width;
        let mut rng = Pcg64::from_seed(u128::from(line.seed));
        let mut layout = doorkey_in_minigrid_order(&mut rng, size);
        for _ in 0..line.continued.unwrap_or(0) {
            layout = doorkey_in_minigrid_order(&mut rng, size);
        }
        let what = format!(
            "{} seed {} continued {:?}",
            line.env, line.seed, line.continued
        );
        assert_eq!(layout.0, line.cells(), "{what}: grid");
        assert_eq!(layout.1, line.agent, "{what}: agent");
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

//! `srdqn env`: replay recorded MiniGrid traces through our environments (DoorKey and
//! MiniGrid's key/door/box/ball family), and draw episodes.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, anyhow, bail};
use clap::{Args, Subcommand};
use rand::{RngExt, SeedableRng};
use serde_json::{Map, Value, json};
use srdqn_env::doorkey::Layout;
use srdqn_env::minigrid::{Action, Cell, KEY};
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment, FamilyEnv, Step};

/// Environment subcommands.
#[derive(Subcommand)]
pub enum EnvCommand {
    /// Replays MiniGrid trace lines (JSON, one per line; a `.gz` file is read through gzip)
    /// and prints each with the `image` and `steps` ours produce, in the same format; then,
    /// on standard error, how many episodes replayed identically to the trace's recorded ones
    /// and how many differed (exit status 1 if any did). The environment is each line's `env`
    /// (a MiniGrid id, replayed from its `seed`); a line without it is DoorKey, replayed from
    /// its layout.
    Replay {
        /// Trace file (JSON lines); standard input when absent.
        file: Option<PathBuf>,
    },
    /// Draws an episode in the terminal, with random or given actions.
    Show(ShowArgs),
}

/// Arguments of `srdqn env show`.
#[derive(Args)]
pub struct ShowArgs {
    /// The environment: an `[env] name` of a run configuration (`doorkey`, `officeworld`,
    /// `minigrid`).
    #[arg(long, default_value = "doorkey")]
    env: String,
    /// `[env] id` (MiniGrid's family: `MiniGrid-KeyCorridorS3R1-v0`, …).
    #[arg(long)]
    id: Option<String>,
    /// `[env] size` (DoorKey grid side; default 8).
    #[arg(long)]
    size: Option<usize>,
    /// `[env] keys` (DoorKey keys; default 1).
    #[arg(long)]
    keys: Option<usize>,
    /// `[env] actions` (DoorKey: `paper`, five actions, the default; or `minigrid`, seven).
    #[arg(long)]
    action_set: Option<String>,
    /// `[env] task` (OfficeWorld; default DeliverCoffee).
    #[arg(long)]
    task: Option<String>,
    /// `[env] map` (OfficeWorld: `paper`, the default, or `random:SEED`).
    #[arg(long)]
    map: Option<String>,
    /// Reset seed (and seed of the random actions).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Comma-separated action ids or names; random actions when absent.
    #[arg(long)]
    actions: Option<String>,
    /// Most steps to draw.
    #[arg(long, default_value_t = 20)]
    steps: usize,
}

/// Runs an `env` subcommand.
pub fn run(command: EnvCommand) -> anyhow::Result<ExitCode> {
    match command {
        EnvCommand::Replay { file } => replay(file),
        EnvCommand::Show(args) => show(args),
    }
}

fn replay(file: Option<PathBuf>) -> anyhow::Result<ExitCode> {
    let (name, reader): (String, Box<dyn Read>) = match &file {
        Some(path) => {
            let file = std::fs::File::open(path)
                .with_context(|| format!("cannot open {}", path.display()))?;
            let reader: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
                Box::new(flate2::read::MultiGzDecoder::new(file))
            } else {
                Box::new(file)
            };
            (path.display().to_string(), reader)
        }
        None => ("<stdin>".to_string(), Box::new(std::io::stdin())),
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let (mut same, mut unrecorded) = (0u64, 0u64);
    let mut differed = Vec::new();
    for (n, line) in BufReader::new(reader).lines().enumerate() {
        let line = line.with_context(|| format!("{name}:{}: cannot read", n + 1))?;
        if line.trim().is_empty() {
            continue;
        }
        let (replayed, verdict) =
            replay_line(&line).with_context(|| format!("{name}:{}", n + 1))?;
        writeln!(out, "{replayed}")?;
        match verdict {
            Verdict::Same => same += 1,
            Verdict::Unrecorded => unrecorded += 1,
            Verdict::Differs(what) => differed.push(format!("line {}: {what}", n + 1)),
        }
    }
    out.flush()?;
    let mut verdict = format!(
        "{name}: {same} episode{} replayed identically, {} differed",
        if same == 1 { "" } else { "s" },
        differed.len()
    );
    if !differed.is_empty() {
        let shown = differed.len().min(5);
        verdict += &format!(" ({}", differed[..shown].join("; "));
        if differed.len() > shown {
            verdict += &format!("; {} more", differed.len() - shown);
        }
        verdict.push(')');
    }
    if unrecorded > 0 {
        verdict += &format!(", {unrecorded} without recorded steps to compare");
    }
    eprintln!("{verdict}");
    Ok(if differed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// How a replayed episode compares with the one its trace recorded.
#[derive(Debug, PartialEq)]
pub enum Verdict {
    /// Every observation, pose, carried object, reward (within 1e-9) and flag is the same.
    Same,
    /// The first difference, e.g. `step 3: image`.
    Differs(String),
    /// The trace records no `image` and `steps` of its own.
    Unrecorded,
}

/// Our replay against the trace's record: the initial image, then each step's fields.
fn compare(recorded: &Map<String, Value>, image: &Value, steps: &[Value]) -> Verdict {
    let (Some(theirs_image), Some(theirs)) = (recorded.get("image"), recorded.get("steps")) else {
        return Verdict::Unrecorded;
    };
    if theirs_image != image {
        return Verdict::Differs("initial image".into());
    }
    let Some(theirs) = theirs.as_array() else {
        return Verdict::Differs("`steps` is not an array".into());
    };
    for (k, (ours, theirs)) in steps.iter().zip(theirs).enumerate() {
        for key in ["image", "dir", "pos", "carrying", "terminated", "truncated"] {
            if ours.get(key) != theirs.get(key) {
                return Verdict::Differs(format!("step {}: {key}", k + 1));
            }
        }
        let reward = |v: &Value| v.get("reward").and_then(Value::as_f64);
        match (reward(ours), reward(theirs)) {
            (Some(a), Some(b)) if (a - b).abs() <= 1e-9 => {}
            _ => return Verdict::Differs(format!("step {}: reward", k + 1)),
        }
    }
    if steps.len() != theirs.len() {
        return Verdict::Differs(format!(
            "{} steps replayed, {} recorded",
            steps.len(),
            theirs.len()
        ));
    }
    Verdict::Same
}

/// Reads one trace object, runs its actions, and returns the object with `image` and `steps`
/// replaced by ours, and how ours compare with the trace's. A line naming a MiniGrid id in
/// `env` other than DoorKey's is replayed on that environment from its `seed` (the layout it
/// builds must be the line's); a DoorKey line (no `env`, or a DoorKey id) from its layout.
pub fn replay_line(line: &str) -> anyhow::Result<(String, Verdict)> {
    let mut trace: Map<String, Value> = serde_json::from_str(line).context("not a JSON object")?;
    let family = match trace.get("env") {
        None | Some(Value::Null) => None,
        Some(Value::String(name)) if name.starts_with("MiniGrid-DoorKey-") => None,
        Some(Value::String(name)) => Some(
            FamilyEnv::from_name(name, ActionSet::Minigrid)
                .map_err(|e| anyhow!("field `env`: {e}"))?,
        ),
        Some(other) => bail!("field `env`: expected a MiniGrid id, not {other}"),
    };
    if let Some(env) = family {
        return replay_family(trace, env);
    }
    let layout = trace_layout(&trace)?;
    let max_steps = match trace.get("max_steps") {
        None => None,
        Some(v) => Some(
            v.as_u64()
                .and_then(|m| u32::try_from(m).ok())
                .ok_or_else(|| anyhow!("field `max_steps`: expected a positive integer"))?,
        ),
    };
    let actions = trace_actions(&trace)?;
    let config = DoorKeyConfig {
        max_steps,
        ..DoorKeyConfig::default()
    };
    let mut env = DoorKey::from_layout(config, layout).context("invalid layout")?;
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(None, &mut obs);
    let image = json!(obs);
    let steps = replay_steps(&mut env, &actions, &mut obs);
    let verdict = compare(&trace, &image, &steps);
    trace.insert("image".into(), image);
    trace.insert("steps".into(), Value::Array(steps));
    Ok((Value::Object(trace).to_string(), verdict))
}

/// `actions` of a trace line as MiniGrid actions.
fn trace_actions(trace: &Map<String, Value>) -> anyhow::Result<Vec<Action>> {
    field(trace, "actions")?
        .as_array()
        .ok_or_else(|| anyhow!("field `actions`: expected an array"))?
        .iter()
        .enumerate()
        .map(|(i, a)| {
            a.as_u64()
                .and_then(|a| u8::try_from(a).ok())
                .and_then(Action::from_id)
                .ok_or_else(|| {
                    anyhow!("field `actions[{i}]`: {a} is not a MiniGrid action id 0..=6")
                })
        })
        .collect()
}

/// A family line (see [`replay_line`]): `reset(seed)`, the layout compared with the line's
/// (grid, box contents, target, pose, mission), then its actions.
fn replay_family(
    mut trace: Map<String, Value>,
    mut env: FamilyEnv,
) -> anyhow::Result<(String, Verdict)> {
    let seed = field(&trace, "seed")?
        .as_u64()
        .ok_or_else(|| anyhow!("field `seed`: expected a non-negative integer"))?;
    let actions = trace_actions(&trace)?;
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(seed), &mut obs);
    let (width, height) = (env.width(), env.height());
    let mut grid = Vec::with_capacity(width * height);
    let mut contains = Vec::new();
    for y in 0..height as i64 {
        for x in 0..width as i64 {
            let c = env.cell(x, y);
            grid.push(json!([c.object, c.color, c.state]));
            if let Some(inside) = env.contents(x, y) {
                contains.push(json!([x, y, inside.object, inside.color]));
            }
        }
    }
    let (ax, ay) = env.agent_pos();
    let ours_layout = [
        ("width", json!(width)),
        ("height", json!(height)),
        ("max_steps", json!(env.max_steps())),
        ("grid", Value::Array(grid)),
        ("contains", Value::Array(contains)),
        ("target", json!(env.target_pos().map(|(x, y)| [x, y]))),
        ("agent_pos", json!([ax, ay])),
        ("agent_dir", json!(env.agent_dir())),
        ("mission", json!(env.mission().text())),
    ];
    let mut layout_differs = None;
    for (key, ours) in &ours_layout {
        if trace.get(*key).is_some_and(|theirs| theirs != ours) && layout_differs.is_none() {
            layout_differs = Some(format!("initial layout: {key}"));
        }
    }
    let image = json!(obs);
    let steps = replay_steps(&mut env, &actions, &mut obs);
    let verdict = match layout_differs {
        Some(what) => Verdict::Differs(what),
        None => compare(&trace, &image, &steps),
    };
    for (key, ours) in ours_layout {
        trace.insert(key.into(), ours);
    }
    trace.insert("image".into(), image);
    trace.insert("steps".into(), Value::Array(steps));
    Ok((Value::Object(trace).to_string(), verdict))
}

/// What a replay reads from a MiniGrid environment after each step.
trait MiniGridWorld {
    fn step_minigrid(&mut self, action: Action, obs: &mut [u8]) -> Step;
    fn agent_pos(&self) -> (usize, usize);
    fn agent_dir(&self) -> u8;
    fn carrying(&self) -> Option<Cell>;
}

macro_rules! minigrid_world {
    ($($env:ty),*) => {$(
        impl MiniGridWorld for $env {
            fn step_minigrid(&mut self, action: Action, obs: &mut [u8]) -> Step {
                <$env>::step_minigrid(self, action, obs)
            }
            fn agent_pos(&self) -> (usize, usize) {
                <$env>::agent_pos(self)
            }
            fn agent_dir(&self) -> u8 {
                <$env>::agent_dir(self)
            }
            fn carrying(&self) -> Option<Cell> {
                <$env>::carrying(self)
            }
        }
    )*};
}
minigrid_world!(DoorKey, FamilyEnv);

/// The trace format's `steps` of `actions` played on `env`.
fn replay_steps(env: &mut impl MiniGridWorld, actions: &[Action], obs: &mut [u8]) -> Vec<Value> {
    actions
        .iter()
        .map(|&action| {
            let Step {
                reward,
                terminated,
                truncated,
            } = env.step_minigrid(action, obs);
            let (x, y) = env.agent_pos();
            let carrying = env.carrying().map(|c| json!([c.object, c.color]));
            json!({
                "image": obs,
                "dir": env.agent_dir(),
                "pos": [x, y],
                "carrying": carrying,
                "reward": reward,
                "terminated": terminated,
                "truncated": truncated,
            })
        })
        .collect()
}

fn field<'a>(trace: &'a Map<String, Value>, name: &str) -> anyhow::Result<&'a Value> {
    trace
        .get(name)
        .ok_or_else(|| anyhow!("missing field `{name}`"))
}

fn small_uints(value: &Value, name: &str) -> anyhow::Result<Vec<u64>> {
    value
        .as_array()
        .ok_or_else(|| anyhow!("field `{name}`: expected an array"))?
        .iter()
        .map(|v| {
            v.as_u64()
                .ok_or_else(|| anyhow!("field `{name}`: {v} is not a non-negative integer"))
        })
        .collect()
}

fn byte(v: u64, name: &str) -> anyhow::Result<u8> {
    u8::try_from(v).map_err(|_| anyhow!("field `{name}`: {v} does not fit a byte"))
}

/// The layout of a trace line: `width`, `height`, `grid`, `agent_pos`, `agent_dir`, `carrying`.
fn trace_layout(trace: &Map<String, Value>) -> anyhow::Result<Layout> {
    let dim = |name: &str| -> anyhow::Result<usize> {
        field(trace, name)?
            .as_u64()
            .map(|v| v as usize)
            .ok_or_else(|| anyhow!("field `{name}`: expected a positive integer"))
    };
    let (width, height) = (dim("width")?, dim("height")?);
    let grid = field(trace, "grid")?
        .as_array()
        .ok_or_else(|| anyhow!("field `grid`: expected an array of [object, colour, state]"))?;
    let mut cells = Vec::with_capacity(grid.len());
    for (i, cell) in grid.iter().enumerate() {
        let name = format!("grid[{i}]");
        let codes = small_uints(cell, &name)?;
        let [o, c, s] = codes[..] else {
            bail!("field `{name}`: expected [object, colour, state]");
        };
        cells.push(Cell::new(byte(o, &name)?, byte(c, &name)?, byte(s, &name)?));
    }
    let pos = small_uints(field(trace, "agent_pos")?, "agent_pos")?;
    let [x, y] = pos[..] else {
        bail!("field `agent_pos`: expected [x, y]");
    };
    let dir = field(trace, "agent_dir")?
        .as_u64()
        .ok_or_else(|| anyhow!("field `agent_dir`: expected 0..=3"))?;
    let carrying = match trace.get("carrying") {
        None | Some(Value::Null) => None,
        Some(v) => {
            let codes = small_uints(v, "carrying")?;
            let [o, c] = codes[..] else {
                bail!("field `carrying`: expected null or [object, colour]");
            };
            if o != KEY as u64 {
                bail!("field `carrying`: DoorKey can only carry a key (object 5), not {o}");
            }
            Some(Cell::key(byte(c, "carrying")?))
        }
    };
    Ok(Layout {
        width,
        height,
        cells,
        agent_pos: (x as usize, y as usize),
        agent_dir: byte(dir, "agent_dir")?,
        carrying,
    })
}

fn parse_actions(text: &str, names: &[&str]) -> anyhow::Result<Vec<usize>> {
    text.split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<usize>()
                .ok()
                .filter(|&a| a < names.len())
                .or_else(|| names.iter().position(|n| n.eq_ignore_ascii_case(t)))
                .ok_or_else(|| {
                    anyhow!(
                        "--actions: `{t}` is not an action id below {} or one of {names:?}",
                        names.len()
                    )
                })
        })
        .collect()
}

fn show(args: ShowArgs) -> anyhow::Result<ExitCode> {
    // The flags are `[env]` keys: the environment is built as a run configuration builds it,
    // so each domain checks its own keys (and names the one at fault).
    let quote = |v: &str| toml::Value::String(v.to_string()).to_string();
    let mut text = format!("[env]\nname = {}\n", quote(&args.env));
    let numbers = [("size", args.size), ("keys", args.keys)];
    for (key, value) in numbers.iter().filter_map(|(k, v)| v.map(|v| (k, v))) {
        text.push_str(&format!("{key} = {value}\n"));
    }
    let words = [
        ("id", &args.id),
        ("actions", &args.action_set),
        ("task", &args.task),
        ("map", &args.map),
    ];
    for (key, value) in words.iter().filter_map(|(k, v)| v.as_ref().map(|v| (k, v))) {
        text.push_str(&format!("{key} = {}\n", quote(value)));
    }
    let config = srdqn_run::RunConfig::parse(&text, "srdqn env show", &[])?;
    let mut env = srdqn_run::build_env(&config)?;
    let names = env.spec().action_names.clone();
    let given = args
        .actions
        .as_deref()
        .map(|t| parse_actions(t, &names))
        .transpose()?;
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(args.seed);
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(args.seed), &mut obs);
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    writeln!(
        out,
        "{} (seed {})\n{}",
        env.spec().name,
        args.seed,
        env.render()
    )?;
    let limit = given
        .as_ref()
        .map_or(args.steps, |g| g.len().min(args.steps));
    let mut total = 0.0;
    for t in 0..limit {
        let action = match &given {
            Some(g) => g[t],
            None => rng.random_range(0..names.len()),
        };
        let (reward, terminated, truncated) = env.step(action, &mut obs);
        total += reward;
        writeln!(
            out,
            "step {}: {}  reward {reward:.4}  terminated {terminated}  truncated {truncated}\n{}",
            t + 1,
            names[action],
            env.render()
        )?;
        if terminated || truncated {
            break;
        }
    }
    writeln!(out, "return {total:.4}")?;
    Ok(ExitCode::SUCCESS)
}

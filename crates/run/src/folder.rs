//! The run folder: one documented format, written and read here alone.
//!
//! | file | what it holds |
//! |---|---|
//! | `config.toml` | the resolved configuration ([`RunConfig`], rule paths absolute) |
//! | `episodes.csv` | one row per training episode, columns [`EPISODE_COLUMNS`] |
//! | `evals.csv` | one row per greedy evaluation, columns [`EVAL_COLUMNS`] |
//! | `summary.json` | written last, when the run is complete ([`SUMMARY_FIELDS`]) |
//! | `model.bin` | the final online network (`srdqn_nn::encode`, no optimizer) |
//! | `best_model.bin` | the network of the best greedy evaluation so far (the first of equal ones), as SB3's `EvalCallback` keeps it |
//! | `snapshots/model_<N>_steps.bin` | with `snapshot_freq`: the network after every N env steps, as SB3's `CheckpointCallback` |
//! | `tensorboard/events.out.tfevents.srdqn` | with `tensorboard = true`: TensorBoard scalars (SB3's names) |
//! | `checkpoint/` | the state at an episode boundary: `state.json` (counters, CSV row counts, a checksum of every file), `online.bin` (with Adam), `target.bin`, `replay.bin.lz4` (the replay buffer, LZ4 frame format) |
//! | `run.log` | what the run said (advisor notes, resume messages, errors), appended |
//! | `.lock` | held exclusively by the process writing the run |
//!
//! Readers (`srdqn-plot`, scripts) find CSV columns by name in the header; new columns are
//! only ever added after the existing learning columns and before the timing columns, which
//! stay last: a learning column never moves, and "all but the last [`TIMING_COLUMNS`]" is the
//! deterministic record (`rm_reward` was added so; it moved `advisor_ms` and `wall_time` one
//! place right). Every column of `episodes.csv` is a pure function of the config and seed
//! except the timing columns (`advisor_ms`, `wall_time`, last); `return` and
//! `discounted_return` are always the environment's reward alone, and what a reward machine
//! adds is `rm_reward`;
//! `evals.csv`, `model.bin` and `config.toml` are byte-identical across reruns; in
//! `summary.json`, `seconds`, `steps_per_second` and `wall_seconds` are timing.
//!
//! **Crash safety.** Files are written to a temporary name and renamed. A checkpoint is built
//! in `checkpoint.tmp/` (`state.json` last, with a CRC-32 and length of each file), then
//! swapped in by two renames (`checkpoint` → `checkpoint.old`, `checkpoint.tmp` →
//! `checkpoint`); [`RunFolder::read_checkpoint`] recovers from a kill at any point of that
//! swap. The CSV files are appended as the run goes and cut back to the checkpoint's row
//! counts on resume, so a resumed run's files equal an uninterrupted run's.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use srdqn_dqn::{DqnConfig, EpisodeRow, EvalRow, Summary, TrainState, net_config};
use srdqn_nn::{Adam, AdamConfig, QNetwork, ReplayBuffer};

use crate::RunError;
use crate::config::{KeepFinal, RunConfig};
use crate::tensorboard::EventWriter;

/// The resolved configuration.
pub const CONFIG_FILE: &str = "config.toml";
/// Training episodes.
pub const EPISODES_FILE: &str = "episodes.csv";
/// Greedy evaluations.
pub const EVALS_FILE: &str = "evals.csv";
/// Written last: the run is complete.
pub const SUMMARY_FILE: &str = "summary.json";
/// The final network.
pub const MODEL_FILE: &str = "model.bin";
/// The network of the best greedy evaluation so far.
pub const BEST_MODEL_FILE: &str = "best_model.bin";
/// Snapshots of the network every `snapshot_freq` env steps.
pub const SNAPSHOTS_DIR: &str = "snapshots";
/// TensorBoard's event file (`tensorboard = true`).
pub const TENSORBOARD_FILE: &str = "tensorboard/events.out.tfevents.srdqn";
/// The latest checkpoint.
pub const CHECKPOINT_DIR: &str = "checkpoint";
/// What the run said.
pub const LOG_FILE: &str = "run.log";
/// The writer's lock.
pub const LOCK_FILE: &str = ".lock";

/// Columns of `episodes.csv`, in order, with their meaning.
pub const EPISODE_COLUMNS: [(&str, &str); 14] = [
    ("step", "env steps done when the episode ended"),
    ("episode", "episode number, from 1"),
    ("return", "sum of the environment's rewards"),
    (
        "discounted_return",
        "Σ γᵗ·rₜ with the run's γ (the paper's metric)",
    ),
    ("length", "steps in the episode"),
    ("epsilon", "exploration rate at the episode's end"),
    (
        "mean_loss",
        "mean Huber loss of the gradient steps during the episode (empty: none)",
    ),
    (
        "mean_max_q",
        "mean max_a Q over the episode's greedy steps (empty: none)",
    ),
    (
        "terminated",
        "1 if the episode ended by termination, 0 if truncated",
    ),
    (
        "advised_share",
        "share of steps with a non-empty advice A_π",
    ),
    (
        "followed_share",
        "share of steps whose action was among those advised",
    ),
    (
        "rm_reward",
        "RM-DQN: sum of the reward the machine added to the learning reward (transition \
         rewards, plus shaping when on); 0 without a reward machine",
    ),
    ("advisor_ms", "time spent advising, milliseconds (timing)"),
    (
        "wall_time",
        "seconds of training when the episode ended (timing)",
    ),
];

/// Number of trailing timing columns of `episodes.csv` (`advisor_ms`, `wall_time`).
pub const TIMING_COLUMNS: usize = 2;

/// Columns of `evals.csv`, in order, with their meaning.
pub const EVAL_COLUMNS: [(&str, &str); 6] = [
    ("step", "env steps of training done"),
    (
        "mean_return",
        "mean return of the greedy episodes (fixed evaluation seeds)",
    ),
    ("std_return", "standard deviation of their returns"),
    ("mean_length", "mean episode length"),
    ("success_rate", "share of episodes with a positive return"),
    (
        "mean_discounted_return",
        "mean of their Σ γᵗ·rₜ with the run's γ (the paper's metric)",
    ),
];

/// Fields of `summary.json`.
pub const SUMMARY_FIELDS: [(&str, &str); 11] = [
    ("steps", "env steps done"),
    ("episodes", "episodes finished"),
    ("gradient_steps", "gradient steps taken"),
    (
        "seconds",
        "seconds of training, over every piece of a resumed run (timing)",
    ),
    ("steps_per_second", "steps / seconds (timing)"),
    (
        "wall_seconds",
        "seconds including writing the final files, this piece (timing)",
    ),
    (
        "final_eval_mean_return",
        "mean return of the last greedy evaluation",
    ),
    ("final_eval_success_rate", "its success rate"),
    (
        "final_eval_mean_discounted_return",
        "its mean discounted return (the run's γ)",
    ),
    ("gamma", "the run's γ"),
    ("method", "RM-DQN, SR-DQN or DQN"),
];

/// The header line of a table with `columns`.
pub fn header(columns: &[(&str, &str)]) -> String {
    columns
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(",")
}

/// One `episodes.csv` line (no newline). Floats print in Rust's shortest round-trip form, so
/// the file is byte-identical across runs; the timing columns come last.
pub fn episode_line(row: &EpisodeRow) -> String {
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    let share = |n: u64| n as f64 / row.length.max(1) as f64;
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{:.3},{:.3}",
        row.step,
        row.episode,
        row.ret,
        row.discounted_return,
        row.length,
        row.epsilon,
        opt(row.mean_loss),
        opt(row.mean_max_q),
        row.terminated as u8,
        share(row.guidance.advised_steps),
        share(row.guidance.followed_steps),
        row.added_return,
        row.guidance.nanos as f64 / 1e6,
        row.wall_time
    )
}

/// One `evals.csv` line (no newline).
pub fn eval_line(row: &EvalRow) -> String {
    format!(
        "{},{},{},{},{},{}",
        row.step,
        row.mean_return,
        row.std_return,
        row.mean_length,
        row.success_rate,
        row.mean_discounted_return
    )
}

/// Writes `bytes` to `path` through a temporary file and a rename, so a reader never sees a
/// half-written file and an earlier version survives a failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let tmp = path.with_extension("tmp");
    let io = |action: &'static str, p: &Path| {
        let p = p.to_path_buf();
        move |source| RunError::Io {
            path: p,
            action,
            source,
        }
    };
    // On failure, leave no temporary file behind (best effort: the first error is told).
    fs::write(&tmp, bytes).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        io("cannot write", &tmp)(e)
    })?;
    fs::rename(&tmp, path).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        io("cannot write", path)(e)
    })?;
    Ok(())
}

pub(crate) fn io_err(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> RunError {
    let path = path.to_path_buf();
    move |source| RunError::Io {
        path,
        action,
        source,
    }
}

/// One of the run folder's CSV tables (`episodes.csv`, `evals.csv`, or an archived run's
/// condensed `episodes.csv`), read whole, its columns picked by name. A last line without a
/// newline is still being written by a running training and is left out.
pub(crate) struct CsvTable {
    rows: Vec<Vec<String>>,
    index: std::collections::BTreeMap<String, usize>,
    path: PathBuf,
}

impl CsvTable {
    /// Reads the table at `path`.
    pub(crate) fn read(path: &Path) -> Result<CsvTable, RunError> {
        let text = fs::read_to_string(path).map_err(io_err("cannot read", path))?;
        Ok(CsvTable::parse(&text, path))
    }

    /// The table in `text`, read from `path` (named in errors).
    pub(crate) fn parse(text: &str, path: &Path) -> CsvTable {
        let mut lines = text.split_inclusive('\n');
        let header = lines.next().unwrap_or("");
        let index = header
            .trim_end()
            .split(',')
            .enumerate()
            .map(|(i, n)| (n.trim().to_string(), i))
            .collect();
        let rows = lines
            .filter(|l| l.ends_with('\n'))
            .map(|l| l.trim_end().split(',').map(str::to_string).collect())
            .collect();
        CsvTable {
            rows,
            index,
            path: path.to_path_buf(),
        }
    }

    /// Whether the table has the column `name`.
    pub(crate) fn has(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    /// The column `name` as numbers; an empty cell is NaN. Errors name the file, the line
    /// and the column.
    pub(crate) fn numbers(&self, name: &str) -> Result<Vec<f64>, RunError> {
        let c = self.index.get(name).copied().ok_or_else(|| {
            RunError::config(format!("{}: no column `{name}`", self.path.display()))
        })?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let cell = r.get(c).map(String::as_str).unwrap_or("");
                if cell.is_empty() {
                    return Ok(f64::NAN);
                }
                cell.parse::<f64>().map_err(|_| {
                    RunError::config(format!(
                        "{}:{}: `{name}` = `{cell}` is not a number",
                        self.path.display(),
                        i + 2
                    ))
                })
            })
            .collect()
    }
}

/// Where a run folder stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// No run has started here.
    Empty,
    /// A run started but has no usable checkpoint yet (it restarts from scratch).
    Started,
    /// A run with a checkpoint to resume from.
    Checkpointed,
    /// A complete run (`summary.json` exists).
    Complete,
}

/// Counters of `checkpoint/state.json`.
#[derive(Serialize, Deserialize)]
struct CheckpointMeta {
    /// Format version.
    format: u32,
    /// CRC-32 of the `config.toml` the run was started with: a checkpoint belongs to one.
    config_crc32: u32,
    step: u64,
    episodes: u64,
    gradient_steps: u64,
    /// Floats as their bits: JSON's decimal form need not read back to the same double.
    epsilon_bits: u64,
    checkpointed: u64,
    seconds_bits: u64,
    pending_loss_sum_bits: u64,
    pending_loss_count: u64,
    /// Rows of episodes.csv and evals.csv (after the header) written when it was taken.
    episode_rows: u64,
    eval_rows: u64,
    /// Bytes of the TensorBoard event file then (absent: none was written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tensorboard_bytes: Option<u64>,
    /// Taken at the end of a budget, in the middle of an episode (`keep_final = "full"` with
    /// no checkpoint at an episode boundary): a run trained further cannot continue from it
    /// exactly, since the episode in progress is not in it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    mid_episode: bool,
    /// Length and CRC-32 of every other file of the checkpoint.
    files: Vec<FileSum>,
}

#[derive(Serialize, Deserialize)]
struct FileSum {
    name: String,
    bytes: u64,
    crc32: u32,
}

/// Format 3: the replay buffer LZ4-compressed in `replay.bin.lz4`. Format 2 (the buffer
/// uncompressed in `replay.bin`) is still read.
const CHECKPOINT_FORMAT: u32 = 3;

/// The replay buffer in a checkpoint (LZ4 frame format).
const REPLAY_FILE: &str = "replay.bin.lz4";

/// A checkpoint read back: the state, and what the run had written when it was taken.
pub type Resumed = (TrainState, Written);

/// How much of its growing files a run had written (what a checkpoint records, and a resumed
/// run cuts them back to).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Written {
    /// Rows of `episodes.csv` after its header.
    pub episodes: u64,
    /// Rows of `evals.csv` after its header.
    pub evals: u64,
    /// Bytes of the TensorBoard event file, if the run writes one.
    pub tensorboard: Option<u64>,
}

/// A run folder, locked for writing.
pub struct RunFolder {
    dir: PathBuf,
    /// Held for the folder's life; the OS releases it when the process dies.
    _lock: File,
}

impl RunFolder {
    /// Opens (creating it if needed) the folder `dir` and takes its exclusive lock, so no
    /// second process writes the same run.
    pub fn lock(dir: &Path) -> Result<RunFolder, RunError> {
        fs::create_dir_all(dir).map_err(io_err("cannot create", dir))?;
        let path = dir.join(LOCK_FILE);
        let file = fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(io_err("cannot open", &path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                return Err(RunError::Locked {
                    dir: dir.to_path_buf(),
                });
            }
            Err(fs::TryLockError::Error(source)) => {
                return Err(RunError::Io {
                    path,
                    action: "cannot lock",
                    source,
                });
            }
        }
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            _lock: file,
        })
    }

    /// The trained network of the run folder `dir`, or of the checkpoint folder `dir` inside
    /// one, with its configuration ([`crate::TrainedPolicy::load`]; takes no lock).
    pub fn load_policy(dir: &Path) -> Result<crate::TrainedPolicy, RunError> {
        crate::TrainedPolicy::load(dir)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// A file of the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Where the run in this folder stands.
    pub fn status(&self) -> Status {
        if self.path(SUMMARY_FILE).is_file() {
            Status::Complete
        } else if [CHECKPOINT_DIR, "checkpoint.tmp", "checkpoint.old"]
            .iter()
            .any(|d| self.path(d).join("state.json").is_file())
            && self.path(CONFIG_FILE).is_file()
        {
            Status::Checkpointed
        } else if self.path(CONFIG_FILE).exists() || self.path(EPISODES_FILE).exists() {
            Status::Started
        } else {
            Status::Empty
        }
    }

    /// Removes every file of an earlier run (the lock and the log stay).
    pub fn clear(&self) -> Result<(), RunError> {
        for name in [
            CONFIG_FILE,
            EPISODES_FILE,
            EVALS_FILE,
            SUMMARY_FILE,
            MODEL_FILE,
            BEST_MODEL_FILE,
            TENSORBOARD_FILE,
            "config.tmp",
            "summary.tmp",
            "model.tmp",
            "best_model.tmp",
        ] {
            let p = self.path(name);
            match fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => {
                    return Err(RunError::Io {
                        path: p,
                        action: "cannot remove",
                        source,
                    });
                }
            }
        }
        for name in [
            CHECKPOINT_DIR,
            "checkpoint.tmp",
            "checkpoint.old",
            SNAPSHOTS_DIR,
        ] {
            remove_dir(&self.path(name))?;
        }
        Ok(())
    }

    /// Writes `config.toml`.
    pub fn write_config(&self, config: &RunConfig) -> Result<(), RunError> {
        write_atomic(&self.path(CONFIG_FILE), config.to_toml()?.as_bytes())
    }

    /// Reads `config.toml`.
    pub fn read_config(&self) -> Result<RunConfig, RunError> {
        RunConfig::load_recorded(&self.path(CONFIG_FILE))
    }

    fn config_crc(&self) -> Result<u32, RunError> {
        let path = self.path(CONFIG_FILE);
        let bytes = fs::read(&path).map_err(io_err("cannot read", &path))?;
        Ok(crc32fast::hash(&bytes))
    }

    /// Creates `episodes.csv` and `evals.csv` with their headers, and the TensorBoard event
    /// file when `tensorboard`.
    pub fn create_tables(&self, tensorboard: bool) -> Result<TableWriters, RunError> {
        let open = |name: &str, header: String| -> Result<BufWriter<File>, RunError> {
            let path = self.path(name);
            let mut w =
                BufWriter::new(File::create(&path).map_err(io_err("cannot create", &path))?);
            writeln!(w, "{header}").map_err(io_err("cannot write", &path))?;
            Ok(w)
        };
        let events = match tensorboard {
            true => {
                let path = self.path(TENSORBOARD_FILE);
                Some(EventWriter::create(&path, now()).map_err(io_err("cannot create", &path))?)
            }
            false => None,
        };
        Ok(TableWriters {
            episodes: open(EPISODES_FILE, header(&EPISODE_COLUMNS))?,
            evals: open(EVALS_FILE, header(&EVAL_COLUMNS))?,
            rows: (0, 0),
            events,
            dir: self.dir.clone(),
        })
    }

    /// Reopens the tables of a checkpointed run, cut back to the checkpoint's `rows`.
    pub fn reopen_tables(&self, written: Written) -> Result<TableWriters, RunError> {
        let path = self.path(TENSORBOARD_FILE);
        let events = match written.tensorboard {
            Some(bytes) => {
                Some(EventWriter::reopen(&path, bytes).map_err(io_err("cannot open", &path))?)
            }
            None => None,
        };
        Ok(TableWriters {
            episodes: truncate_csv(
                &self.path(EPISODES_FILE),
                written.episodes,
                &header(&EPISODE_COLUMNS),
            )?,
            evals: truncate_csv(
                &self.path(EVALS_FILE),
                written.evals,
                &header(&EVAL_COLUMNS),
            )?,
            rows: (written.episodes, written.evals),
            events,
            dir: self.dir.clone(),
        })
    }

    /// Writes `state` as `checkpoint/`, with the tables' row counts: built in
    /// `checkpoint.tmp/`, then swapped in by renames, so a crash at any point leaves a
    /// checkpoint that [`RunFolder::read_checkpoint`] finds.
    ///
    /// When a write fails (a full disk), the partial `checkpoint.tmp/` is removed and the
    /// previous checkpoint stays; when the swap fails, the previous one is put back if it
    /// can be. [`RunFolder::checkpoint_step`] then says which checkpoint a resume reads.
    pub fn write_checkpoint(&self, state: &TrainState, rows: Written) -> Result<(), RunError> {
        self.write_checkpoint_of(state, rows, false)
    }

    fn write_checkpoint_of(
        &self,
        state: &TrainState,
        rows: Written,
        mid_episode: bool,
    ) -> Result<(), RunError> {
        let tmp = self.path("checkpoint.tmp");
        remove_dir(&tmp)?;
        if let Err(e) = self.build_checkpoint(&tmp, state, rows, mid_episode) {
            let _ = remove_dir(&tmp);
            return Err(e);
        }
        let live = self.path(CHECKPOINT_DIR);
        let old = self.path("checkpoint.old");
        remove_dir(&old)?;
        if live.exists() {
            fs::rename(&live, &old).map_err(io_err("cannot rename", &live))?;
        }
        let swapped = failpoint("checkpoint-swapped-out")
            .and_then(|()| fs::rename(&tmp, &live))
            .map_err(io_err("cannot rename", &tmp));
        if let Err(e) = swapped {
            // The previous checkpoint back in its place, the new one dropped: what is left
            // is what a resume reads, and a kill here is recovered all the same.
            if old.exists() && fs::rename(&old, &live).is_ok() {
                let _ = remove_dir(&tmp);
            }
            return Err(e);
        }
        failpoint("checkpoint-swapped-in").map_err(io_err("cannot remove", &old))?;
        remove_dir(&old)?;
        Ok(())
    }

    /// The step of the checkpoint a resume would continue from, as
    /// [`RunFolder::read_checkpoint`] finds it (`checkpoint/`, else a complete
    /// `checkpoint.tmp/` or `checkpoint.old/`); `None` if there is none.
    pub fn checkpoint_step(&self) -> Option<u64> {
        let live = self.path(CHECKPOINT_DIR);
        if live.join("state.json").is_file() {
            let bytes = fs::read(live.join("state.json")).ok()?;
            let meta: CheckpointMeta = serde_json::from_slice(&bytes).ok()?;
            return Some(meta.step);
        }
        ["checkpoint.tmp", "checkpoint.old"]
            .iter()
            .find_map(|name| verify(&self.path(name)).ok())
            .map(|meta| meta.step)
    }

    /// The files of a checkpoint of `state`, written into `tmp` (`state.json` last).
    fn build_checkpoint(
        &self,
        tmp: &Path,
        state: &TrainState,
        rows: Written,
        mid_episode: bool,
    ) -> Result<(), RunError> {
        fs::create_dir_all(tmp).map_err(io_err("cannot create", tmp))?;
        let mut files = Vec::new();
        let mut put = |name: &str, bytes: &[u8]| -> Result<(), RunError> {
            let path = tmp.join(name);
            let mut f = File::create(&path).map_err(io_err("cannot create", &path))?;
            f.write_all(bytes).map_err(io_err("cannot write", &path))?;
            f.sync_all().map_err(io_err("cannot write", &path))?;
            files.push(FileSum {
                name: name.to_string(),
                bytes: bytes.len() as u64,
                crc32: crc32fast::hash(bytes),
            });
            Ok(())
        };
        put(
            "online.bin",
            &srdqn_nn::encode(&state.online, Some(&state.adam)),
        )?;
        put("target.bin", &srdqn_nn::encode(&state.target, None))?;
        // The replay buffer (the bulk) is streamed through LZ4 (MiniGrid views compress about
        // 10×: a checkpoint writes and holds a tenth of the buffer's memory), hashed on the way.
        let path = tmp.join(REPLAY_FILE);
        let file = File::create(&path).map_err(io_err("cannot create", &path))?;
        let hashing = Hashing {
            inner: BufWriter::with_capacity(1 << 20, file),
            crc: crc32fast::Hasher::new(),
            bytes: 0,
        };
        let mut lz4 = lz4_flex::frame::FrameEncoder::new(hashing);
        state
            .buffer
            .write_to(&mut lz4)
            .map_err(io_err("cannot write", &path))?;
        let mut w = lz4
            .finish()
            .map_err(|e| std::io::Error::other(e.to_string()))
            .map_err(io_err("cannot write", &path))?;
        w.inner.flush().map_err(io_err("cannot write", &path))?;
        w.inner
            .get_ref()
            .sync_all()
            .and_then(|()| failpoint("replay-written"))
            .map_err(io_err("cannot write", &path))?;
        files.push(FileSum {
            name: REPLAY_FILE.into(),
            bytes: w.bytes,
            crc32: w.crc.finalize(),
        });
        let meta = CheckpointMeta {
            format: CHECKPOINT_FORMAT,
            config_crc32: self.config_crc()?,
            step: state.step,
            episodes: state.episodes,
            gradient_steps: state.gradient_steps,
            epsilon_bits: state.epsilon.to_bits(),
            checkpointed: state.checkpointed,
            seconds_bits: state.seconds.to_bits(),
            pending_loss_sum_bits: state.pending_loss.0.to_bits(),
            pending_loss_count: state.pending_loss.1,
            episode_rows: rows.episodes,
            eval_rows: rows.evals,
            tensorboard_bytes: rows.tensorboard,
            mid_episode,
            files,
        };
        let json = serde_json::to_vec_pretty(&meta).expect("plain data");
        let path = tmp.join("state.json");
        let mut f = File::create(&path).map_err(io_err("cannot create", &path))?;
        f.write_all(&json).map_err(io_err("cannot write", &path))?;
        f.sync_all()
            .and_then(|()| failpoint("checkpoint-written"))
            .map_err(io_err("cannot write", &path))
    }

    /// Reads the checkpoint back into a state for `config` on an environment with `spec`,
    /// with the tables' row counts it recorded; `None` if the folder has none. Recovers from a
    /// kill during [`RunFolder::write_checkpoint`]: with no `checkpoint/`, a complete
    /// `checkpoint.tmp/` (newer) or `checkpoint.old/` is moved into place. A damaged
    /// checkpoint (a file whose length or checksum differs from `state.json`'s) or one made
    /// for another configuration is refused, naming the file.
    pub fn read_checkpoint(
        &self,
        agent: &DqnConfig,
        spec: &srdqn_env::EnvSpec,
    ) -> Result<Option<Resumed>, RunError> {
        let live = self.path(CHECKPOINT_DIR);
        if !live.join("state.json").is_file() {
            let mut recovered = false;
            for candidate in ["checkpoint.tmp", "checkpoint.old"] {
                let dir = self.path(candidate);
                if dir.join("state.json").is_file() && verify(&dir).is_ok() {
                    remove_dir(&live)?;
                    fs::rename(&dir, &live).map_err(io_err("cannot rename", &dir))?;
                    recovered = true;
                    break;
                }
            }
            if !recovered {
                return Ok(None);
            }
        }
        let meta = verify(&live)?;
        if meta.config_crc32 != self.config_crc()? {
            return Err(RunError::Checkpoint {
                path: live.join("state.json"),
                message: format!(
                    "made for another configuration than {} (it was started with other \
                     settings)",
                    self.path(CONFIG_FILE).display()
                ),
            });
        }
        let read = |name: &str| -> Result<Vec<u8>, RunError> {
            let path = live.join(name);
            fs::read(&path).map_err(io_err("cannot read", &path))
        };
        let bad = |name: &str, e: &dyn std::fmt::Display| RunError::Checkpoint {
            path: live.join(name),
            message: e.to_string(),
        };
        let net = net_config(agent, spec).map_err(|e| bad("online.bin", &e))?;
        let mut online = QNetwork::zeroed(&net).map_err(|e| bad("online.bin", &e))?;
        let mut adam = Adam::new(
            online.num_params(),
            AdamConfig {
                lr: agent.learning_rate,
                ..AdamConfig::default()
            },
        );
        srdqn_nn::decode_into(&read("online.bin")?, &mut online, Some(&mut adam))
            .map_err(|e| bad("online.bin", &e))?;
        let mut target = QNetwork::zeroed(&net).map_err(|e| bad("target.bin", &e))?;
        srdqn_nn::decode_into(&read("target.bin")?, &mut target, None)
            .map_err(|e| bad("target.bin", &e))?;
        let buffer = if meta.files.iter().any(|f| f.name == REPLAY_FILE) {
            let bytes = read(REPLAY_FILE)?;
            let mut lz4 = lz4_flex::frame::FrameDecoder::new(bytes.as_slice());
            ReplayBuffer::read_from(&mut lz4).map_err(|e| bad(REPLAY_FILE, &e))?
        } else {
            ReplayBuffer::read_from(&mut read("replay.bin")?.as_slice())
                .map_err(|e| bad("replay.bin", &e))?
        };
        let state = TrainState {
            step: meta.step,
            episodes: meta.episodes,
            gradient_steps: meta.gradient_steps,
            epsilon: f64::from_bits(meta.epsilon_bits),
            checkpointed: meta.checkpointed,
            seconds: f64::from_bits(meta.seconds_bits),
            pending_loss: (
                f64::from_bits(meta.pending_loss_sum_bits),
                meta.pending_loss_count,
            ),
            online,
            target,
            adam,
            buffer,
        };
        Ok(Some((
            state,
            Written {
                episodes: meta.episode_rows,
                evals: meta.eval_rows,
                tensorboard: meta.tensorboard_bytes,
            },
        )))
    }

    /// Writes the final files: `model.bin`; with [`KeepFinal::Full`] a checkpoint (the last one
    /// taken at an episode boundary, which a run trained further continues from; the final
    /// state, marked as taken mid-episode, when there is none); then `summary.json` (last: the
    /// run is complete once it exists). With [`KeepFinal::Model`] the checkpoint is removed.
    pub fn finish(
        &self,
        state: &TrainState,
        rows: Written,
        summary: &SummaryFile,
        keep: KeepFinal,
    ) -> Result<(), RunError> {
        write_atomic(
            &self.path(MODEL_FILE),
            &srdqn_nn::encode(&state.online, None),
        )?;
        if keep == KeepFinal::Full && !self.path(CHECKPOINT_DIR).join("state.json").is_file() {
            self.write_checkpoint_of(state, rows, true)?;
        }
        let text = serde_json::to_string_pretty(summary).expect("plain data");
        write_atomic(&self.path(SUMMARY_FILE), text.as_bytes())?;
        if keep == KeepFinal::Model {
            self.drop_checkpoint()?;
        }
        Ok(())
    }

    /// Writes `online` as `best_model.bin` (its greedy evaluation beat every earlier one).
    pub fn write_best_model(&self, online: &QNetwork) -> Result<(), RunError> {
        write_atomic(&self.path(BEST_MODEL_FILE), &srdqn_nn::encode(online, None))
    }

    /// Writes `online` as `snapshots/model_<step>_steps.bin`.
    pub fn write_snapshot(&self, step: u64, online: &QNetwork) -> Result<(), RunError> {
        let dir = self.path(SNAPSHOTS_DIR);
        fs::create_dir_all(&dir).map_err(io_err("cannot create", &dir))?;
        write_atomic(
            &dir.join(format!("model_{step}_steps.bin")),
            &srdqn_nn::encode(online, None),
        )
    }

    /// The best mean return of the evaluations in `evals.csv` (what `best_model.bin` holds),
    /// for a resumed run to go on comparing against.
    pub fn best_eval(&self) -> Result<Option<f64>, RunError> {
        let means = CsvTable::read(&self.path(EVALS_FILE))?.numbers("mean_return")?;
        Ok(means.into_iter().fold(None, |best: Option<f64>, m| {
            Some(best.map_or(m, |b| b.max(m)))
        }))
    }

    /// The returns and lengths of the last `n` episodes in `episodes.csv`, oldest first (what
    /// a resumed run's means over recent episodes start from).
    pub fn recent_episodes(&self, n: usize) -> Result<Vec<(f64, u64)>, RunError> {
        let table = CsvTable::read(&self.path(EPISODES_FILE))?;
        let (returns, lengths) = (table.numbers("return")?, table.numbers("length")?);
        let from = returns.len().saturating_sub(n);
        Ok(returns[from..]
            .iter()
            .zip(&lengths[from..])
            .map(|(&r, &l)| (r, l as u64))
            .collect())
    }

    /// Makes the run's checkpoint, if it was taken at an episode boundary, the checkpoint of
    /// `config` (the run's configuration with a larger budget): its record of `config.toml`
    /// is updated, `config.toml` rewritten and `summary.json` removed, so that the folder holds
    /// a checkpointed run of `config`. `false` when there is no such checkpoint. Stopped
    /// half-way, it is done again by calling it again.
    pub fn extend_checkpoint(&self, config: &RunConfig) -> Result<bool, RunError> {
        let live = self.path(CHECKPOINT_DIR);
        if !live.join("state.json").is_file() {
            return Ok(false);
        }
        let mut meta = verify(&live)?;
        if meta.mid_episode {
            return Ok(false);
        }
        let text = config.to_toml()?;
        let new_crc = crc32fast::hash(text.as_bytes());
        if meta.config_crc32 != self.config_crc()? && meta.config_crc32 != new_crc {
            return Err(RunError::Checkpoint {
                path: live.join("state.json"),
                message: format!(
                    "made for another configuration than {}",
                    self.path(CONFIG_FILE).display()
                ),
            });
        }
        // The checkpoint's record first: a stop after it leaves a folder this call accepts.
        meta.config_crc32 = new_crc;
        let json = serde_json::to_vec_pretty(&meta).expect("plain data");
        write_atomic(&live.join("state.json"), &json)?;
        write_atomic(&self.path(CONFIG_FILE), text.as_bytes())?;
        match fs::remove_file(self.path(SUMMARY_FILE)) {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(true),
            Err(source) => Err(RunError::Io {
                path: self.path(SUMMARY_FILE),
                action: "cannot remove",
                source,
            }),
        }
    }

    /// Removes the checkpoint folders (a complete run kept as [`KeepFinal::Model`]).
    pub fn drop_checkpoint(&self) -> Result<(), RunError> {
        for name in [CHECKPOINT_DIR, "checkpoint.tmp", "checkpoint.old"] {
            remove_dir(&self.path(name))?;
        }
        Ok(())
    }

    /// Appends `text` and a newline to `run.log`.
    pub fn log(&self, text: &str) -> Result<(), RunError> {
        append_log(&self.dir, text)
    }
}

/// Appends `text` and a newline to `dir/run.log` without taking the folder's lock (a
/// sweep's note that a run failed, after the run let go of its folder).
pub fn append_log(dir: &Path, text: &str) -> Result<(), RunError> {
    fs::create_dir_all(dir).map_err(io_err("cannot create", dir))?;
    let path = dir.join(LOG_FILE);
    let mut f = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(io_err("cannot open", &path))?;
    writeln!(f, "{text}").map_err(io_err("cannot write", &path))
}

/// `summary.json`, its fields in the order `docs/run-folder.md` lists them. A struct rather
/// than a `json!` map: a map's key order depends on whether some crate of the build turned on
/// serde_json's `preserve_order` (the Python package's build does), so `srdqn train` and
/// `srdqn.train` wrote their keys in different orders.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SummaryFile {
    /// Env steps done.
    pub steps: u64,
    /// Episodes ended.
    pub episodes: u64,
    /// Gradient steps taken.
    pub gradient_steps: u64,
    /// Seconds of training over every piece of a resumed run (timing).
    pub seconds: f64,
    /// `steps / seconds` (timing).
    pub steps_per_second: f64,
    /// Seconds of the last piece, until its final files (timing).
    pub wall_seconds: f64,
    /// The last greedy evaluation's mean return.
    pub final_eval_mean_return: Option<f64>,
    /// The last greedy evaluation's success rate.
    pub final_eval_success_rate: Option<f64>,
    /// The last greedy evaluation's mean discounted return.
    pub final_eval_mean_discounted_return: Option<f64>,
    /// The run's γ.
    pub gamma: f64,
    /// `SR-DQN`, `RM-DQN` or `DQN`.
    pub method: String,
}

/// The `summary.json` of a finished run.
pub fn summary_json(summary: &Summary, wall_seconds: f64, config: &RunConfig) -> SummaryFile {
    let final_eval = summary.final_eval.as_ref();
    SummaryFile {
        steps: summary.steps,
        episodes: summary.episodes,
        gradient_steps: summary.gradient_steps,
        seconds: summary.seconds,
        steps_per_second: summary.steps as f64 / summary.seconds.max(1e-9),
        wall_seconds,
        final_eval_mean_return: final_eval.map(|e| e.mean_return),
        final_eval_success_rate: final_eval.map(|e| e.success_rate),
        final_eval_mean_discounted_return: final_eval.map(|e| e.mean_discounted_return),
        gamma: config.agent.gamma,
        method: config.method().to_string(),
    }
}

/// Checks every file of the checkpoint folder `dir` against its `state.json`.
fn verify(dir: &Path) -> Result<CheckpointMeta, RunError> {
    let path = dir.join("state.json");
    let bytes = fs::read(&path).map_err(io_err("cannot read", &path))?;
    let meta: CheckpointMeta =
        serde_json::from_slice(&bytes).map_err(|e| RunError::Checkpoint {
            path: path.clone(),
            message: format!("not a checkpoint of this version ({e})"),
        })?;
    if meta.format != CHECKPOINT_FORMAT && meta.format != 2 {
        return Err(RunError::Checkpoint {
            path,
            message: format!(
                "format {} (this srdqn reads {CHECKPOINT_FORMAT})",
                meta.format
            ),
        });
    }
    for f in &meta.files {
        let p = dir.join(&f.name);
        let data = fs::read(&p).map_err(io_err("cannot read", &p))?;
        if data.len() as u64 != f.bytes || crc32fast::hash(&data) != f.crc32 {
            return Err(RunError::Checkpoint {
                path: p,
                message: format!(
                    "damaged: {} bytes with CRC-32 {:08x}, state.json recorded {} bytes with \
                     {:08x}",
                    data.len(),
                    crc32fast::hash(&data),
                    f.bytes,
                    f.crc32
                ),
            });
        }
    }
    Ok(meta)
}

fn remove_dir(path: &Path) -> Result<(), RunError> {
    match fs::remove_dir_all(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(RunError::Io {
            path: path.to_path_buf(),
            action: "cannot remove",
            source,
        }),
    }
}

/// Testing aid (fault injection): with `SRDQN_FAILPOINT=<name>:<n>` in the environment the
/// process aborts the `n`-th time (default 1, counted over all threads) it passes the point
/// called `name`, as a kill would stop it: no destructor, no flush; with
/// `SRDQN_FAILPOINT=<name>:<n>:error` the operation there fails instead, as a full disk or a
/// refused rename would (the caller reports it with the file's path). Points: `episode`
/// (after an episode row is buffered), `replay-written` (the checkpoint's buffer written),
/// `checkpoint-written` (the new checkpoint complete in `checkpoint.tmp/`),
/// `checkpoint-swapped-out` (the old one moved to `checkpoint.old/`, before the new one is
/// renamed in: with `error`, that rename fails), `checkpoint-swapped-in` (the new one in
/// place, the old not yet removed).
pub fn failpoint(name: &str) -> std::io::Result<()> {
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicU64, Ordering};
    static ARMED: OnceLock<Option<(String, u64, bool)>> = OnceLock::new();
    static HITS: AtomicU64 = AtomicU64::new(0);
    let armed = ARMED.get_or_init(|| {
        let v = std::env::var("SRDQN_FAILPOINT").ok()?;
        let mut parts = v.split(':');
        let point = parts.next()?.to_string();
        let n = parts.next().map_or(Some(1), |n| n.parse().ok())?;
        let error = parts.next() == Some("error");
        Some((point, n, error))
    });
    if let Some((point, n, error)) = armed
        && point == name
        && HITS.fetch_add(1, Ordering::SeqCst) + 1 == *n
    {
        if !*error {
            std::process::abort();
        }
        return Err(std::io::Error::other(format!(
            "injected failure at {name} (SRDQN_FAILPOINT)"
        )));
    }
    Ok(())
}

/// Keeps the header and the first `rows` lines of a CSV file (dropping anything after, such
/// as a half-written line), and opens it for appending.
fn truncate_csv(path: &Path, rows: u64, header: &str) -> Result<BufWriter<File>, RunError> {
    let text = fs::read_to_string(path).map_err(io_err("cannot read", path))?;
    if text.lines().next() != Some(header) {
        // Rows of this version appended under another header would misread every column.
        return Err(RunError::Checkpoint {
            path: path.to_path_buf(),
            message: format!("has columns other than this version's ({header})"),
        });
    }
    let kept: Vec<&str> = text.split_inclusive('\n').take(rows as usize + 1).collect();
    if kept.len() != rows as usize + 1 || !kept.last().is_some_and(|l| l.ends_with('\n')) {
        return Err(RunError::Checkpoint {
            path: path.to_path_buf(),
            message: format!(
                "has {} complete rows, fewer than the checkpoint's {rows}",
                kept.len().saturating_sub(1)
            ),
        });
    }
    write_atomic(path, kept.concat().as_bytes())?;
    let file = fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(io_err("cannot open", path))?;
    Ok(BufWriter::new(file))
}

/// The two tables of a run being written, their row counts, and the TensorBoard events.
pub struct TableWriters {
    episodes: BufWriter<File>,
    evals: BufWriter<File>,
    rows: (u64, u64),
    events: Option<EventWriter>,
    dir: PathBuf,
}

/// Seconds since the Unix epoch (TensorBoard's wall time).
fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

impl TableWriters {
    /// Appends a training episode.
    pub fn episode(&mut self, row: &EpisodeRow) -> Result<(), RunError> {
        writeln!(self.episodes, "{}", episode_line(row))
            .map_err(io_err("cannot write", &self.dir.join(EPISODES_FILE)))?;
        self.rows.0 += 1;
        failpoint("episode").map_err(io_err("cannot write", &self.dir.join(EPISODES_FILE)))?;
        Ok(())
    }

    /// Appends an evaluation (and flushes both tables, so a reader sees the run's progress).
    pub fn evaluation(&mut self, row: &EvalRow) -> Result<(), RunError> {
        writeln!(self.evals, "{}", eval_line(row))
            .map_err(io_err("cannot write", &self.dir.join(EVALS_FILE)))?;
        self.rows.1 += 1;
        self.flush()
    }

    /// TensorBoard scalars at `step` (nothing when the run writes no event file).
    pub fn scalars(&mut self, step: u64, values: &[(&str, f64)]) -> Result<(), RunError> {
        let Some(events) = &mut self.events else {
            return Ok(());
        };
        let wall_time = now();
        for (tag, value) in values {
            events
                .scalar(tag, step, *value as f32, wall_time)
                .map_err(|source| RunError::Io {
                    path: events.path().to_path_buf(),
                    action: "cannot write",
                    source,
                })?;
        }
        Ok(())
    }

    /// Flushes both tables (and the events).
    pub fn flush(&mut self) -> Result<(), RunError> {
        self.episodes
            .flush()
            .map_err(io_err("cannot write", &self.dir.join(EPISODES_FILE)))?;
        self.evals
            .flush()
            .map_err(io_err("cannot write", &self.dir.join(EVALS_FILE)))?;
        if let Some(events) = &mut self.events {
            let path = events.path().to_path_buf();
            events.flush().map_err(io_err("cannot write", &path))?;
        }
        Ok(())
    }

    /// What has been written so far.
    pub fn rows(&self) -> Written {
        Written {
            episodes: self.rows.0,
            evals: self.rows.1,
            tensorboard: self.events.as_ref().map(EventWriter::bytes),
        }
    }
}

/// A writer that hashes what passes through it.
struct Hashing<W: Write> {
    inner: W,
    crc: crc32fast::Hasher,
    bytes: u64,
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.crc.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

//! Archived runs: a complete run folder condensed to what reports read, small enough to keep in
//! a repository, so a reproduction can go on in another sitting on a machine that kept nothing
//! else.
//!
//! An archived folder holds the run's `config.toml`, `summary.json` and `evals.csv` as they
//! are, and an `episodes.csv` condensed to [`ARCHIVE_BINS`] rows: the training episodes
//! grouped by the bin of the run's env steps in which they ended (bin `j` holds the episodes
//! ending in steps `(j·T/B, (j+1)·T/B]` of a run of `T` steps), each row the bin's last end
//! step, its number of episodes ([`WEIGHT_COLUMN`]), the means of `return`,
//! `discounted_return` and `length`, and the sum of `advisor_ms`. Every tenth of a run whose
//! steps divide by `B` is a union of whole bins, so the report's statistics of an archived run
//! (means per tenth, advisor time) are those of the full run; its curves are drawn from the
//! bins. No model, no checkpoint: an archived run is complete for sweeps (they skip it) and
//! reports, not for evaluation.

use std::fs;
use std::path::{Path, PathBuf};

use crate::RunError;
use crate::folder::{
    CONFIG_FILE, CsvTable, EPISODES_FILE, EVALS_FILE, SUMMARY_FILE, io_err, write_atomic,
};

/// Rows of an archived run's condensed `episodes.csv`.
pub const ARCHIVE_BINS: u64 = 200;

/// The column of a condensed `episodes.csv` that counts the episodes of each row.
pub const WEIGHT_COLUMN: &str = "episodes";

/// The condensed table's columns, in order.
pub const ARCHIVE_COLUMNS: [&str; 6] = [
    "step",
    WEIGHT_COLUMN,
    "return",
    "discounted_return",
    "length",
    "advisor_ms",
];

/// The condensed `episodes.csv` of a run of `steps` env steps, from its full table.
pub fn condense_episodes(text: &str, steps: u64, path: &Path) -> Result<String, RunError> {
    let table = CsvTable::parse(text, path);
    if table.has(WEIGHT_COLUMN) {
        return Err(RunError::config(format!(
            "{}: already condensed (it has an `{WEIGHT_COLUMN}` column)",
            path.display()
        )));
    }
    let step = table.numbers("step")?;
    let (ret, disc, len) = (
        table.numbers("return")?,
        table.numbers("discounted_return")?,
        table.numbers("length")?,
    );
    let advisor_ms = table.numbers("advisor_ms").ok();
    // Per bin: last end step, count, sums of return, discounted return, length, advisor ms.
    let bins = ARCHIVE_BINS as usize;
    let mut acc = vec![(0u64, 0u64, 0.0f64, 0.0f64, 0.0f64, 0.0f64); bins];
    let total = steps.max(1);
    for i in 0..step.len() {
        let end = step[i] as u64;
        let bin = ((end.max(1) - 1).min(total - 1) * ARCHIVE_BINS / total) as usize;
        let a = &mut acc[bin];
        a.0 = a.0.max(end);
        a.1 += 1;
        a.2 += ret[i];
        a.3 += disc[i];
        a.4 += len[i];
        // An empty cell (no time recorded) adds nothing, as in the report's sum.
        if let Some(ms) = advisor_ms.as_ref().filter(|ms| ms[i].is_finite()) {
            a.5 += ms[i];
        }
    }
    let mut out = ARCHIVE_COLUMNS.join(",");
    out.push('\n');
    for &(step, n, ret, disc, len, adv) in acc.iter().filter(|a| a.1 > 0) {
        let k = n as f64;
        out.push_str(&format!(
            "{step},{n},{},{},{},{adv}\n",
            ret / k,
            disc / k,
            len / k
        ));
    }
    Ok(out)
}

/// Archives the complete run in `src` into `dst` (created; files there replaced atomically).
pub fn archive_run(src: &Path, dst: &Path) -> Result<(), RunError> {
    let summary_path = src.join(SUMMARY_FILE);
    let summary = fs::read(&summary_path).map_err(io_err("cannot read", &summary_path))?;
    let steps = serde_json::from_slice::<serde_json::Value>(&summary)
        .ok()
        .and_then(|s| s["steps"].as_u64())
        .ok_or_else(|| RunError::config(format!("{}: no `steps`", summary_path.display())))?;
    let episodes_path = src.join(EPISODES_FILE);
    let episodes =
        fs::read_to_string(&episodes_path).map_err(io_err("cannot read", &episodes_path))?;
    let condensed = condense_episodes(&episodes, steps, &episodes_path)?;
    fs::create_dir_all(dst).map_err(io_err("cannot create", dst))?;
    for name in [CONFIG_FILE, EVALS_FILE] {
        let from = src.join(name);
        let bytes = fs::read(&from).map_err(io_err("cannot read", &from))?;
        write_atomic(&dst.join(name), &bytes)?;
    }
    write_atomic(&dst.join(EPISODES_FILE), condensed.as_bytes())?;
    // Last, as in a run folder: a folder with summary.json is complete.
    write_atomic(&dst.join(SUMMARY_FILE), &summary)
}

/// Archives every complete run in `dirs` (folders under `root`) into the same place under
/// `out`; returns the archived folders. Runs archived before and unchanged since (the same
/// `summary.json`) are left as they are.
pub fn archive_runs(root: &Path, dirs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, RunError> {
    let mut written = Vec::new();
    for dir in dirs {
        if !dir.join(SUMMARY_FILE).is_file() {
            continue;
        }
        let relative = dir.strip_prefix(root).map_err(|_| {
            RunError::config(format!(
                "{} is not inside {}",
                dir.display(),
                root.display()
            ))
        })?;
        let dst = out.join(relative);
        let same = fs::read(dst.join(SUMMARY_FILE)).ok() == fs::read(dir.join(SUMMARY_FILE)).ok();
        if !same || !dst.join(EPISODES_FILE).is_file() {
            archive_run(dir, &dst)?;
        }
        written.push(dst);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condensing_keeps_counts_means_and_sums_per_bin() {
        // A 400-step run: bins of 2 steps. Episodes ending at 1, 2 (bin 0), 3 (bin 1), 400.
        let text = "step,episode,return,discounted_return,length,advisor_ms,wall_time\n\
                    1,1,1,0.5,1,0.25,0.1\n2,2,0,0,1,0.5,0.2\n3,3,1,1,1,,0.3\n400,4,0.5,0.25,397,1,0.4\n";
        let out = condense_episodes(text, 400, Path::new("e.csv")).unwrap();
        let rows: Vec<&str> = out.lines().collect();
        assert_eq!(rows[0], ARCHIVE_COLUMNS.join(","));
        assert_eq!(rows[1], "2,2,0.5,0.25,1,0.75");
        assert_eq!(rows[2], "3,1,1,1,1,0");
        assert_eq!(rows[3], "400,1,0.5,0.25,397,1");
        assert_eq!(rows.len(), 4);
        assert!(condense_episodes(&out, 400, Path::new("e.csv")).is_err());
        let bad = "step,return,discounted_return,length\n1,x,0,1\n";
        let err = condense_episodes(bad, 10, Path::new("e.csv")).unwrap_err();
        assert!(err.to_string().contains("e.csv:2"), "{err}");
    }
}

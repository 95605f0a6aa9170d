//! Curve arguments of the command line: `LABEL=PATH[,PATH...]` with a `DIR/PREFIX*` shorthand.

use std::fs;
use std::path::{Path, PathBuf};

use crate::PlotError;

/// A parsed curve argument: a label and the run paths it names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CurveSpec {
    /// The label, everything before the first `=`.
    pub label: String,
    /// The run folders or CSV files, in the order given (prefix matches sorted by name).
    pub paths: Vec<PathBuf>,
}

impl CurveSpec {
    /// Parses `LABEL=PATH[,PATH...]`. A path ending in `*`, `DIR/PREFIX*`, stands for every run
    /// in `DIR` whose name starts with `PREFIX`: each folder holding an `evals.csv` and each
    /// `.csv` file, sorted by name (other files such as logs, and folders of runs that have not
    /// written `evals.csv` yet, are skipped). `*` anywhere else is an error, as is a prefix that
    /// matches nothing.
    pub fn parse(arg: &str) -> Result<CurveSpec, PlotError> {
        let err = |message: String| PlotError::Spec {
            spec: arg.to_string(),
            message,
        };
        let Some((label, list)) = arg.split_once('=') else {
            return Err(err("expected LABEL=PATH[,PATH...]".into()));
        };
        if label.trim().is_empty() {
            return Err(err("empty label before '='".into()));
        }
        let mut paths = Vec::new();
        for item in list.split(',') {
            if item.is_empty() {
                return Err(err("empty path (stray comma?)".into()));
            }
            match item.strip_suffix('*') {
                Some(pattern) if !pattern.contains('*') => {
                    let matched = expand_prefix(pattern).map_err(err)?;
                    paths.extend(matched);
                }
                _ if item.contains('*') => {
                    return Err(err(format!(
                        "{item:?}: '*' is only understood at the end, as DIR/PREFIX*"
                    )));
                }
                _ => paths.push(PathBuf::from(item)),
            }
        }
        Ok(CurveSpec {
            label: label.to_string(),
            paths,
        })
    }
}

/// The runs in `DIR` whose names start with `PREFIX`, for the pattern `DIR/PREFIX` (the `*`
/// already removed); a pattern ending in `/` means every run in that folder.
fn expand_prefix(pattern: &str) -> Result<Vec<PathBuf>, String> {
    let (dir, prefix) = match pattern.rfind('/') {
        Some(i) => (&pattern[..=i], &pattern[i + 1..]),
        None => ("", pattern),
    };
    let dir_path = if dir.is_empty() {
        Path::new(".")
    } else {
        Path::new(dir)
    };
    let entries =
        fs::read_dir(dir_path).map_err(|e| format!("cannot list {}: {e}", dir_path.display()))?;
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot list {}: {e}", dir_path.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if !name.starts_with(prefix) {
            continue;
        }
        let path = Path::new(dir).join(name);
        let is_run = if path.is_dir() {
            path.join("evals.csv").is_file()
        } else {
            path.is_file() && name.ends_with(".csv")
        };
        if is_run {
            found.push(path);
        }
    }
    if found.is_empty() {
        return Err(format!(
            "no run folder (with evals.csv) or .csv file in {} starts with {prefix:?}",
            dir_path.display()
        ));
    }
    found.sort();
    Ok(found)
}

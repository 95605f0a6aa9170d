//! Curve arguments of the command line: `LABEL=PATH[,PATH...]`, each path perhaps a pattern
//! with `*` (`runs/x/srdqn/*/seed*`).

use std::fs;
use std::path::{Path, PathBuf};

use crate::PlotError;

/// A parsed curve argument: a label and the run paths it names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CurveSpec {
    /// The label, everything before the first `=`.
    pub label: String,
    /// The run folders or CSV files, in the order given (a pattern's matches sorted by path).
    pub paths: Vec<PathBuf>,
}

impl CurveSpec {
    /// Parses `LABEL=PATH[,PATH...]`. A path with `*` is a pattern, as a shell's: `*` stands
    /// for any run of characters within one component of the path (never a `/`), in as many
    /// components as it likes, e.g. `runs/x/srdqn/*/seed*` or `DIR/PREFIX*`. Its matches are
    /// the runs it names: each folder holding an `evals.csv` and each `.csv` file, sorted by
    /// path (other files such as logs, folders of runs that have not written `evals.csv` yet,
    /// and names starting with `.` unless the pattern's component does, are skipped). A
    /// pattern that matches no run is an error.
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
            if item.contains('*') {
                paths.extend(expand(item).map_err(err)?);
            } else {
                paths.push(PathBuf::from(item));
            }
        }
        Ok(CurveSpec {
            label: label.to_string(),
            paths,
        })
    }
}

/// The runs a pattern names, sorted by path: its components are matched one by one, those
/// before the last against folders, the last against runs.
fn expand(pattern: &str) -> Result<Vec<PathBuf>, String> {
    let absolute = pattern.starts_with('/');
    let parts: Vec<&str> = pattern.split('/').filter(|p| !p.is_empty()).collect();
    let Some((last, dirs)) = parts.split_last() else {
        return Err(format!("{pattern:?}: a pattern needs a name to match"));
    };
    let mut found = vec![PathBuf::from(if absolute { "/" } else { "" })];
    for part in dirs {
        let mut next = Vec::new();
        for dir in &found {
            if part.contains('*') {
                for name in matching(dir, part)? {
                    let path = dir.join(name);
                    if path.is_dir() {
                        next.push(path);
                    }
                }
            } else {
                next.push(dir.join(part));
            }
        }
        found = next;
    }
    let mut runs = Vec::new();
    for dir in &found {
        let names = if last.contains('*') {
            matching(dir, last)?
        } else {
            vec![(*last).to_string()]
        };
        for name in names {
            let path = dir.join(&name);
            let is_run = if path.is_dir() {
                path.join("evals.csv").is_file()
            } else {
                path.is_file() && name.ends_with(".csv")
            };
            if is_run {
                runs.push(path);
            }
        }
    }
    if runs.is_empty() {
        return Err(format!(
            "{pattern:?} matches no run folder (with evals.csv) or .csv file"
        ));
    }
    runs.sort();
    Ok(runs)
}

/// The names in `dir` (the current folder when empty) that `part` matches, sorted. A folder
/// that cannot be listed because it does not exist matches nothing (another branch of the
/// pattern may match); any other listing error is reported.
fn matching(dir: &Path, part: &str) -> Result<Vec<String>, String> {
    let listed = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let entries = match fs::read_dir(listed) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("cannot list {}: {e}", listed.display())),
    };
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot list {}: {e}", listed.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if (!name.starts_with('.') || part.starts_with('.')) && glob_match(part, name) {
            names.push(name.to_string());
        }
    }
    names.sort();
    Ok(names)
}

/// Whether `name` matches `pattern`, where `*` stands for any run of characters.
fn glob_match(pattern: &str, name: &str) -> bool {
    let mut pieces = pattern.split('*');
    let first = pieces.next().unwrap_or("");
    let Some(mut rest) = name.strip_prefix(first) else {
        return false;
    };
    let pieces: Vec<&str> = pieces.collect();
    let Some((last, middle)) = pieces.split_last() else {
        return rest.is_empty(); // no `*` at all
    };
    for piece in middle {
        match rest.find(piece) {
            Some(i) => rest = &rest[i + piece.len()..],
            None => return false,
        }
    }
    rest.len() >= last.len() && rest.ends_with(last)
}

#[cfg(test)]
mod tests {
    use super::glob_match;

    #[test]
    fn stars_match_any_run_of_characters() {
        for (pattern, name, expected) in [
            ("seed*", "seed0", true),
            ("seed*", "seed", true),
            ("seed*", "xseed0", false),
            ("*", "anything", true),
            ("*seed0", "dqn-seed0", true),
            ("*seed0", "dqn-seed01", false),
            ("a*b*c", "abc", true),
            ("a*b*c", "a-b-b-c", true),
            ("a*b*c", "a-c-b", false),
            ("ab*ba", "aba", false),
            ("plain", "plain", true),
            ("plain", "plain2", false),
        ] {
            assert_eq!(glob_match(pattern, name), expected, "{pattern} {name}");
        }
    }
}

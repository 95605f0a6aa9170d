//! Reading runs: `srdqn train` run folders and SB3 evaluation CSV files.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::PlotError;

// The run-folder format is documented in `srdqn_run::folder` (and docs/run-folder.md): this
// crate reads its tables by column name and copies no header, so appended columns are fine.

/// One greedy evaluation: the mean return of the evaluation episodes after `step` env steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalPoint {
    /// Env steps of training done before the evaluation.
    pub step: u64,
    /// Mean (undiscounted) return of the greedy evaluation episodes.
    pub mean_return: f64,
}

/// One training episode: its return and the env step at which it ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodePoint {
    /// Env steps done when the episode ended.
    pub step: u64,
    /// The episode's (undiscounted) return.
    pub episode_return: f64,
    /// The episode's discounted return (the run's γ); `None` in files without the column.
    pub discounted_return: Option<f64>,
    /// How many episodes the row stands for: 1, or in an archived run's condensed table (its
    /// `episodes` column) the count whose means the row holds.
    pub weight: f64,
}

/// One training run (one seed): its evaluations and, where known, its training episodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The folder or file the run was read from.
    pub source: PathBuf,
    /// Greedy evaluations in file order.
    pub evals: Vec<EvalPoint>,
    /// Training episodes in file order; empty for an SB3 evaluation CSV.
    pub episodes: Vec<EpisodePoint>,
}

impl Run {
    /// Reads a run: a folder written by `srdqn train` (`evals.csv`, and `episodes.csv` when it
    /// exists), or a CSV file of evaluations (an SB3 evaluation CSV, or an `evals.csv` itself).
    ///
    /// Columns are found by name in the header (`step` and `mean_return`; `step` and `return` in
    /// `episodes.csv`), so extra columns and empty cells elsewhere are fine. A last line with no
    /// newline is taken as still being written by a running training and is skipped.
    pub fn load(path: &Path) -> Result<Run, PlotError> {
        let meta = fs::metadata(path).map_err(|source| PlotError::Io {
            path: path.to_path_buf(),
            action: "cannot read run",
            source,
        })?;
        if meta.is_dir() {
            let evals_path = path.join("evals.csv");
            if !evals_path.is_file() {
                return Err(PlotError::NotARun {
                    path: path.to_path_buf(),
                    message: "folder has no evals.csv (not a run folder of `srdqn train`)".into(),
                });
            }
            let evals = read_evals(&evals_path)?;
            let episodes_path = path.join("episodes.csv");
            let episodes = match fs::read_to_string(&episodes_path) {
                Ok(text) => parse_episodes(&episodes_path, &text)?,
                Err(e) if e.kind() == io::ErrorKind::NotFound => Vec::new(),
                Err(source) => {
                    return Err(PlotError::Io {
                        path: episodes_path,
                        action: "cannot read",
                        source,
                    });
                }
            };
            Ok(Run {
                source: path.to_path_buf(),
                evals,
                episodes,
            })
        } else {
            Ok(Run {
                source: path.to_path_buf(),
                evals: read_evals(path)?,
                episodes: Vec::new(),
            })
        }
    }
}

fn read_evals(path: &Path) -> Result<Vec<EvalPoint>, PlotError> {
    let text = fs::read_to_string(path).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        action: "cannot read",
        source,
    })?;
    parse_evals(path, &text)
}

/// Parses an evaluation table (`evals.csv` or an SB3 evaluation CSV); `path` names it in errors.
pub fn parse_evals(path: &Path, text: &str) -> Result<Vec<EvalPoint>, PlotError> {
    let table = Table::parse(path, text, &["step", "mean_return"], || {
        "not an evaluation CSV: expected a header with the columns step and mean_return \
         (a run folder's evals.csv, or the CSV of bench/sb3_dqn.py)"
            .to_string()
    })?;
    table
        .rows()
        .map(|row| {
            let row = row?;
            Ok(EvalPoint {
                step: row.step(0)?,
                mean_return: row.number(1)?,
            })
        })
        .collect()
}

/// Parses an `episodes.csv` of `srdqn train`; `path` names it in errors.
pub fn parse_episodes(path: &Path, text: &str) -> Result<Vec<EpisodePoint>, PlotError> {
    // The discounted return is read when the file has the column (every srdqn episodes.csv).
    let has_discounted = text
        .lines()
        .next()
        .is_some_and(|h| h.split(',').any(|c| c.trim() == "discounted_return"));
    let has_weight = text
        .lines()
        .next()
        .is_some_and(|h| h.split(',').any(|c| c.trim() == "episodes"));
    let mut columns = vec!["step", "return"];
    if has_discounted {
        columns.push("discounted_return");
    }
    if has_weight {
        columns.push("episodes");
    }
    let table = Table::parse(path, text, &columns, || {
        "not an episodes.csv: expected a header with columns step and return".to_string()
    })?;
    table
        .rows()
        .map(|row| {
            let row = row?;
            Ok(EpisodePoint {
                step: row.step(0)?,
                episode_return: row.number(1)?,
                discounted_return: if has_discounted {
                    Some(row.number(2)?)
                } else {
                    None
                },
                weight: if has_weight {
                    row.number(columns.len() - 1)?
                } else {
                    1.0
                },
            })
        })
        .collect()
}

/// A comma-separated table with a header line; the wanted columns are looked up by name.
struct Table<'a> {
    path: &'a Path,
    header: Vec<&'a str>,
    /// Index in the header of each wanted column.
    wanted: Vec<usize>,
    /// Data lines: 1-based line number and text.
    lines: Vec<(usize, &'a str)>,
}

impl<'a> Table<'a> {
    fn parse(
        path: &'a Path,
        text: &'a str,
        columns: &[&str],
        unknown: impl Fn() -> String,
    ) -> Result<Table<'a>, PlotError> {
        let mut lines: Vec<(usize, &str)> = text
            .split_inclusive('\n')
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .collect();
        // A running training may be half-way through writing its last line.
        if lines.len() > 1 && lines.last().is_some_and(|(_, l)| !l.ends_with('\n')) {
            lines.pop();
        }
        let mut lines = lines
            .into_iter()
            .map(|(n, l)| (n, l.trim_end_matches(['\n', '\r'])));
        let Some((_, header_line)) = lines.next() else {
            return Err(PlotError::Header {
                path: path.to_path_buf(),
                message: format!("empty file; {}", unknown()),
            });
        };
        let header: Vec<&str> = header_line
            .trim_start_matches('\u{feff}')
            .split(',')
            .map(str::trim)
            .collect();
        let mut wanted = Vec::with_capacity(columns.len());
        for column in columns {
            match header.iter().position(|h| h == column) {
                Some(i) => wanted.push(i),
                None => {
                    return Err(PlotError::Header {
                        path: path.to_path_buf(),
                        message: format!(
                            "no column {column:?} in header {header_line:?}; {}",
                            unknown()
                        ),
                    });
                }
            }
        }
        Ok(Table {
            path,
            header,
            wanted,
            lines: lines.filter(|(_, l)| !l.trim().is_empty()).collect(),
        })
    }

    fn rows(&self) -> impl Iterator<Item = Result<Row<'_>, PlotError>> {
        self.lines.iter().map(|&(line, text)| {
            let fields: Vec<&str> = text.split(',').map(str::trim).collect();
            if fields.len() != self.header.len() {
                return Err(PlotError::FieldCount {
                    path: self.path.to_path_buf(),
                    line,
                    expected: self.header.len(),
                    found: fields.len(),
                });
            }
            Ok(Row {
                table: self,
                line,
                fields,
            })
        })
    }
}

struct Row<'t> {
    table: &'t Table<'t>,
    line: usize,
    fields: Vec<&'t str>,
}

impl Row<'_> {
    fn error(&self, wanted_index: usize, wanted: &'static str) -> PlotError {
        let column = self.table.wanted[wanted_index];
        PlotError::Field {
            path: self.table.path.to_path_buf(),
            line: self.line,
            column: column + 1,
            name: self.table.header[column].to_string(),
            value: self.fields[column].to_string(),
            wanted,
        }
    }

    /// The wanted column `i` as an env step count; "20000.0" is accepted as 20000.
    fn step(&self, i: usize) -> Result<u64, PlotError> {
        let cell = self.fields[self.table.wanted[i]];
        if let Ok(v) = cell.parse::<u64>() {
            return Ok(v);
        }
        match cell.parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(53) => {
                Ok(v as u64)
            }
            _ => Err(self.error(i, "a non-negative whole number of env steps")),
        }
    }

    /// The wanted column `i` as a finite number.
    fn number(&self, i: usize) -> Result<f64, PlotError> {
        match self.fields[self.table.wanted[i]].parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(i, "a finite number")),
        }
    }
}

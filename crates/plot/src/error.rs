//! The one error type of the crate.

use std::path::PathBuf;

/// Why a run could not be read or a chart could not be drawn.
///
/// Errors about input name the file and, for CSV content, the 1-based line (and column).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A file or folder could not be read or written.
    #[error("{}: {action}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done, e.g. "cannot read".
        action: &'static str,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The first line of a CSV file is not a header this crate knows.
    #[error("{}:1: {message}", path.display())]
    Header {
        /// The CSV file.
        path: PathBuf,
        /// What is wrong with the header.
        message: String,
    },
    /// A data line has more or fewer fields than the header.
    #[error("{}:{line}: {found} fields, the header has {expected}", path.display())]
    FieldCount {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Number of header columns.
        expected: usize,
        /// Number of fields on the line.
        found: usize,
    },
    /// A cell is not the number its column needs.
    #[error("{}:{line}:{column}: {name} {value:?} is not {wanted}", path.display())]
    Field {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
        /// The column's name in the header.
        name: String,
        /// The cell as written.
        value: String,
        /// What the column needs, e.g. "a finite number".
        wanted: &'static str,
    },
    /// A path is neither a run folder (with `evals.csv`) nor an evaluation CSV file.
    #[error("{}: {message}", path.display())]
    NotARun {
        /// The path given.
        path: PathBuf,
        /// Why it is not a run.
        message: String,
    },
    /// A curve argument `LABEL=PATH[,PATH...]` is malformed or matches nothing.
    #[error("curve {spec:?}: {message}")]
    Spec {
        /// The argument as given.
        spec: String,
        /// What is wrong with it.
        message: String,
    },
    /// No curve has a single point for the chart.
    #[error("{}: no curve has data for the {metric} chart", path.display())]
    NoData {
        /// The chart that was to be written.
        path: PathBuf,
        /// The metric, "eval" or "train".
        metric: &'static str,
    },
    /// The chart options cannot be drawn (size, extension).
    #[error("{}: {message}", path.display())]
    Options {
        /// The chart that was to be written.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// plotters failed while drawing or encoding.
    #[error("{}: drawing failed: {message}", path.display())]
    Draw {
        /// The chart that was to be written.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

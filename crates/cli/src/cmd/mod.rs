//! One module per subcommand.

pub mod env;
pub mod eval;
pub mod explain;
pub mod export;
pub mod induce;
pub mod overhead;
pub mod plot;
pub mod reason;
pub mod report;
pub mod reproduce;
pub mod summary;
pub mod sweep;
pub mod train;

/// Exit code for bad input (files, arguments), as clingo and sysexits' `EX_DATAERR`.
pub const EXIT_INPUT_ERROR: u8 = 65;

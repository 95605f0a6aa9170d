//! The advisor's error type.

use srdqn_asp::QueryError;

/// Why an advisor could not be built or consulted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AdvisorError {
    /// A rule file is invalid (the message names file, line and column).
    #[error("{0}")]
    Rules(#[from] srdqn_asp::Error),
    /// A query was refused.
    #[error("query: {0}")]
    Query(#[from] QueryError),
    /// A setting is out of range or does not fit the environment.
    #[error("{0}")]
    Config(String),
}

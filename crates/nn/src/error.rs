//! The crate's error type.

/// Everything that can go wrong in this crate. Bad input is reported, never panicked on.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NnError {
    /// A network configuration is not usable (zero sizes, wrong image shape, ...).
    #[error("invalid network config: {0}")]
    InvalidConfig(String),
    /// A slice passed to a method has the wrong length.
    #[error("length mismatch for `{what}`: expected {expected}, got {got}")]
    Length {
        /// The argument that has the wrong length.
        what: &'static str,
        /// The length that was expected.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// An observation value is above the largest a one-hot input has room for.
    #[error(
        "observation entry {entry} at batch row {row} is {value}, above its largest value {high} of the one-hot input"
    )]
    InputOutOfRange {
        /// Batch row of the bad observation.
        row: usize,
        /// The entry of the observation.
        entry: usize,
        /// The value given.
        value: u8,
        /// The largest value the entry may take.
        high: u8,
    },
    /// An action index is not below the number of actions.
    #[error("action {action} at batch row {row} is out of range (n_actions = {n_actions})")]
    ActionOutOfRange {
        /// Batch row of the bad action.
        row: usize,
        /// The action given.
        action: usize,
        /// The number of actions of the network.
        n_actions: usize,
    },
    /// A network cannot be exported as asked ([`crate::export::export`]: a layout that has
    /// no module for one of its layers), or tensors cannot be written
    /// ([`crate::export::safetensors`]).
    #[error("cannot export: {0}")]
    Export(String),
    /// A serialized state could not be decoded.
    #[error("bad serialized state at byte {offset}: {reason}")]
    Decode {
        /// Byte offset where decoding failed.
        offset: usize,
        /// What was wrong.
        reason: String,
    },
}

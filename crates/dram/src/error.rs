//! `DramError`: the errors outside the simulated protocol.

/// Errors outside the simulated protocol (those are `Violation`s).
#[derive(Debug, thiserror::Error)]
pub enum DramError {
    #[error("DRAM options: {0}")]
    Options(String),
    #[error("memory image: {0}")]
    Image(String),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("building the slamhdl-dram library: {0}")]
    Build(String),
}
